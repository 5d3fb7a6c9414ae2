"""Execution noise: the classroom's Table I Gaussian model on the five action fields."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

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
    def from_spec(cls, spec: Any) -> NoiseModel | None:
        """The one reader of every way noise is written: a ``NoiseModel``; ``True``
        (Table I); ``False`` / ``None`` (off); a scale >= 0 of Table I; a
        ``{field: sigma}`` mapping (fields not named keep Table I); or the same as
        command-line text (``on``, ``off``, ``0.5``, ``{"V0": 0.2}``).

        Raises:
            ValueError: one line naming the field, e.g. ``noise: nan is not a scale >= 0``.
        """
        if isinstance(spec, NoiseModel) or spec is None:
            return spec
        if isinstance(spec, str):
            spec = _from_text(spec)
        if isinstance(spec, bool):
            return cls() if spec else None
        if isinstance(spec, Mapping):
            unknown = set(map(str, spec)) - set(FIELDS)
            if unknown:
                raise ValueError(f"noise: unknown fields {sorted(unknown)}; use {FIELDS}")
            sig = {**TABLE_I, **{str(k): _sigma(v, f"noise[{str(k)!r}]") for k, v in spec.items()}}
            return cls(tuple(sig[f] for f in FIELDS))
        scale = _sigma(spec, "noise")
        return cls(tuple(scale * TABLE_I[f] for f in FIELDS))

    def to_spec(self) -> bool | float | dict[str, float]:
        """As JSON: ``True`` for Table I, the scale of Table I it is, else every field's
        sigma; :meth:`from_spec` reads it back to an equal model."""
        if self == NoiseModel():
            return True
        scale = self.sigma[0] / TABLE_I[FIELDS[0]]
        if NoiseModel.from_spec(scale) == self:
            return scale
        return dict(zip(FIELDS, self.sigma))

    def scaled(self, k: float) -> NoiseModel | None:
        """This model with every sigma times ``k`` (None at ``k == 0``: noise off); at
        Table I, ``scaled(k)`` is ``from_spec(k)`` bit for bit."""
        k = _sigma(k, "noise scale")
        return None if k == 0 else NoiseModel(tuple(k * s for s in self.sigma))

    _scale: NDArray[np.float64] = attrs.field(init=False, eq=False, repr=False)

    def __attrs_post_init__(self) -> None:
        if len(self.sigma) != 5 or not all(np.isfinite(s) and s >= 0 for s in self.sigma):
            raise ValueError(f"noise sigmas must be 5 finite values >= 0, got {self.sigma}")
        object.__setattr__(self, "_scale", np.array(self.sigma, dtype=np.float64))

    def apply(self, action: NDArray[np.float64], rng: np.random.Generator) -> list[float]:
        """The five numbers actually played: ``action`` plus noise, clipped. The draws
        are ``rng.normal(0.0, sigma)``'s, bit for bit (its ``0.0 + sigma * z``), faster."""
        return clip(action + (0.0 + self._scale * rng.standard_normal(5)))


def _sigma(value: Any, field: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{field}: expected a scale >= 0, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field}: expected true, false, a scale >= 0 or {{field: sigma}}, got {value!r}") from None
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"{field}: {v!r} is not a scale >= 0 (use true, false, a finite scale or {{field: sigma}})")
    return v


_WORDS = {"on": True, "true": True, "yes": True, "off": False, "false": False, "no": False, "none": False, "0": False}


def _from_text(text: str) -> bool | float | dict:
    t = text.strip()
    if t.lower() in _WORDS:
        return _WORDS[t.lower()]
    if t.startswith("{"):
        try:
            d = json.loads(t)
        except (json.JSONDecodeError, RecursionError):
            raise ValueError(f"noise: not a JSON object of sigmas: {text!r}") from None
        if not isinstance(d, dict):
            raise ValueError(f"noise: not a JSON object of sigmas: {text!r}")
        return d
    try:
        return float(t)
    except ValueError:
        raise ValueError(f"noise: on, off, a scale of Table I or {{field: sigma}} as JSON, got {text!r}") from None


def noise_spec(model: NoiseModel | None) -> bool | float | dict[str, float]:
    """A model (or None: off) as the JSON value :meth:`NoiseModel.from_spec` reads back."""
    return False if model is None else model.to_spec()


def noise_text(model: NoiseModel | None) -> str:
    """A model as command-line text (``on``, ``off``, ``0.5``, ``{"V0": 0.2, ...}``)."""
    spec = noise_spec(model)
    if isinstance(spec, bool):
        return "on" if spec else "off"
    return json.dumps(spec, separators=(",", ":")) if isinstance(spec, dict) else repr(spec)
