"""The shot a player asks for: five numbers, their bounds, validation and clipping (and,
under rules with ball in hand and a called 8, the cue ball placement and the pocket)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np
from numpy.typing import NDArray

FIELDS: tuple[str, ...] = ("V0", "phi", "theta", "a", "b")
LOW = np.array([0.5, 0.0, 0.0, -0.5, -0.5], dtype=np.float64)
HIGH = np.array([8.0, 360.0, 90.0, 0.5, 0.5], dtype=np.float64)
"""Classroom bounds: V0 m/s, phi deg, theta deg, a and b as fractions of R."""


@attrs.frozen
class Action:
    """One cue strike.

    Attributes:
        V0: cue speed in m/s, [0.5, 8].
        phi: aim angle in degrees, [0, 360) (pooltool's convention).
        theta: cue elevation in degrees, [0, 90].
        a: horizontal tip offset as a fraction of the ball radius, [-0.5, 0.5].
        b: vertical tip offset as a fraction of the ball radius, [-0.5, 0.5].
        cue: where the shooter places the cue ball (x, y) in metres under ball in hand
            (as asked for; the ruleset validates it), else None.
        pocket: the called pocket (``lb lc lt rb rc rt``) when shooting the 8, else None.
    """

    V0: float
    phi: float
    theta: float = 0.0
    a: float = 0.0
    b: float = 0.0
    cue: tuple[float, float] | None = None
    pocket: str | None = None

    def to_array(self) -> NDArray[np.float64]:
        return np.array([self.V0, self.phi, self.theta, self.a, self.b], dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        """The five numbers by name, plus ``cue`` / ``pocket`` when set."""
        d: dict[str, Any] = {f: float(getattr(self, f)) for f in FIELDS}
        if self.cue is not None:
            d["cue"] = [float(self.cue[0]), float(self.cue[1])]
        if self.pocket is not None:
            d["pocket"] = self.pocket
        return d

    def with_strike(self, arr: NDArray) -> Action:
        """The same placement and call with the five numbers ``arr``."""
        return Action(*np.asarray(arr, dtype=np.float64).tolist(), cue=self.cue, pocket=self.pocket)

    @classmethod
    def from_array(cls, a: NDArray) -> Action:
        return cls(*(float(v) for v in a))


def parse_action(action: Any, name: str = "action") -> NDArray[np.float64]:
    """Turn an action of any accepted form into a float64 array of five, or raise.

    Accepted: an :class:`Action`, a mapping with the five field names, or a sequence /
    array of five real numbers. Values are not range-checked here.

    Raises:
        ValueError: wrong type or shape, a missing field, or a NaN / infinite value
            (the message names the field, prefixed by ``name``).
    """
    if isinstance(action, Action):
        arr = action.to_array()
    elif isinstance(action, Mapping):
        missing = [f for f in FIELDS if f not in action]
        extra = [k for k in action if k not in FIELDS]
        if missing or extra:
            raise ValueError(f"{name}: expected keys {FIELDS}, missing {missing}, unknown {extra}")
        arr = _as_float_array([action[f] for f in FIELDS], name)
    else:
        if isinstance(action, (str, bytes)) or action is None:
            raise ValueError(f"{name}: expected 5 numbers {FIELDS}, got {action!r}")
        arr = _as_float_array(action, name)
    if arr.shape != (5,):
        raise ValueError(f"{name}: expected shape (5,) for {FIELDS}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        field, v = next((f, v) for f, v in zip(FIELDS, arr) if not np.isfinite(v))
        raise ValueError(f"{name}.{field} is {v}: every field must be finite")
    return arr


def parse_point(point: Any, name: str) -> tuple[float, float]:
    """A finite real (x, y), or ``ValueError`` naming ``name``."""
    if isinstance(point, (str, bytes)) or point is None:
        raise ValueError(f"{name}: expected (x, y) in metres, got {point!r}")
    arr = _as_float_array(point, name, what="(x, y)")
    if arr.shape != (2,):
        raise ValueError(f"{name}: expected (x, y), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} is {tuple(arr.tolist())}: x and y must be finite")
    return float(arr[0]), float(arr[1])


def _as_float_array(x: Any, name: str = "action", what: str = f"5 numbers {FIELDS}") -> NDArray[np.float64]:
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected {what}, got {x!r}") from e
    if arr.dtype.kind not in "iuf":  # not bool, complex, text or objects
        raise ValueError(f"{name}: expected real numbers {what}, got dtype {arr.dtype}")
    return arr.astype(np.float64)


def check_bounds(arr: NDArray[np.float64]) -> None:
    """Raise ``ValueError`` naming the first field outside the classroom bounds."""
    for name, v, lo, hi in zip(FIELDS, arr, LOW, HIGH):
        if not lo <= v <= hi:
            raise ValueError(f"action.{name}={v} is outside [{lo}, {hi}]")


def clip(values: Any) -> list[float]:
    """Clip five numbers to the bounds as the environment does: phi modulo 360, the rest
    clipped. Python floats: the numbers of ``np.minimum(np.maximum(values, LOW), HIGH)``
    (of equal values, numpy's maximum and minimum keep the bound: -0.0 becomes 0.0),
    without its cost."""
    v = [float(x) for x in values]
    out = [(x if x < hi else hi) if x > lo else lo for x, lo, hi in zip(v, _LOW, _HIGH)]
    out[1] = v[1] % 360.0  # the same as np.mod for floats
    return out


_LOW, _HIGH = LOW.tolist(), HIGH.tolist()


def strike_values(action: Any, name: str = "action") -> list[float]:
    """:func:`parse_action` as five Python floats (an :class:`Action` of finite numbers
    read field by field; anything else, or a refusal, through :func:`parse_action`)."""
    if isinstance(action, Action):
        try:
            v = [float(action.V0), float(action.phi), float(action.theta), float(action.a), float(action.b)]
        except (TypeError, ValueError):
            v = None
        if v is not None and all(map(math.isfinite, v)):
            return v
    return parse_action(action, name).tolist()
