"""The evaluator's settings of a game: the game's :class:`~pool_marl.config.GameConfig`
plus the clocks the evaluator enforces, as one frozen value checked once.

The command line and the Python API build one :class:`GameSettings`; match and league
configs and every game task carry it. Stored (``match.json``'s ``settings``) as one flat
object: the game's fields and the clocks side by side.

>>> GameSettings(GameConfig(noise=0.5), decision_timeout=None).game.rules
'classroom'
>>> GameSettings(decision_timeout=-1)
Traceback (most recent call last):
ValueError: decision_timeout: -1.0 is not a number of seconds > 0 (None: no limit)
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping
from typing import Any

import attrs

from pool_marl.config import GAME_OPTIONS, GameConfig, add_game_options

DECISION_TIMEOUT = 120.0
"""Default per-decision time limit (s): a player over it forfeits the game. Twice the
course's one-minute habit, because the shipped players' slowest decision, NewAgent's
break, took up to 38.5 s on a shared 2-core machine (load 8;
``benchmarks/results/break_decision.md``): the default must not forfeit a shipped
player through no fault of its own."""


def _seconds(field: str, none: str) -> Any:
    def convert(value: Any) -> float | None:
        if value is None:
            return None
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{field}: expected seconds > 0 or None, got {value!r}") from None
        if not math.isfinite(v) or v <= 0:
            raise ValueError(f"{field}: {v!r} is not a number of seconds > 0 (None: {none})")
        return v
    return convert


def _game(value: Any) -> GameConfig:
    if not isinstance(value, GameConfig):
        raise TypeError(f"game: expected a GameConfig, got {type(value).__name__}")
    return value


CLOCKS = ("decision_timeout", "time_per_game")
FIELDS: tuple[str, ...] = (*attrs.fields_dict(GameConfig), *CLOCKS)
"""The names of the stored settings (one flat object)."""

FIELDS_ON_THE_COMMAND_LINE = (*GAME_OPTIONS, *CLOCKS)
"""The settings :func:`add_settings_options` declares (the ``argparse`` dests)."""


class _LeftOut:
    def __repr__(self) -> str:
        return "LEFT_OUT"


LEFT_OUT = _LeftOut()
"""The parsed value of a settings option not given (``add_settings_options(...,
unset_left_out=True)``)."""


@attrs.frozen
class GameSettings:
    """How the evaluator plays a game (players and seeds aside); checked on construction.

    Attributes:
        game: the game itself (noise, rules, layout, event cap).
        decision_timeout: seconds a decision may take before its player forfeits
            (None: no limit).
        time_per_game: seconds of decisions each player has for a whole game (a chess
            clock; None: none); a player whose decisions add up to more forfeits.

    Raises:
        ValueError: one line naming the field, e.g. ``decision_timeout: nan is not ...``.
    """

    game: GameConfig = attrs.field(factory=GameConfig, converter=_game)
    decision_timeout: float | None = attrs.field(default=DECISION_TIMEOUT,
                                                 converter=_seconds("decision_timeout", "no limit"))
    time_per_game: float | None = attrs.field(default=None, converter=_seconds("time_per_game", "no clock"))

    def to_dict(self) -> dict[str, Any]:
        """As JSON-ready values: the game's fields and the clocks in one object."""
        return {**self.game.to_dict(), "decision_timeout": self.decision_timeout, "time_per_game": self.time_per_game}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> GameSettings:
        """The inverse of :meth:`to_dict` (fields left out keep their defaults); an
        unknown key raises ``ValueError``."""
        if not isinstance(d, Mapping):
            raise ValueError(f"settings: expected an object, got {type(d).__name__}")
        clocks = {k: d[k] for k in CLOCKS if k in d}
        return cls(GameConfig.from_dict({k: v for k, v in d.items() if k not in CLOCKS}), **clocks)

    def to_args(self) -> list[str]:
        """The command-line options (of :func:`add_settings_options`) that rebuild
        these settings: one for every field that differs from its default."""
        out = self.game.to_args(GAME_OPTIONS)
        if self.decision_timeout != DECISION_TIMEOUT:
            out += ["--decision-timeout", f"{self.decision_timeout or 0!r}"]
        if self.time_per_game is not None:
            out += ["--time-per-game", repr(self.time_per_game)]
        return out

    @classmethod
    def from_args(cls, args: argparse.Namespace, base: GameSettings | None = None) -> GameSettings:
        """The settings of options parsed by a parser :func:`add_settings_options` set up:
        ``base`` (default: the defaults) with the options ``args`` holds."""
        base = cls() if base is None else base
        given = {name: v for name in FIELDS_ON_THE_COMMAND_LINE if (v := getattr(args, name, LEFT_OUT)) is not LEFT_OUT}
        game = {k: v for k, v in given.items() if k not in CLOCKS}
        clocks = {k: v for k, v in given.items() if k in CLOCKS}
        return attrs.evolve(base, game=attrs.evolve(base.game, **game), **clocks)


def _seconds_arg(text: str) -> float | None | str:
    try:
        v = float(text)
    except ValueError:
        return text  # the field's check names it
    return None if v == 0 else v


def add_settings_options(parser: argparse.ArgumentParser, *, unset_left_out: bool = False) -> None:
    """Declare the game's options and the clocks on ``parser`` (``pool-arena match`` and
    ``league``); :meth:`GameSettings.from_args` builds the settings from the result.

    With ``unset_left_out``, an option not given parses as :data:`LEFT_OUT`, so that
    ``from_args(args, base)`` keeps ``base``'s value: a resumed run's stored settings
    are its defaults."""
    add_game_options(parser, GAME_OPTIONS)
    parser.add_argument("--decision-timeout", type=_seconds_arg, default=DECISION_TIMEOUT,
                        help=f"seconds per decision before a player forfeits (default {DECISION_TIMEOUT:g}; 0: none)")
    parser.add_argument("--time-per-game", type=_seconds_arg, default=None,
                        help="seconds of decisions each player has for a whole game, as a chess clock (default: none)")
    if unset_left_out:
        parser.set_defaults(**dict.fromkeys(FIELDS_ON_THE_COMMAND_LINE, LEFT_OUT))

