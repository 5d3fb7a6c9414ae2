"""What defines a run: its players, its games as tasks, match and league configs, and
the folder that holds one kind of run.

A match folder holds ``match.json`` (``"kind": "match"``); a league folder holds
``league.json`` (``"kind": "league"``) and one match folder per pair. :func:`prepare`
checks everything about a run (players, games, settings, the folder and what it
already holds) before anything is written.
"""

from __future__ import annotations

import copy
import json
import os
import re
import secrets
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import attrs

import agents
from evaluation import records as rec_io
from pool_marl.seeding import derive_seed
from evaluation.protocol import EXEC, exec_command
from evaluation.sandbox import Isolation
from evaluation.schedule import check_games, slot
from pool_marl.records import OLD_FORM, SCHEMA_VERSION, check_schema_version
from evaluation.settings import FIELDS as SETTINGS_FIELDS
from evaluation.settings import GameSettings

MATCH_CONFIG = "match.json"
LEAGUE_CONFIG = "league.json"
LABEL_CHARS = "A-Za-z0-9_.#+-"
"""What a label given on the command line (``LABEL=PLAYER``) is made of."""
_LABELLED = re.compile(rf"([{LABEL_CHARS}]+)=(.*)", re.S)


class _CallablePlayer:
    """A plain ``observation -> action`` callable as a player."""

    def __init__(self, fn: Any, name: str):
        self.fn, self.name = fn, name

    def act(self, observation: Any) -> Any:
        return self.fn(observation)

    def reset(self, seed: int | None = None) -> None:
        pass


@attrs.frozen
class PlayerSpec:
    """A player as something any process can build: ``agents.make(spec, **params)``,
    or an in-memory player object.

    Attributes:
        spec: a registry name (``"random"``, ``"new"``), a ``module:Class`` path, a
            player directory, ``exec:COMMAND`` (any program speaking the engine
            protocol, ``docs/protocol.md``); ``"object"`` for an in-memory player.
        params: keyword arguments for the player's constructor.
        label: the name in records and tables (default: ``spec``; an object's ``name``).
        obj: the in-memory player (an object with ``act``, or a callable
            ``observation -> action``); every game plays a fresh copy of it, and a
            process pool needs it picklable. Not stored in a run's config.
    """

    spec: str
    params: dict[str, Any] = attrs.field(factory=dict)
    label: str = attrs.field()
    obj: Any = attrs.field(default=None, eq=False, repr=False)

    @label.default
    def _label(self) -> str:
        return self.spec

    @classmethod
    def of(cls, player: Any) -> PlayerSpec:
        """A spec from a name / path, a spec, or an in-memory player object or callable."""
        if isinstance(player, (str, PlayerSpec)):
            return player if isinstance(player, PlayerSpec) else cls(player)
        if callable(getattr(player, "act", None)) or callable(player):
            name = str(getattr(player, "name", None) or getattr(player, "__name__", None) or type(player).__name__)
            return cls("object", label=name, obj=player)
        raise TypeError(f"players: expected a name, a 'module:Class' path, a PlayerSpec or an object with "
                        f"act(observation), got {type(player).__name__}")

    @classmethod
    def from_text(cls, text: str) -> PlayerSpec:
        """A player named on the command line: ``PLAYER`` (labelled as itself) or
        ``LABEL=PLAYER``, where ``LABEL`` is letters, digits and ``_.#+-`` (a path or a
        command holds ``/``, ``:`` or a space before any ``=``, so it is never read as a
        label: ``./a=b`` is the folder ``a=b``).

        >>> PlayerSpec.from_text("gen_002=runs/selfplay/gen_002")
        PlayerSpec(spec='runs/selfplay/gen_002', params={}, label='gen_002')
        """
        m = _LABELLED.fullmatch(text)
        if m is None:
            return cls(text)
        if not m.group(2):
            raise ValueError(f"players: {text!r} names no player after its label {m.group(1)!r}=")
        return cls(m.group(2), label=m.group(1))

    def text(self) -> str | None:
        """How the command line names this player (:meth:`from_text` reads it back), or
        None if it cannot (constructor parameters, an object, a label it cannot write)."""
        if self.params or self.obj is not None:
            return None
        if self.label == self.spec and _LABELLED.fullmatch(self.spec) is None:
            return self.spec
        return f"{self.label}={self.spec}" if re.fullmatch(f"[{LABEL_CHARS}]+", self.label) else None

    @property
    def is_exec(self) -> bool:
        """Whether this player is a command (``exec:...``), always in a process of its own."""
        return self.obj is None and self.spec.startswith(EXEC)

    def command(self) -> list[str]:
        """The command of an ``exec:`` player (``ValueError`` if it cannot be run)."""
        return exec_command(self.spec)

    def target(self) -> str:
        """The ``module:Class`` path, so worker processes need no runtime registration."""
        if self.is_exec:
            raise ValueError(f"players: {self.label!r} is a command, it has no module path")
        if self.obj is not None:
            raise ValueError(f"players: {self.label!r} is an in-memory object, it has no path")
        t = agents.REGISTRY.get(self.spec, self.spec)
        if callable(t):
            return f"{t.__module__}:{t.__qualname__}"
        return t

    def build(self, rules: str | None = None) -> agents.Policy:
        """The player, handed the game's ruleset (``rules``); a fresh copy of an object."""
        if self.obj is not None:
            if callable(getattr(self.obj, "act", None)):
                return copy.deepcopy(self.obj)
            return _CallablePlayer(self.obj, self.label)
        return agents.make(self.target(), rules=rules, **self.params)

    def to_dict(self) -> dict[str, Any]:
        return {"spec": self.spec, "params": dict(self.params), "label": self.label}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlayerSpec:
        """A stored spec; ``ValueError`` unless ``spec`` and ``label`` are strings and
        ``params`` an object."""
        if not isinstance(d, dict):
            raise ValueError(f"a player is an object, got {type(d).__name__}")
        params = d.get("params") or {}
        if not (isinstance(d.get("spec"), str) and isinstance(d.get("label"), str) and isinstance(params, dict)):
            raise ValueError(f"a player is {{spec: str, params: {{}}, label: str}}, got {sorted(d)}")
        return cls(d["spec"], dict(params), d["label"])


@attrs.frozen
class GameTask:
    """One game to play: everything a worker needs to play it and record it.

    Attributes:
        key: which match the game belongs to (an output directory, a pair id).
        index: the game index within its match.
        seed: the game seed.
        players: the seat-ordered players (``player_0`` first, it breaks).
        group: ``player_0``'s group.
        settings: how the game is played.
        meta: extras stored in the record (``game`` is always set to ``index``).
        isolation: how the players run (``exec:`` players always in a process of their own).
        log_dir: where a player process' stderr of this game is kept (None: not kept).
    """

    key: str
    index: int
    seed: int
    players: tuple[PlayerSpec, PlayerSpec]
    group: str
    settings: GameSettings = attrs.field(factory=GameSettings)
    meta: dict[str, Any] = attrs.field(factory=dict)
    isolation: Isolation = attrs.field(factory=lambda: Isolation("none"))
    log_dir: str | None = None

    @property
    def labels(self) -> tuple[str, str]:
        return (self.players[0].label, self.players[1].label)


def unique_labels(players: Sequence[PlayerSpec]) -> tuple[PlayerSpec, ...]:
    """Give players with the same label distinct ones (``random#1``, ``random#2``)."""
    labels = [p.label for p in players]
    out = []
    for k, p in enumerate(players):
        if labels.count(p.label) > 1:
            p = attrs.evolve(p, label=f"{p.label}#{labels[:k].count(p.label) + 1}")
        out.append(p)
    return tuple(out)


def _to_dict(config: MatchConfig | LeagueConfig, kind: str) -> dict[str, Any]:
    return {"schema_version": SCHEMA_VERSION, "kind": kind, "players": [p.to_dict() for p in config.players],
            "games": config.games, "seed": config.seed, "settings": config.settings.to_dict()}


def upgrade_config(d: Any) -> Any:
    """A stored config's JSON in the current form: the settings that configs older than
    schema version 1 kept at the top level move under ``settings``."""
    if not isinstance(d, dict) or "settings" in d:
        return d
    fields = SETTINGS_FIELDS
    return {**{k: v for k, v in d.items() if k not in fields}, "settings": {k: d[k] for k in fields if k in d}}


def _from_dict(d: dict[str, Any], kind: str) -> dict[str, Any]:
    """A stored config's fields, checked (its schema: one ``ValueError`` naming the field)."""
    if not isinstance(d, dict):
        raise ValueError(f"expected an object, got {type(d).__name__}")
    check_schema_version(d, kind)
    if d.get("kind", kind) != kind:
        raise ValueError(f"kind: {d['kind']!r}, not {kind!r}")
    players = d.get("players")
    if not isinstance(players, list) or len(players) < 2 or (kind == "match" and len(players) != 2):
        raise ValueError(f"players: a {kind} holds {'two' if kind == 'match' else 'two or more'} players")
    specs = tuple(PlayerSpec.from_dict(p) for p in players)
    labels = [p.label for p in specs]
    if len(set(labels)) != len(labels):
        raise ValueError(f"players: labels {labels} are not distinct")
    check_games(d.get("games"))
    seed = d.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed: expected an integer >= 0, got {seed!r}")
    if "settings" not in d and set(d) & set(SETTINGS_FIELDS):
        raise ValueError(f"settings at the top level ({OLD_FORM})")
    settings = d.get("settings")
    if not isinstance(settings, dict):
        raise ValueError(f"settings: expected an object, got {type(settings).__name__}")
    return {"players": specs, "games": d["games"], "seed": seed, "settings": GameSettings.from_dict(settings)}


@attrs.frozen
class MatchConfig:
    """What defines a match (stored as ``match.json`` next to its records).

    Attributes:
        players: the two players (agent 0 and agent 1 of the rotation).
        games: number of games (a positive multiple of 4).
        seed: the match seed; game ``i`` has seed ``derive_seed(seed, i)``.
        settings: how every game is played.
    """

    players: tuple[PlayerSpec, PlayerSpec]
    games: int
    seed: int
    settings: GameSettings = attrs.field(factory=GameSettings)

    @property
    def labels(self) -> tuple[str, str]:
        return (self.players[0].label, self.players[1].label)

    def to_dict(self) -> dict[str, Any]:
        return _to_dict(self, "match")

    def command(self) -> list[str] | None:
        """The ``pool-arena match`` arguments (``--out`` aside) that define this match
        again, or None when the command line cannot name its players (constructor
        parameters, in-memory players, labels it cannot write)."""
        defaults = unique_labels([PlayerSpec(p.spec) for p in self.players])  # what the CLI labels them itself
        names = [p.spec if p == d else p.text() for p, d in zip(self.players, defaults)]
        if None in names or unique_labels([PlayerSpec.from_text(n) for n in names]) != self.players:
            return None
        return ["match", *names, "--games", str(self.games), "--seed", str(self.seed), *self.settings.to_args()]

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MatchConfig:
        return cls(**_from_dict(d, "match"))

    def tasks(self, key: str, skip: set[int] | frozenset[int] = frozenset()) -> Iterator[GameTask]:
        """The games still to play (indices not in ``skip``), built one at a time."""
        for i in range(self.games):
            if i in skip:
                continue
            s = slot(self.seed, i)
            seats = (self.players[s.breaker], self.players[1 - s.breaker])
            yield GameTask(key=key, index=s.index, seed=s.seed, players=seats, group=s.group,
                           settings=self.settings,
                           meta={"match_seed": self.seed, "breaker_agent": s.breaker, "agents": list(self.labels)})


@attrs.frozen
class LeagueConfig:
    """What defines a league (stored as ``league.json``).

    Attributes:
        players: the K players (labels unique).
        games: games per pair (a positive multiple of 4).
        seed: the league seed; pair (i, j) plays a match seeded ``derive_seed(seed, i, j)``.
        settings: how every game is played.
    """

    players: tuple[PlayerSpec, ...]
    games: int
    seed: int
    settings: GameSettings = attrs.field(factory=GameSettings)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(p.label for p in self.players)

    def pairs(self) -> list[tuple[int, int]]:
        k = len(self.players)
        return [(i, j) for i in range(k) for j in range(i + 1, k)]

    def match(self, i: int, j: int) -> MatchConfig:
        return MatchConfig(players=(self.players[i], self.players[j]), games=self.games,
                           seed=derive_seed(self.seed, i, j), settings=self.settings)

    def pair_dir(self, i: int, j: int) -> str:
        return "-vs-".join(re.sub(r"[^A-Za-z0-9_.#+-]+", "_", self.labels[k]) for k in (i, j))

    def to_dict(self) -> dict[str, Any]:
        return _to_dict(self, "league")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LeagueConfig:
        return cls(**_from_dict(d, "league"))


KINDS: dict[str, tuple[str, type]] = {"match": (MATCH_CONFIG, MatchConfig), "league": (LEAGUE_CONFIG, LeagueConfig)}


def folder_kind(path: str | Path) -> str | None:
    """``"match"``, ``"league"`` or None: what kind of run the folder holds."""
    path = Path(path)
    for kind, (name, _) in KINDS.items():
        if (path / name).is_file():
            return kind
    return None


def load_config(path: str | Path, kind: str | None = None) -> MatchConfig | LeagueConfig:
    """The config stored in a run folder (of ``kind``, if given)."""
    path = Path(path)
    found = folder_kind(path)
    if found is None:
        raise FileNotFoundError(f"{path}: no {MATCH_CONFIG} or {LEAGUE_CONFIG} (not a pool-arena results folder)")
    if kind is not None and found != kind:
        raise ValueError(f"out: {path} holds a {found}, not a {kind}; use another folder")
    name, cls = KINDS[found]
    try:
        return cls.from_dict(json.loads((path / name).read_text()))
    except (KeyError, TypeError, ValueError, RecursionError) as e:
        raise ValueError(f"{path / name}: not a {found} config ({type(e).__name__}: {e})") from None


def _check_folder(out: Path, kind: str) -> None:
    if out.exists() and not out.is_dir():
        raise ValueError(f"out: {out} exists and is not a folder")
    found = folder_kind(out) if out.is_dir() else None
    if found is not None and found != kind:
        raise ValueError(f"out: {out} holds a {found}, not a {kind}; use another folder")
    existing = next(p for p in (out, *out.absolute().parents) if p.exists())
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"out: cannot write into {existing} (permission denied)")


def _recorded_past(folder: Path, match: MatchConfig) -> int:
    """How many recorded games of ``match`` in ``folder`` lie beyond its first ``games``
    (the records are checked against the match on the way)."""
    records = rec_io.read_records(folder / rec_io.RECORDS, match)
    return sum(1 for i in rec_io.unique_by_game(records) if i >= match.games)


def _grown(folder: Path, stored: Sequence[PlayerSpec], given: Sequence[PlayerSpec]) -> tuple[PlayerSpec, ...]:
    """The players of the league stored in ``folder`` named again: the stored ones in
    their order, then the given ones it does not hold. A given player is a stored one by
    its label, or, given without a label of its own, by its spec."""
    by_label = {p.label: p for p in stored}
    added: list[PlayerSpec] = []
    for p in given:
        held = by_label.get(p.label)
        if held is None and p.label == p.spec:
            held = next((q for q in stored if (q.spec, q.params) == (p.spec, p.params)), None)
        if held is None:
            added.append(p)
        elif (held.spec, held.params) != (p.spec, p.params):
            raise ValueError(f"players: {p.label!r} is {held.spec!r} in the league in {folder}, not {p.spec!r}; "
                             "give the new player another label")
    players = (*stored, *unique_labels(added))
    labels = [p.label for p in players]
    if len(set(labels)) != len(labels):
        raise ValueError(f"players: labels {labels} are not distinct; give the new players other labels")
    return players


def prepare(kind: str, players: Sequence[str | PlayerSpec], games: int, seed: int | None,
            settings: GameSettings, out: str | Path | None) -> MatchConfig | LeagueConfig:
    """The config of a new run, or of the run stored in ``out`` when resuming; writes nothing.

    A resumed run must have the same players, seed and settings (``seed=None`` takes the
    stored seed; a new run without a seed draws one). A league grows: its players are
    the stored ones (named again by label, or by spec when given without a label of
    their own, in any order, or left out) followed by the given players it does not
    hold, and only the pairs with a new player are played. ``games`` may grow (to
    extend a run) or shrink down to the games already recorded, never below: a smaller
    ``games`` than a folder holds is refused (its games would silently drop out of the
    summary).

    Raises:
        ValueError: one line naming what is wrong (a player, ``games``, ``out``, a
            setting that differs from the stored run).
    """
    n = len(players)
    if kind == "match" and n != 2:
        raise ValueError(f"players: a match has two players, got {n}")
    check_games(games)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ValueError(f"seed: a non-negative integer, got {seed!r}")
    given = [PlayerSpec.of(p) for p in players]
    _, cls = KINDS[kind]
    folder = None if out is None else Path(out)
    stored = None
    if folder is not None:
        _check_folder(folder, kind)
        if folder_kind(folder) == kind:
            stored = load_config(folder, kind)
    specs = _grown(folder, stored.players, given) if kind == "league" and stored is not None else unique_labels(given)
    if kind == "league" and len(specs) < 2:
        raise ValueError(f"players: a league needs at least two players, got {len(specs)}")
    for p in specs:
        if p.is_exec:
            p.command()  # a missing program fails here
        elif p.obj is None:
            agents.resolve(p.target())  # an unknown player fails here, before any game starts
    if seed is None:
        seed = stored.seed if stored is not None else secrets.randbits(32)
    config = cls(players=specs, games=int(games), seed=int(seed), settings=settings)
    if stored is not None:
        a, b = stored.to_dict(), config.to_dict()
        may_differ = {"games", "players"} if kind == "league" else {"games"}  # the league's players: _grown
        diff = [k for k in a if k not in may_differ and a[k] != b[k]]
        if diff:
            raise ValueError(
                f"out: {folder} holds a different run "
                f"({'; '.join(f'{k}: {a[k]!r} there, {b[k]!r} now' for k in diff)}); "
                "use another folder, or the same settings to resume")
        matches = ([(folder, config)] if kind == "match" else
                   [(folder / config.pair_dir(i, j), config.match(i, j)) for i, j in config.pairs()])
        extra = sum(_recorded_past(d, m) for d, m in matches)
        if extra:
            raise ValueError(f"games: {folder} holds {extra} recorded games beyond the first {config.games} "
                             f"(it was run with --games {stored.games}); use --games {stored.games} or more, "
                             "or `pool-arena report` to read it")
    return config
