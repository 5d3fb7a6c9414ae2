"""Evaluation: games, matches and leagues between pool_marl players.

>>> import evaluation
>>> result = evaluation.play_match("random", "random", games=4, seed=7, workers=1)  # doctest: +SKIP
>>> result.stats.agents[0].as_breaker.win_rate  # doctest: +SKIP

See :func:`play_match`, :func:`run_league` and the ``pool-arena`` command.
"""

from evaluation.game import GameRecord, derive_seed, play_game
from evaluation.league import LeagueResult, run_league
from evaluation.match import MatchConfig, MatchResult, play_match
from evaluation.runner import GameTask, PlayerSpec
from evaluation.stats import MatchStats

__all__ = [
    "GameRecord", "GameTask", "LeagueResult", "MatchConfig", "MatchResult", "MatchStats", "PlayerSpec",
    "derive_seed", "play_game", "play_match", "run_league",
]
