"""The settings of a game, as one frozen value checked once.

Everything that decides how a game is played besides the players and the seed: the
execution noise, the ruleset, an optional starting layout, the per-decision time limit
and the per-shot event cap. The command line and the Python API build one
:class:`GameSettings`; the evaluator's match and league configs and every game task
carry it, and :meth:`GameSettings.env_kwargs` gives the environment's arguments.

>>> GameSettings(noise=0.5, layout={"cue": (0.5, 0.5), "8": (0.7, 1.6)}).rules
'classroom'
>>> GameSettings(noise=float("nan"))
Traceback (most recent call last):
ValueError: noise: nan is not a scale >= 0 (use true, false, a finite scale or {field: sigma})
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS
from pool_marl.rules import RULESETS
from pool_marl.table_state import TableState

DECISION_TIMEOUT = 120.0
"""Default per-decision time limit (s): a player over it forfeits the game. Twice the
course's one-minute habit, because the shipped players' slowest decision, NewAgent's
break, took up to 38.5 s on a shared 2-core machine (load 8;
``benchmarks/results/break_decision.md``): the default must not forfeit a shipped
player through no fault of its own."""

Layout = dict[str, tuple[float, float]]


def _noise(value: Any) -> bool | float | dict[str, float]:
    if isinstance(value, (bool, type(None))):
        return bool(value)
    if isinstance(value, Mapping):
        return {str(k): _scale(v, f"noise[{k!r}]") for k, v in value.items()}
    return _scale(value, "noise")


def _scale(value: Any, field: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field}: expected true, false, a scale >= 0 or {{field: sigma}}, got {value!r}") from None
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"{field}: {v!r} is not a scale >= 0 (use true, false, a finite scale or {{field: sigma}})")
    return v


def _layout(value: Any) -> Layout | None:
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ValueError(f"layout: expected {{ball_id: [x, y], ...}}, got {type(value).__name__}")
    out: Layout = {}
    for ball, pos in value.items():
        try:
            x, y = (float(v) for v in pos)
        except (TypeError, ValueError):
            raise ValueError(f"layout[{str(ball)!r}]: expected [x, y], got {pos!r}") from None
        out[str(ball)] = (x, y)
    return out


def _timeout(value: Any) -> float | None:
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"decision_timeout: expected seconds > 0 or None, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"decision_timeout: {v!r} is not a number of seconds > 0 (None: no limit)")
    return v


def _clock(value: Any) -> float | None:
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"time_per_game: expected seconds > 0 or None, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"time_per_game: {v!r} is not a number of seconds > 0 (None: no clock)")
    return v


def _max_events(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value) or value < 1:
        raise ValueError(f"max_events: expected a whole number >= 1, got {value!r}")
    return int(value)


@attrs.frozen
class GameSettings:
    """How games are played (players and seeds aside); checked on construction.

    Attributes:
        noise: execution noise: ``True`` (Table I), ``False``, a finite scale >= 0 of
            Table I, or ``{field: sigma}`` (see :class:`pool_marl.NoiseModel`).
        rules: a ruleset name (``pool_marl.rules.RULESETS``).
        layout: ``{ball_id: (x, y)}`` to start every game from instead of a rack
            (on the table, no overlaps), or None.
        decision_timeout: seconds a decision may take before its player forfeits
            (None: no limit); enforced by the evaluator, not by the environment.
        max_events: pooltool's event cap per shot (as for the environment).
        time_per_game: seconds of decisions each player has for a whole game (a chess
            clock; None: none); a player whose decisions add up to more forfeits.
            Enforced by the evaluator, as ``decision_timeout``.

    Raises:
        ValueError: one line naming the field, e.g. ``noise: nan is not a scale >= 0``.
    """

    noise: bool | float | dict[str, float] = attrs.field(default=True, converter=_noise)
    rules: str = "classroom"
    layout: Layout | None = attrs.field(default=None, converter=_layout)
    decision_timeout: float | None = attrs.field(default=DECISION_TIMEOUT, converter=_timeout)
    max_events: int = attrs.field(default=MAX_EVENTS, converter=_max_events)
    time_per_game: float | None = attrs.field(default=None, converter=_clock)

    def __attrs_post_init__(self) -> None:
        if not isinstance(self.rules, str) or self.rules not in RULESETS:
            raise ValueError(f"rules: unknown ruleset {self.rules!r}; known: {sorted(RULESETS)}")
        try:
            NoiseModel.from_spec(self.noise)
        except ValueError as e:
            raise ValueError(str(e) if str(e).startswith("noise") else f"noise: {e}") from None
        if self.layout is not None:
            TableState.from_layout(self.layout)  # its errors name the ball: layout['1']: ...

    def env_kwargs(self) -> dict[str, Any]:
        """The environment's keyword arguments for these settings
        (``eight_ball_v0.env(**settings.env_kwargs())``)."""
        return {"noise": self.noise, "rules": self.rules, "max_events": self.max_events}

    def reset_options(self, group: str) -> dict[str, Any]:
        """The environment's ``reset`` options for a game where ``player_0`` owns ``group``."""
        return {"group": group} if self.layout is None else {"group": group, "layout": self.layout}

    def to_dict(self) -> dict[str, Any]:
        """As JSON-ready values (layout positions as lists)."""
        d = attrs.asdict(self)
        if self.layout is not None:
            d["layout"] = {b: [x, y] for b, (x, y) in self.layout.items()}
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> GameSettings:
        """The inverse of :meth:`to_dict`; an unknown key raises ``ValueError``."""
        unknown = set(d) - {f.name for f in attrs.fields(cls)}
        if unknown:
            raise ValueError(f"settings: unknown fields {sorted(unknown)}")
        return cls(**d)
