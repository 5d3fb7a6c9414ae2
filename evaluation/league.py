"""A league: a round robin of K players (every pair plays a match), Bradley-Terry
ratings with 95 % intervals, and the head-to-head matrix.

All games of all pairs go to the same pool of workers. Each pair's match lives in its
own directory under the league's (``OUT/<a>-vs-<b>/``, a normal match directory that
``pool-arena report`` also reads), so a league resumes exactly as a match does.

Ratings: the Bradley-Terry model P(i beats j) = 1 / (1 + 10^((R_j - R_i) / 400)) (the
Elo scale), fitted by maximum likelihood with draws as half a win each, plus one virtual
drawn game per pair so that an unbeaten player keeps a finite rating. Intervals are
+-1.96 standard errors from the observed Fisher information; ratings are centred on 0.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from evaluation import records as rec_io
from evaluation.game import DECISION_TIMEOUT, derive_seed
from evaluation.match import MatchConfig, MatchResult, MatchSession, checked_config, config_from_dict, config_to_dict
from evaluation.runner import GameTask, PlayerSpec
from evaluation.schedule import rotation
from evaluation.stats import Z95, Tally, agent_stats, result_of, seat_of

LEAGUE_CONFIG = "league.json"
ELO = 400 / math.log(10)


@attrs.frozen
class LeagueConfig:
    """What defines a league (stored as ``league.json``).

    Attributes:
        players: the K players (labels unique).
        games: games per pair (a positive multiple of 4).
        seed: the league seed; pair (i, j) plays a match seeded ``derive_seed(seed, i, j)``.
        noise, rules, decision_timeout, layout: as for a match.
    """

    players: tuple[PlayerSpec, ...]
    games: int
    seed: int
    noise: bool | float | dict = True
    rules: str = "classroom"
    decision_timeout: float | None = DECISION_TIMEOUT
    layout: dict | None = None

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(p.label for p in self.players)

    def pairs(self) -> list[tuple[int, int]]:
        k = len(self.players)
        return [(i, j) for i in range(k) for j in range(i + 1, k)]

    def match(self, i: int, j: int) -> MatchConfig:
        return MatchConfig(players=(self.players[i], self.players[j]), games=self.games,
                           seed=derive_seed(self.seed, i, j), noise=self.noise, rules=self.rules,
                           decision_timeout=self.decision_timeout, layout=self.layout)

    def pair_dir(self, i: int, j: int) -> str:
        return "-vs-".join(re.sub(r"[^A-Za-z0-9_.#+-]+", "_", self.labels[k]) for k in (i, j))

    def to_dict(self) -> dict[str, Any]:
        return config_to_dict(self, "league")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LeagueConfig:
        return config_from_dict(cls, d)


@attrs.frozen
class Rating:
    """A player's Bradley-Terry rating (Elo scale, centred on 0).

    Attributes:
        label: the player. rating: the rating. lo, hi: its 95 % interval. se: the
        standard error. tally: its wins/draws/losses over the whole league.
    """

    label: str
    rating: float
    lo: float
    hi: float
    se: float
    tally: Tally


def bradley_terry(labels: Sequence[str], score: np.ndarray, games: np.ndarray,
                  prior_games: float = 1.0) -> list[tuple[float, float]]:
    """Bradley-Terry ratings and standard errors (Elo scale, mean 0).

    Args:
        score: ``score[i, j]`` points i took from j (win 1, draw 0.5).
        games: ``games[i, j]`` games between i and j (symmetric).
        prior_games: virtual drawn games added to every pair that played.

    Returns:
        ``(rating, se)`` per player.
    """
    k = len(labels)
    played = games > 0
    w = score + 0.5 * prior_games * played
    n = games + prior_games * played
    p = np.ones(k)
    for _ in range(10_000):
        denom = np.array([sum(n[i, j] / (p[i] + p[j]) for j in range(k) if j != i) for i in range(k)])
        new = np.where(denom > 0, w.sum(axis=1) / np.where(denom > 0, denom, 1), p)
        new /= np.exp(np.mean(np.log(new)))
        if np.max(np.abs(new - p)) < 1e-12:
            p = new
            break
        p = new
    theta = np.log(p)
    q = 1 / (1 + np.exp(theta[None, :] - theta[:, None]))  # q[i, j] = P(i beats j)
    info = -(n * q * q.T)
    np.fill_diagonal(info, 0)
    np.fill_diagonal(info, -info.sum(axis=1))
    cov = np.linalg.pinv(info)
    theta -= theta.mean()
    return [(float(ELO * t), float(ELO * math.sqrt(max(cov[i, i], 0.0)))) for i, t in enumerate(theta)]


@attrs.frozen
class LeagueResult:
    """A league's matches, ratings and head-to-head matrix.

    Attributes:
        config: the league definition.
        matches: ``(i, j)`` -> the match of players i and j.
        ratings: one per player, best first.
        head_to_head: ``[i][j]`` = i's win rate against j (None on the diagonal).
        out: the output directory, or None.
    """

    config: LeagueConfig
    matches: dict[tuple[int, int], MatchResult]
    ratings: list[Rating]
    head_to_head: list[list[float | None]]
    out: Path | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "config": self.config.to_dict(),
            "ratings": [{"label": r.label, "rating": r.rating, "ci95": [r.lo, r.hi], "se": r.se,
                         **{k: v for k, v in r.tally.to_dict().items() if k != "ci95"}} for r in self.ratings],
            "head_to_head": {"labels": list(self.config.labels), "win_rate": self.head_to_head},
            "matches": {f"{self.config.labels[i]} vs {self.config.labels[j]}": m.stats.to_dict()
                        for (i, j), m in self.matches.items()},
        }


def league_result(config: LeagueConfig, matches: dict[tuple[int, int], MatchResult],
                  out: Path | None = None) -> LeagueResult:
    """Ratings and the head-to-head matrix from the pairs' matches."""
    k = len(config.players)
    score, games = np.zeros((k, k)), np.zeros((k, k))
    records: list[list[dict]] = [[] for _ in range(k)]
    for (i, j), m in matches.items():
        for r in m.records:
            s = result_of(r, seat_of(r, config.labels[i]))
            score[i, j] += s
            score[j, i] += 1 - s
            games[i, j] += 1
            games[j, i] += 1
            records[i].append(r)
            records[j].append(r)
    fit = bradley_terry(config.labels, score, games)
    ratings = [Rating(lab, r, r - Z95 * se, r + Z95 * se, se, agent_stats(records[i], lab).overall)
               for i, (lab, (r, se)) in enumerate(zip(config.labels, fit))]
    ratings.sort(key=lambda r: -r.rating)
    h2h = [[None if i == j or not games[i, j] else float(score[i, j] / games[i, j]) for j in range(k)]
           for i in range(k)]
    return LeagueResult(config, matches, ratings, h2h, out)


def league_markdown(result: LeagueResult) -> str:
    """Ratings, head-to-head matrix and per-pair results in Markdown."""
    c = result.config
    n = sum(len(m.records) for m in result.matches.values())
    lines = [f"# League: {', '.join(c.labels)}", "",
             f"Seed {c.seed}; {c.games} games per pair, {n} of {c.games * len(c.pairs())} recorded.", "",
             "Bradley-Terry ratings (Elo scale, mean 0, 95% interval):", "",
             "| rank | player | rating | 95% interval | games | wins | draws | losses | win rate |",
             "|---|---|---|---|---|---|---|---|---|"]
    for rank, r in enumerate(result.ratings, 1):
        t = r.tally
        wr = "-" if not t.games else f"{100 * t.win_rate:.1f}%"
        lines.append(f"| {rank} | {r.label} | {r.rating:+.0f} | {r.lo:+.0f} .. {r.hi:+.0f} | {t.games} | "
                     f"{t.wins} | {t.draws} | {t.losses} | {wr} |")
    lines += ["", "Head to head (row's win rate against column):", "",
              "| | " + " | ".join(c.labels) + " |", "|---|" + "---|" * len(c.labels)]
    for i, lab in enumerate(c.labels):
        cells = ["-" if v is None else f"{100 * v:.1f}%" for v in result.head_to_head[i]]
        lines.append(f"| {lab} | " + " | ".join(cells) + " |")
    for (i, j), m in result.matches.items():
        lines += ["", f"## {c.labels[i]} vs {c.labels[j]} (`{c.pair_dir(i, j)}/`)", "", m.stats.to_markdown()]
    return "\n".join(lines)


def run_league(
    players: Sequence[str | PlayerSpec],
    *,
    games: int = 40,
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
) -> LeagueResult:
    """Play (or resume) a round robin: every pair of ``players`` plays ``games`` games.

    Arguments are as for :func:`evaluation.play_match` (``games`` is per pair).
    """
    from evaluation.match import _default_backend
    from evaluation.progress import Progress
    from evaluation.report import SUMMARY_JSON, SUMMARY_MD, write_match_summary
    from evaluation.runner import run_tasks

    out = None if out is None else Path(out)
    if len(players) < 2:
        raise ValueError("a league needs at least two players")
    config = checked_config(LeagueConfig, players, games, seed, None if out is None else out / LEAGUE_CONFIG,
                            noise=noise, rules=rules, decision_timeout=decision_timeout, layout=layout)
    rotation(config.seed, config.games)  # validates games
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        rec_io.write_json(out / LEAGUE_CONFIG, config.to_dict())
    sessions = {
        (i, j): MatchSession(config.match(i, j), None if out is None else out / config.pair_dir(i, j),
                             key=f"{i}-{j}")
        for i, j in config.pairs()
    }
    by_key = {s.key: s for s in sessions.values()}
    tasks: list[GameTask] = [t for s in sessions.values() for t in s.pending()]
    total = config.games * len(sessions)
    try:
        with Progress(total, total - len(tasks), title="league", enabled=progress) as bar:
            def on_record(task: GameTask, record: dict[str, Any]) -> None:
                by_key[task.key].add(record)
                bar.advance()

            run_tasks(tasks, on_record, backend=backend or _default_backend(workers), workers=workers,
                      ray_address=ray_address)
    finally:
        for s in sessions.values():
            s.close()
    matches = {ij: s.result() for ij, s in sessions.items()}
    result = league_result(config, matches, out)
    if out is not None:
        for ij, m in matches.items():
            write_match_summary(out / config.pair_dir(*ij), m)
        (out / SUMMARY_MD).write_text(league_markdown(result), encoding="utf-8")
        rec_io.write_json(out / SUMMARY_JSON, result.to_dict())
    return result


def load_league(out: str | Path) -> LeagueResult:
    """The league recorded in ``out``, recomputed from its records."""
    from evaluation.report import load_match

    out = Path(out)
    config = LeagueConfig.from_dict(json.loads((out / LEAGUE_CONFIG).read_text()))
    matches = {}
    for i, j in config.pairs():
        d = out / config.pair_dir(i, j)
        if (d / "match.json").exists():
            matches[(i, j)] = load_match(d)
    return league_result(config, matches, out)
