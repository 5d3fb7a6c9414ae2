"""One configuration for a training run, whichever command trains: :class:`TrainConfig`.

``training.ppo`` (the one-shot potting task) and ``training.selfplay`` (full games
against a pool of snapshots) take the same type with the same defaults, so the PPO
learner's hyperparameters never differ between them silently. A field's metadata says
which commands read it and its help text; :func:`add_arguments` turns the fields into
command-line options (``learning_rate`` -> ``--learning-rate``), so every
hyperparameter is on the command line of each command that uses it.

A run folder holds its configuration as ``config.json`` (:func:`prepare_run`): a fresh
run refuses a folder that holds one, ``--resume`` continues it with the stored
configuration (only ``steps`` may differ: a run can be made longer).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import attrs

from evaluation.sprt import Sprt
from pool_marl.config import OPTIONS, GameConfig

PPO = "ppo"
SELFPLAY = "selfplay"
COMMANDS = (PPO, SELFPLAY)
CONFIG_FILE = "config.json"
OBSERVATIONS = ("shots", "canonical")
RULESETS = ("classroom", "standard")
SAMPLING = ("latest", "uniform", "pfsp", "best")
MAY_CHANGE = frozenset({"steps"})
"""What a resumed run may change: it can be made longer."""


def _positive(_: Any, a: attrs.Attribute, v: Any) -> None:
    if isinstance(v, tuple):
        if not v or any(int(x) < 1 for x in v):
            raise ValueError(f"{a.name}: expected one or more positive sizes, got {list(v)}")
    elif not v > 0:
        raise ValueError(f"{a.name}: expected a positive number, got {v}")


def _non_negative(_: Any, a: attrs.Attribute, v: Any) -> None:
    if v is not None and not v >= 0:
        raise ValueError(f"{a.name}: expected a number >= 0, got {v}")


def _unit(_: Any, a: attrs.Attribute, v: float) -> None:
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{a.name}: expected a number in [0, 1], got {v}")


def _one_of(choices: tuple[str, ...]):
    def check(_: Any, a: attrs.Attribute, v: str) -> None:
        if v not in choices:
            raise ValueError(f"{a.name}: expected one of {', '.join(choices)}, got {v!r}")
    return check


def _games(_: Any, a: attrs.Attribute, v: int) -> None:
    if v < 4 or v % 4:
        raise ValueError(f"{a.name}: league games per pair must be a positive multiple of 4, got {v}")


def _layout(_: Any, a: attrs.Attribute, v: Any) -> None:
    if v is not None and not isinstance(v, dict):
        raise ValueError(f"{a.name}: expected {{ball: [x, y], ...}} or none, got {type(v).__name__}")


def _gate(value: Any) -> tuple[float, float] | None:
    """The gate's ``(elo0, elo1)``: from ``"0,100"``, a pair, or none (``None``, ``"none"``)."""
    if value is None or (isinstance(value, str) and value.strip().lower() in ("", "none")):
        return None
    try:
        elo0, elo1 = (float(v) for v in (value.split(",") if isinstance(value, str) else value))
    except (TypeError, ValueError):
        raise ValueError(f"gate: expected ELO0,ELO1 (e.g. 0,100) or none, got {value!r}") from None
    return (elo0, elo1)


def option(default: Any, help: str, *, commands: tuple[str, ...] = COMMANDS, choices: tuple[str, ...] = (),
           validator: Any = None, converter: Any = None) -> Any:
    """A :class:`TrainConfig` field: its default, help text, the commands that read it
    and, for a string, its choices."""
    checks = [c for c in (validator, _one_of(choices) if choices else None) if c is not None]
    return attrs.field(default=default, validator=checks or None, converter=converter,
                       metadata={"help": help, "commands": commands, "choices": choices})


def _tuple_of(kind: type):
    return lambda v: tuple(kind(x) for x in v)


@attrs.frozen
class TrainConfig:
    """A training run: the learner (skrl's PPO on the discrete masked candidate shots),
    its schedule and its task. Each field's help text is its ``--option``'s."""

    seed: int = option(0, "the run's seed: networks, action sampling, tables and opponents", converter=int)
    rules: str = option("classroom", "the ruleset trained and played under", choices=RULESETS)
    observation: str = option("shots", "shots: each candidate's features, scored with shared weights; "
                                       "canonical: the table's coordinates", choices=OBSERVATIONS)
    hidden: tuple[int, ...] = option((64, 64), "hidden layer sizes of both networks", validator=_positive,
                                     converter=_tuple_of(int))
    learning_rate: float = option(1e-3, "Adam's step size", validator=_positive, converter=float)
    rollouts: int = option(128, "environment steps per PPO update (per environment)", validator=_positive,
                           converter=int)
    epochs: int = option(4, "passes over each rollout", validator=_positive, converter=int)
    mini_batches: int = option(4, "mini-batches per epoch", validator=_positive, converter=int)
    entropy: float = option(0.01, "entropy bonus scale", validator=_non_negative, converter=float)
    discount: float = option(0.99, "discount factor", validator=_unit, converter=float)
    gae_lambda: float = option(0.95, "GAE lambda", validator=_unit, converter=float)
    ratio_clip: float = option(0.2, "PPO's clip of the probability ratio", validator=_positive, converter=float)
    value_clip: float = option(0.2, "clip of the value update", validator=_positive, converter=float)
    grad_norm_clip: float = option(0.5, "gradient norm clip", validator=_positive, converter=float)
    value_loss_scale: float = option(0.5, "value loss weight", validator=_positive, converter=float)
    num_envs: int = option(1, "environments stepped at once, each in its own process (each PPO update takes "
                              "--rollouts steps of every one)", commands=(PPO,), validator=_positive, converter=int)
    steps: int = option(30000, "learner steps in all (a resumed run may raise it)", validator=_positive,
                        converter=int)
    stage: int = option(2500, "steps a stage: training.ppo saves its checkpoint and curve, training.selfplay "
                              "ends a generation", validator=_positive, converter=int)
    noise: float = option(1.0, "execution noise, a scale of Table I (0 none; checked as the game's noise)",
                          converter=float)
    noise_ramp: float = option(0.0, "fraction of the run over which noise rises from 0 (0: full noise throughout)",
                               commands=(PPO,), validator=_unit, converter=float)
    balls: int = option(3, "own balls per group on the training tables (0: full racks)", commands=(SELFPLAY,),
                        validator=_non_negative, converter=int)
    sampling: str = option("pfsp", "how the pool draws an opponent for each game (best: the best generation "
                                   "so far, as --gate decides)", commands=(SELFPLAY,), choices=SAMPLING)
    games: int = option(8, "league games per new pair (a multiple of 4)", commands=(SELFPLAY,), validator=_games,
                        converter=int)
    anchors: tuple[str, ...] = option(("random",), "fixed players in the pool and the league from the start",
                                      commands=(SELFPLAY,), converter=_tuple_of(str))
    gate: tuple[float, float] | None = option(
        (0.0, 100.0), "the sequential test (SPRT, pentanomial) a new generation passes against the best so far to "
                      "become the best: ELO0,ELO1, H1 that it is ELO1 Elo stronger (the first anchor is the first "
                      "best); none: every generation is the best", commands=(SELFPLAY,), converter=_gate)
    gate_alpha: float = option(0.05, "the gate's rate of accepting H1 under H0", commands=(SELFPLAY,),
                               converter=float)
    gate_beta: float = option(0.05, "the gate's rate of accepting H0 under H1", commands=(SELFPLAY,), converter=float)
    gate_games: int = option(120, "the most games of a gate match (a multiple of 4; undecided then: not the best)",
                             commands=(SELFPLAY,), validator=_games, converter=int)
    league_layout: dict | None = option(None, "the table every league game starts from, JSON {ball: [x, y]} "
                                              "(none: a rack)", commands=(SELFPLAY,), validator=_layout)
    init: str | None = option(None, "a training.ppo checkpoint the learner starts from (unpickles its "
                                    "skrl_agent.pkl, which runs code stored in it)", commands=(SELFPLAY,))

    def __attrs_post_init__(self) -> None:
        self.league_game  # the game's own checks (noise, rules, the league's layout), one line naming the field
        if self.gate is not None:
            try:
                Sprt(*self.gate, self.gate_alpha, self.gate_beta)
            except ValueError as e:
                raise ValueError(f"gate: {e}") from None

    @property
    def game(self) -> GameConfig:
        """The game the learner trains in, the base layer's one configuration: ``noise``
        (a scale of Table I) and ``rules`` (each task adds its own tables and reward)."""
        return GameConfig(noise=self.noise, rules=self.rules)

    @property
    def league_game(self) -> GameConfig:
        """The game training.selfplay's league plays: :attr:`game` from ``league_layout``
        (None: a rack)."""
        return attrs.evolve(self.game, layout=self.league_layout)

    @property
    def generations(self) -> int:
        """Stages of the run (training.selfplay: generations)."""
        return math.ceil(self.steps / self.stage)

    def to_dict(self) -> dict[str, Any]:
        return json.loads(json.dumps(attrs.asdict(self)))

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TrainConfig:
        """A configuration from :meth:`to_dict`; ``ValueError`` naming unknown keys."""
        names = {f.name for f in attrs.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown configuration keys {unknown}")
        return cls(**d)


def _parse_layout(text: str) -> dict | None:
    """``--league-layout``: none, or what the game's ``--layout`` reads (JSON text or a
    JSON file: :data:`pool_marl.config.OPTIONS`)."""
    if text.strip().lower() in ("", "none", "null"):
        return None
    try:
        layout = OPTIONS["layout"].from_text(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None
    if not isinstance(layout, dict):
        raise argparse.ArgumentTypeError("expected a JSON object {ball: [x, y], ...}")
    return layout


def _gate_arg(text: str) -> tuple[float, float] | str:
    try:
        return _gate(text) or "none"  # "none": given, and no gate (None is "not given")
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def add_arguments(parser: argparse.ArgumentParser, command: str) -> None:
    """An ``--option`` for every field ``command`` reads, its help text and default."""
    group = parser.add_argument_group("the run's configuration (training.config.TrainConfig)")
    for f in attrs.fields(TrainConfig):
        if command not in f.metadata["commands"]:
            continue
        flag = "--" + f.name.replace("_", "-")
        shown = f.default if not isinstance(f.default, tuple) else " ".join(map(str, f.default))
        if f.name == "gate":
            shown = ",".join(f"{v:g}" for v in f.default)
        kw: dict[str, Any] = {"default": None, "help": f"{f.metadata['help']} (default {shown})"}
        if f.metadata["choices"]:
            kw["choices"] = f.metadata["choices"]
        if f.name == "hidden":
            kw.update(type=int, nargs="+")
        elif f.name == "anchors":
            kw.update(nargs="*")
        elif f.name == "gate":
            kw.update(type=_gate_arg, metavar="ELO0,ELO1")
            kw["help"] += "; a negative ELO0 needs the = form: --gate=-50,50"
        elif f.name == "league_layout":
            kw.update(type=_parse_layout, metavar="JSON")
        elif isinstance(f.default, (int, float)) and not isinstance(f.default, bool):
            kw["type"] = type(f.default)
        group.add_argument(flag, dest=f"config_{f.name}", **kw)


def from_arguments(args: argparse.Namespace, base: TrainConfig | None = None) -> TrainConfig:
    """``base`` (default: the defaults) with the options given on the command line."""
    given = {f.name: getattr(args, f"config_{f.name}") for f in attrs.fields(TrainConfig)
             if getattr(args, f"config_{f.name}", None) is not None}
    return attrs.evolve(base or TrainConfig(), **given)


def stored(out: str | Path) -> TrainConfig | None:
    """The configuration stored in a run folder, or None."""
    file = Path(out) / CONFIG_FILE
    if not file.is_file():
        return None
    try:
        return TrainConfig.from_dict(json.loads(file.read_text()))
    except (ValueError, TypeError) as e:
        raise ValueError(f"{file}: not a training configuration ({e})") from None


def check_run(out: str | Path, config: TrainConfig, *, resume: bool, used: bool = False) -> None:
    """Whether ``out`` can take a run with ``config``.

    A fresh run (``resume`` False) refuses a folder that holds a configuration (or is
    otherwise ``used``, e.g. holds a checkpoint). ``resume`` continues the stored run:
    ``config`` must match it but for ``steps``.

    Raises:
        ValueError: one line naming the folder and what is wrong.
    """
    out = Path(out)
    before = stored(out)
    if not resume:
        if before is not None or used:
            what = "a run" if before is not None else "a checkpoint"
            raise ValueError(f"{out} already holds {what}: --resume continues it, or choose another --out")
        return
    if before is None:
        raise ValueError(f"{out}: no run to resume (no {CONFIG_FILE})")
    now, then = config.to_dict(), before.to_dict()
    diff = sorted(k for k in now if k not in MAY_CHANGE and now[k] != then[k])
    if diff:
        raise ValueError(f"{out}: the stored run has other settings ({', '.join(diff)}); resume it with its own "
                         f"(only {', '.join(sorted(MAY_CHANGE))} may change)")


def prepare_run(out: str | Path, config: TrainConfig, *, resume: bool, used: bool = False) -> None:
    """:func:`check_run`, then store ``config`` in ``out`` (``config.json``)."""
    check_run(out, config, resume=resume, used=used)
    Path(out).mkdir(parents=True, exist_ok=True)
    (Path(out) / CONFIG_FILE).write_text(json.dumps(config.to_dict(), indent=1))


def resumed(args: argparse.Namespace, out: str | Path) -> TrainConfig:
    """Under ``--resume``: the stored configuration with the options given now over it
    (so ``--resume --steps N`` alone makes a run longer); else the command line's."""
    base = stored(out) if getattr(args, "resume", False) else None
    return from_arguments(args, base)
