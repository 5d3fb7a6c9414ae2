"""Evaluation: games, matches and leagues between pool_marl players.

>>> import evaluation
>>> result = evaluation.play_match("random", "random", games=4, seed=7,
...                                runner=evaluation.Runner(workers=1))  # doctest: +SKIP
>>> result.stats.agents[0].as_breaker.win_rate  # doctest: +SKIP

See :func:`play_match`, :func:`run_league`, :class:`evaluation.settings.GameSettings`
(how games are played), :class:`Runner` (where) and the ``pool-arena`` command.
"""

from evaluation.config import GameTask, LeagueConfig, MatchConfig, PlayerSpec
from evaluation.game import GameRecord, play_game
from evaluation.interrupt import Interrupted
from evaluation.league import run_league
from evaluation.match import play_match
from evaluation.results import LeagueResult, MatchResult, load_league, load_match
from evaluation.runner import Runner
from evaluation.stats import MatchStats
from evaluation.settings import GameSettings

__all__ = [
    "GameRecord", "GameSettings", "GameTask", "Interrupted", "LeagueConfig", "LeagueResult", "MatchConfig",
    "MatchResult", "MatchStats", "PlayerSpec", "Runner", "load_league", "load_match",
    "play_game", "play_match", "run_league",
]
