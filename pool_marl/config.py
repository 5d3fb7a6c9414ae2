"""How a game is played, as one frozen value checked once: :class:`GameConfig`.

The execution noise, the ruleset, an optional starting layout, the per-shot event cap
and the reward. The environment (``eight_ball_v0.env(config=...)``), the Gymnasium
adapters, the evaluator and training all take one; the command lines declare its
options in one place (:func:`add_game_options`) and :meth:`GameConfig.to_args` writes a
config back as the options that rebuild it.

>>> GameConfig(noise=0.5, layout={"cue": (0.5, 0.5), "8": (0.7, 1.6)}).rules
'classroom'
>>> GameConfig(noise=float("nan"))
Traceback (most recent call last):
ValueError: noise: nan is not a scale >= 0 (use true, false, a finite scale or {field: sigma})
>>> GameConfig(noise={"V0": 0.2}, max_events=300).to_args()
['--noise', '{"V0":0.2,"phi":0.1,"theta":0.1,"a":0.003,"b":0.003}', '--max-events', '300']
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs

from pool_marl.noise import NoiseModel, noise_spec, noise_text
from pool_marl.physics import MAX_EVENTS
from pool_marl.rules import RULESETS, Ruleset, get_ruleset
from pool_marl.table_state import TableState

Layout = dict[str, tuple[float, float]]
REWARDS = ("terminal", "shaped")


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


def _max_events(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value) or value < 1:
        raise ValueError(f"max_events: expected a whole number >= 1, got {value!r}")
    return int(value)


def _rules(value: Any) -> str | Ruleset:
    if isinstance(value, str):
        if value not in RULESETS:
            raise ValueError(f"rules: unknown ruleset {value!r}; known: {sorted(RULESETS)}")
        return value
    return get_ruleset(value)  # an object short of the protocol: ValueError naming what it lacks


def _scale(value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"shaped_scale: expected a finite number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"shaped_scale: expected a finite number, got {v!r}")
    return v


@attrs.frozen
class GameConfig:
    """How a game is played (players and seed aside); checked on construction.

    Attributes:
        noise: the execution noise, a :class:`~pool_marl.NoiseModel` or None (off);
            built from any form :meth:`NoiseModel.from_spec` reads (``True`` Table I,
            ``False``, a scale of Table I, ``{field: sigma}``, their text).
        rules: a ruleset name (``pool_marl.rules.RULESETS``) or a Ruleset object.
        layout: ``{ball_id: (x, y)}`` every game starts from instead of a rack (on the
            table, no overlaps), or None.
        max_events: pooltool's event cap per shot (the shot is judged where it stands).
        reward: ``"terminal"`` (+1 / -1 / 0) or ``"shaped"`` (plus ``shaped_scale``
            times the per-shot points); games the evaluator plays read no rewards.
        shaped_scale: points to reward under ``reward="shaped"``.

    Raises:
        ValueError: one line naming the field, e.g. ``noise: nan is not a scale >= 0``.
    """

    noise: NoiseModel | None = attrs.field(default=NoiseModel(), converter=NoiseModel.from_spec)
    rules: str | Ruleset = attrs.field(default="classroom", converter=_rules)
    layout: Layout | None = attrs.field(default=None, converter=_layout)
    max_events: int = attrs.field(default=MAX_EVENTS, converter=_max_events)
    reward: str = "terminal"
    shaped_scale: float = attrs.field(default=0.01, converter=_scale)

    def __attrs_post_init__(self) -> None:
        if self.reward not in REWARDS:
            raise ValueError(f"reward: expected one of {REWARDS}, got {self.reward!r}")
        if self.layout is not None:
            TableState.from_layout(self.layout)  # its errors name the ball: layout['1']: ...

    @property
    def rules_name(self) -> str:
        return self.rules if isinstance(self.rules, str) else self.rules.name

    def to_dict(self) -> dict[str, Any]:
        """As JSON-ready values (noise as :func:`~pool_marl.noise.noise_spec`, the
        ruleset by name, layout positions as lists)."""
        d = attrs.asdict(self, recurse=False)
        d["noise"] = noise_spec(self.noise)
        d["rules"] = self.rules_name
        if self.layout is not None:
            d["layout"] = {b: [x, y] for b, (x, y) in self.layout.items()}
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> GameConfig:
        """The inverse of :meth:`to_dict` (fields left out keep their defaults); an
        unknown key raises ``ValueError``."""
        unknown = set(d) - set(attrs.fields_dict(cls))
        if unknown:
            raise ValueError(f"settings: unknown fields {sorted(unknown)}")
        return cls(**d)

    def to_args(self, fields: Sequence[str] | None = None) -> list[str]:
        """The command-line options (of :func:`add_game_options`) that rebuild this
        config: one for every field that differs from its default (of ``fields``)."""
        default = GameConfig()
        out: list[str] = []
        for name, option in OPTIONS.items():
            if (fields is None or name in fields) and getattr(self, name) != getattr(default, name):
                out += [option.flag, option.text(getattr(self, name))]
        return out

    @classmethod
    def from_args(cls, args: argparse.Namespace, **overrides: Any) -> GameConfig:
        """The config of parsed options (of :func:`add_game_options`; fields not
        declared keep their defaults, ``overrides`` replace them)."""
        given = {name: getattr(args, name) for name in OPTIONS if hasattr(args, name)}
        return cls(**{**given, **overrides})


def _layout_arg(text: str) -> Any:
    """A ``{ball: [x, y]}`` layout as JSON text or a JSON file."""
    try:
        is_file = Path(text).is_file()
    except OSError:  # no file can have that name (too long): the text is the JSON
        is_file = False
    try:
        raw = Path(text).read_text() if is_file else text
        return json.loads(raw)
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"layout: not a JSON layout or file ({e})") from None
    except RecursionError:
        raise ValueError("layout: not a layout: JSON nested too deep") from None


def _int_arg(text: str) -> Any:
    try:
        return int(text)
    except ValueError:
        return text  # the field's check names it: max_events: expected a whole number >= 1


def _float_arg(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


@attrs.frozen
class Option:
    """A config field on the command line: its flag, how text becomes a value for the
    field (checked by the field), how a value is written back, and its help."""

    flag: str
    from_text: Callable[[str], Any]
    text: Callable[[Any], str]
    help: str


OPTIONS: dict[str, Option] = {
    "noise": Option("--noise", str, noise_text,
                    'execution noise: on (default, Table I), off, a scale of Table I, or {"V0": sigma, ...} as JSON'),
    "rules": Option("--rules", str, lambda r: r if isinstance(r, str) else r.name,
                    f"the ruleset: {' or '.join(sorted(RULESETS))} (default classroom: the course's rules; "
                    "standard: WPA-style 8-ball, docs/standard-rules.md)"),
    "layout": Option("--layout", _layout_arg, lambda lay: json.dumps({b: list(p) for b, p in lay.items()},
                                                                    separators=(",", ":")),
                     'start every game from this layout (JSON {"cue": [x, y], ...} or a file) instead of a rack'),
    "max_events": Option("--max-events", _int_arg, str,
                         f"pooltool events a shot may take before it is judged where it stands "
                         f"(default {MAX_EVENTS})"),
    "reward": Option("--reward", str, str, "terminal (default: +1 / -1 / 0) or shaped (plus per-shot points)"),
    "shaped_scale": Option("--shaped-scale", _float_arg, repr, "points to reward under --reward shaped (0.01)"),
}
"""Every field of :class:`GameConfig` as a command-line option."""

GAME_OPTIONS = ("noise", "rules", "layout", "max_events")
"""The options of a game played to be won (the reward only matters to training)."""


def add_game_options(parser: argparse.ArgumentParser, fields: Sequence[str] = GAME_OPTIONS) -> None:
    """Declare ``fields`` of :class:`GameConfig` as options of ``parser``, with the
    config's defaults; :meth:`GameConfig.from_args` builds the config from the result
    (its checks give the errors: one ``ValueError`` naming the field)."""
    default = GameConfig()
    for name in fields:
        option = OPTIONS[name]
        parser.add_argument(option.flag, dest=name, type=_text_checked(option.from_text), default=getattr(default, name),
                            help=option.help)


def _text_checked(parse: Callable[[str], Any]) -> Callable[[str], Any]:
    def convert(text: str) -> Any:
        try:
            return parse(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
    return convert
