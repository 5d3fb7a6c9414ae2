"""Execution noise: the classroom's Table I Gaussian model on the five action fields."""

from __future__ import annotations

from collections.abc import Mapping

import attrs
import numpy as np
from numpy.typing import NDArray

from pool_marl.action import FIELDS, clip

TABLE_I: dict[str, float] = {"V0": 0.1, "phi": 0.1, "theta": 0.1, "a": 0.003, "b": 0.003}
"""Standard deviations of the classroom environment (V0 m/s, angles deg, a/b in R)."""


@attrs.frozen
class NoiseModel:
    """Independent Gaussian noise per field, then the environment's clipping.

    Attributes:
        sigma: standard deviation per field (V0, phi, theta, a, b).
    """

    sigma: tuple[float, float, float, float, float] = tuple(TABLE_I[f] for f in FIELDS)

    @classmethod
    def from_spec(cls, spec: bool | float | Mapping[str, float] | NoiseModel | None) -> NoiseModel | None:
        """``True`` Table I, ``False``/``None`` off, a float scales Table I, a mapping
        sets per-field sigmas (fields not named keep Table I)."""
        if isinstance(spec, NoiseModel):
            return spec
        if spec is None or spec is False:
            return None
        if spec is True:
            return cls()
        if isinstance(spec, Mapping):
            unknown = set(spec) - set(FIELDS)
            if unknown:
                raise ValueError(f"noise: unknown fields {sorted(unknown)}; use {FIELDS}")
            sig = {**TABLE_I, **{k: float(v) for k, v in spec.items()}}
            return cls(tuple(sig[f] for f in FIELDS))
        if isinstance(spec, (int, float)) and spec >= 0:
            return cls(tuple(float(spec) * TABLE_I[f] for f in FIELDS))
        raise ValueError(f"noise: expected bool, a scale >= 0 or {{field: sigma}}, got {spec!r}")

    _scale: NDArray[np.float64] = attrs.field(init=False, eq=False, repr=False)

    def __attrs_post_init__(self) -> None:
        if len(self.sigma) != 5 or not all(np.isfinite(s) and s >= 0 for s in self.sigma):
            raise ValueError(f"noise sigmas must be 5 finite values >= 0, got {self.sigma}")
        object.__setattr__(self, "_scale", np.array(self.sigma, dtype=np.float64))

    def apply(self, action: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.float64]:
        """The action actually played: ``action`` plus noise, clipped. The draws are
        ``rng.normal(0.0, sigma)``'s, bit for bit (its ``0.0 + sigma * z``), faster."""
        return clip(action + (0.0 + self._scale * rng.standard_normal(5)))
