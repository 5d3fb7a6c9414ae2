"""Results of matches and leagues, typed, and recomputed from a folder's records.

League ratings: the Bradley-Terry model P(i beats j) = 1 / (1 + 10^((R_j - R_i) / 400))
(the Elo scale), fitted by maximum likelihood with draws as half a win each, plus one
virtual drawn game per pair so that an unbeaten player keeps a finite rating. Intervals
are +-1.96 standard errors from the observed Fisher information; ratings are centred
on 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from evaluation import records as rec_io
from evaluation.config import LEAGUE_CONFIG, MATCH_CONFIG, LeagueConfig, MatchConfig, folder_kind, load_config
from evaluation.stats import Z95, MatchStats, Tally, agent_stats
from pool_marl.records import GameRecord

ELO = 400 / math.log(10)


@attrs.frozen
class MatchResult:
    """A finished (or partly finished) match.

    Attributes:
        config: the match definition.
        records: the game records, in game-index order.
        stats: the statistics of those records.
        out: the output directory, or None if nothing was written.
        sprt: the sequential test the match was played under
            (:class:`~evaluation.sprt.SprtStatus`), or None.
    """

    config: MatchConfig
    records: list[GameRecord]
    stats: MatchStats
    out: Path | None = None
    sprt: Any = None

    @property
    def win_rate(self) -> float:
        """Agent 0's win rate (draws count half)."""
        return self.stats.agents[0].overall.win_rate

    @property
    def complete(self) -> bool:
        return len(self.records) >= self.config.games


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
    records: list[list[GameRecord]] = [[] for _ in range(k)]
    for (i, j), m in matches.items():
        for r in m.records:
            s = r.score(r.seat_of(config.labels[i]))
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


def match_result(config: MatchConfig, records: Sequence[GameRecord], out: Path | None = None) -> MatchResult:
    """The result of ``config`` over its ``records`` (those of its first ``games`` games)."""
    recs = sorted((r for r in records if r.index < config.games), key=lambda r: r.index)
    return MatchResult(config, recs, MatchStats.from_records(recs, config.labels), out)


def load_match(out: str | Path) -> MatchResult:
    """The match recorded in a match folder, recomputed from its records."""
    out = Path(out)
    config = load_config(out, "match")
    records = rec_io.read_records(out / rec_io.RECORDS, config)
    return match_result(config, list(rec_io.unique_by_game(records).values()), out)


def load_league(out: str | Path) -> LeagueResult:
    """The league recorded in a league folder, recomputed from its records."""
    out = Path(out)
    config = load_config(out, "league")
    matches = {}
    for i, j in config.pairs():
        pair = out / config.pair_dir(i, j)
        if folder_kind(pair) != "match":
            continue
        m = load_match(pair)
        want = config.match(i, j)
        if (m.config.labels, m.config.seed, m.config.settings) != (want.labels, want.seed, want.settings):
            raise ValueError(f"{pair / MATCH_CONFIG}: not the match {LEAGUE_CONFIG} gives this pair "
                             f"({list(m.config.labels)} seed {m.config.seed}, expected {list(want.labels)} "
                             f"seed {want.seed}, or other settings)")
        matches[(i, j)] = m
    return league_result(config, matches, out)
