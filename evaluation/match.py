"""A match: N games (a multiple of 4) between two players under the course rotation.

``play_match`` plays the games on a backend (see :mod:`evaluation.runner`), appends each
finished game to ``OUT/games.jsonl`` and writes ``summary.md``, ``summary.json`` and
``winrate.png`` next to it. Calling it again with the same output directory resumes:
only games not yet recorded are played, and the result is the same as one run.
"""

from __future__ import annotations

import json
import os
import secrets
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import attrs

import agents
from evaluation import records as rec_io
from evaluation.game import DECISION_TIMEOUT
from evaluation.runner import GameTask, PlayerSpec
from evaluation.schedule import rotation
from evaluation.stats import MatchStats

CONFIG = "match.json"


def config_to_dict(config: Any, kind: str) -> dict[str, Any]:
    """A match or league config as JSON (``players`` as spec dicts)."""
    out: dict[str, Any] = {"kind": kind}
    for f in attrs.fields(type(config)):
        v = getattr(config, f.name)
        out[f.name] = [p.to_dict() for p in v] if f.name == "players" else v
    return out


def config_from_dict(cls: type, d: dict[str, Any]) -> Any:
    """The inverse of :func:`config_to_dict`."""
    players = tuple(PlayerSpec(p["spec"], dict(p.get("params") or {}), p["label"]) for p in d["players"])
    kw = {f.name: d[f.name] for f in attrs.fields(cls) if f.name != "players" and f.name in d}
    return cls(players=players, **{**kw, "games": int(d["games"]), "seed": int(d["seed"])})


def checked_config(cls: type, players: Sequence[str | PlayerSpec], games: int, seed: int | None,
                   config_file: Path | None, **settings: Any) -> Any:
    """A new config, or the one stored in ``config_file`` when resuming.

    A resumed run must have the same players, seed, noise, rules, timeout and layout
    (``seed=None`` takes the stored seed; a new run without a seed draws one). Only
    ``games`` may change (to extend a run).
    """
    specs = unique_labels([PlayerSpec.of(p) for p in players])
    for p in specs:
        agents.resolve(p.target())  # an unknown player fails here, before any game starts
    stored = None
    if config_file is not None and config_file.exists():
        stored = cls.from_dict(json.loads(config_file.read_text()))
    if seed is None:
        seed = stored.seed if stored is not None else secrets.randbits(32)
    config = cls(players=specs, games=int(games), seed=int(seed), **settings)
    if stored is not None:
        a, b = stored.to_dict(), config.to_dict()
        diff = [k for k in a if k != "games" and _canon(a[k]) != _canon(b[k])]
        if diff:
            raise ValueError(
                f"{config_file.parent} holds a different run "
                f"({'; '.join(f'{k}: {a[k]!r} there, {b[k]!r} now' for k in diff)}); "
                "use another --out, or the same settings to resume")
    return config


def unique_labels(players: Sequence[PlayerSpec]) -> tuple[PlayerSpec, ...]:
    """Give players with the same label distinct ones (``random#1``, ``random#2``)."""
    labels = [p.label for p in players]
    out = []
    for k, p in enumerate(players):
        if labels.count(p.label) > 1:
            p = attrs.evolve(p, label=f"{p.label}#{labels[:k].count(p.label) + 1}")
        out.append(p)
    return tuple(out)


@attrs.frozen
class MatchConfig:
    """What defines a match (stored as ``match.json`` next to its records).

    Attributes:
        players: the two players (agent 0 and agent 1 of the rotation).
        games: number of games (a positive multiple of 4).
        seed: the match seed; game ``i`` has seed ``derive_seed(seed, i)``.
        noise: execution noise (as for the environment). rules: the ruleset.
        decision_timeout: seconds a decision may take before its player forfeits.
        layout: an optional starting layout for every game (tests, drills).
    """

    players: tuple[PlayerSpec, PlayerSpec]
    games: int
    seed: int
    noise: bool | float | dict = True
    rules: str = "classroom"
    decision_timeout: float | None = DECISION_TIMEOUT
    layout: dict | None = None

    @property
    def labels(self) -> tuple[str, str]:
        return (self.players[0].label, self.players[1].label)

    def to_dict(self) -> dict[str, Any]:
        return config_to_dict(self, "match")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MatchConfig:
        return config_from_dict(cls, d)

    def tasks(self, key: str, skip: set[int] = frozenset()) -> list[GameTask]:
        """The games still to play (indices not in ``skip``)."""
        out = []
        for s in rotation(self.seed, self.games):
            if s.index in skip:
                continue
            seats = (self.players[s.breaker], self.players[1 - s.breaker])
            out.append(GameTask(key=key, index=s.index, seed=s.seed, players=seats, group=s.group,
                                noise=self.noise, rules=self.rules, layout=self.layout,
                                decision_timeout=self.decision_timeout,
                                meta={"match_seed": self.seed, "breaker_agent": s.breaker,
                                      "agents": list(self.labels)}))
        return out


@attrs.frozen
class MatchResult:
    """A finished (or partly finished) match.

    Attributes:
        config: the match definition.
        records: the game records, in game-index order.
        stats: the statistics of those records.
        out: the output directory, or None if nothing was written.
    """

    config: MatchConfig
    records: list[dict[str, Any]]
    stats: MatchStats
    out: Path | None = None

    @property
    def win_rate(self) -> float:
        """Agent 0's win rate (draws count half)."""
        return self.stats.agents[0].overall.win_rate

    @property
    def complete(self) -> bool:
        return len(self.records) >= self.config.games


class MatchSession:
    """One match's directory while it is played: its config, records and writer."""

    def __init__(self, config: MatchConfig, out: str | Path | None, key: str = ""):
        self.out = None if out is None else Path(out)
        self.key = key or (str(self.out) if self.out else "match")
        self.config = config
        self.records: dict[int, dict[str, Any]] = {}
        self._writer: rec_io.RecordWriter | None = None
        if self.out is not None:
            self.out.mkdir(parents=True, exist_ok=True)
            rec_io.write_json(self.out / CONFIG, config.to_dict())
            done = rec_io.unique_by_game(rec_io.read_records(self.out / rec_io.RECORDS))
            self.records = {i: r for i, r in done.items() if i < config.games}
            self._writer = rec_io.RecordWriter(self.out / rec_io.RECORDS)

    def pending(self) -> list[GameTask]:
        return self.config.tasks(self.key, skip=set(self.records))

    def add(self, record: dict[str, Any]) -> None:
        i = int(record["meta"]["game"])
        if i in self.records:
            return
        if self._writer is not None:
            self._writer.write(record)
        self.records[i] = record

    def running_status(self) -> str:
        recs = list(self.records.values())
        if not recs:
            return ""
        t = MatchStats.from_records(recs, self.config.labels).agents[0].overall
        lo, hi = t.interval
        return f"{self.config.labels[0]} {100 * t.win_rate:.0f}% [{100 * lo:.0f}-{100 * hi:.0f}]"

    def result(self) -> MatchResult:
        recs = [self.records[i] for i in sorted(self.records)]
        return MatchResult(self.config, recs, MatchStats.from_records(recs, self.config.labels), self.out)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None


def resolve_config(
    players: Sequence[str | PlayerSpec],
    games: int,
    seed: int | None,
    out: str | Path | None,
    **settings: Any,
) -> MatchConfig:
    """The match config, checked against ``OUT/match.json`` when resuming (see
    :func:`checked_config`)."""
    if len(players) != 2:
        raise ValueError(f"a match has two players, got {len(players)}")
    config = checked_config(MatchConfig, players, games, seed, None if out is None else Path(out) / CONFIG,
                            **settings)
    rotation(config.seed, config.games)  # validates games
    return config


def _canon(v: Any) -> Any:
    return json.loads(rec_io.dumps({"v": v}))["v"]


def play_match(
    agent_a: str | PlayerSpec,
    agent_b: str | PlayerSpec,
    *,
    games: int = 120,
    seed: int | None = None,
    workers: int | None = None,
    out: str | Path | None = None,
    backend: str | None = None,
    noise: bool | float | dict = True,
    rules: str = "classroom",
    decision_timeout: float | None = DECISION_TIMEOUT,
    layout: dict | None = None,
    progress: bool = False,
    ray_address: str | None = None,
    on_game: Callable[[dict[str, Any]], None] | None = None,
) -> MatchResult:
    """Play (or resume) a match of ``games`` games between two players.

    Args:
        agent_a, agent_b: registry names / ``module:Class`` paths or :class:`PlayerSpec`.
        games: a positive multiple of 4 (the rotation).
        seed: the match seed (None: the stored one when resuming, else a fresh one).
        workers: parallel games (default: the number of cores).
        out: directory for ``games.jsonl``, ``match.json`` and the summaries; None
            keeps the records in memory only (no resume).
        backend: ``serial``, ``process`` or ``ray`` (default: ``process`` when
            ``workers > 1``, else ``serial``).
        progress: show a progress bar / progress lines on stderr.
        on_game: called with each newly finished record (in this process).

    Returns:
        The :class:`MatchResult` over every recorded game of the match.
    """
    from evaluation.progress import Progress
    from evaluation.report import write_match_summary
    from evaluation.runner import run_tasks

    config = resolve_config([agent_a, agent_b], games, seed, out, noise=noise, rules=rules,
                            decision_timeout=decision_timeout, layout=layout)
    session = MatchSession(config, out)
    pending = session.pending()
    try:
        with Progress(config.games, config.games - len(pending), title=" vs ".join(config.labels),
                      enabled=progress) as bar:
            def on_record(task: GameTask, record: dict[str, Any]) -> None:
                session.add(record)
                bar.advance(session.running_status())
                if on_game is not None:
                    on_game(record)

            run_tasks(pending, on_record, backend=backend or _default_backend(workers), workers=workers,
                      ray_address=ray_address)
    finally:
        session.close()
    result = session.result()
    if out is not None:
        write_match_summary(Path(out), result)
    return result


def _default_backend(workers: int | None) -> str:
    return "process" if (workers or os.cpu_count() or 1) > 1 else "serial"
