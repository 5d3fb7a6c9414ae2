"""A league: a round robin of K players (every pair plays a match), Bradley-Terry
ratings with 95 % intervals (see :mod:`evaluation.results`), and the head-to-head matrix.

All games of all pairs go to the same runner. Each pair's match lives in its own folder
under the league's (``OUT/<a>-vs-<b>/``, a normal match folder that ``pool-arena
report`` also reads), so a league resumes exactly as a match does.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from evaluation import records as rec_io
from evaluation.config import LEAGUE_CONFIG, LeagueConfig, PlayerSpec, prepare
from evaluation.match import MatchSession, drive
from evaluation.report import write_league_summary
from evaluation.results import LeagueResult, league_result
from evaluation.runner import Runner
from evaluation.settings import GameSettings


def run_league(
    players: Sequence[str | PlayerSpec | Any],
    *,
    games: int = 40,
    seed: int | None = None,
    out: str | Path | None = None,
    settings: GameSettings | None = None,
    runner: Runner | None = None,
    progress: bool = False,
) -> LeagueResult:
    """Play (or resume) a round robin: every pair of ``players`` plays ``games`` games.

    Arguments are as for :func:`evaluation.play_match` (``games`` is per pair). Called
    again on the same ``out``, the league grows by the players it does not hold (its
    own keep their places and may be named again or left out): only the pairs with a
    new player are played (see :func:`evaluation.config.prepare`).
    """
    config: LeagueConfig = prepare("league", players, games, seed, settings or GameSettings(), out)
    out = None if out is None else Path(out)
    sessions: dict[tuple[int, int], MatchSession] = {}
    try:  # every pair's records locked first: another run on this folder stops us before we write
        for i, j in config.pairs():
            sessions[i, j] = MatchSession(config.match(i, j), None if out is None else out / config.pair_dir(i, j),
                                          key=f"{i}-{j}")
    except BaseException:
        for s in sessions.values():
            s.close()
        raise
    if out is not None:
        rec_io.write_json(out / LEAGUE_CONFIG, config.to_dict())
    drive(list(sessions.values()), runner or Runner(), title="league", out=out, progress=progress)
    result = league_result(config, {ij: s.result() for ij, s in sessions.items()}, out)
    if out is not None:
        write_league_summary(out, result)
    return result
