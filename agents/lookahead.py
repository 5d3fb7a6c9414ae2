"""One scored look-ahead shot: simulate-and-judge, then the agent's reward table.

Every planner in :mod:`agents` evaluates a candidate action through :func:`score_shot`,
so the judge (``pool_marl``'s ruleset) is the only place a rule lives.
"""

from __future__ import annotations

import numpy as np

from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS
from pool_marl.planning import simulate_and_judge
from pool_marl.rewards import RewardTable
from pool_marl.rules import Ruleset, ShotOutcome
from pool_marl.table_state import TableState

CAPPED_SCORE: float = 0.0
"""Score of a look-ahead shot that hit the ``max_events`` cap. The course agents gave a
simulation running past 3 s of wall time 0 points; we cap by pooltool events instead
(deterministic and load-independent) and score a capped shot the same 0."""


def score_outcome(table: RewardTable, outcome: ShotOutcome) -> float:
    """The table's points for ``outcome``; :data:`CAPPED_SCORE` if the shot was capped
    (a simulation that raised is the judge's ``sim_error``: the table scores it)."""
    if outcome.shot.capped and outcome.shot.error is None:
        return CAPPED_SCORE
    return table.score(outcome)


def score_shot(
    state: TableState,
    action: np.ndarray,
    table: RewardTable,
    *,
    rules: str | Ruleset = "classroom",
    rng: np.random.Generator | None = None,
    noise: NoiseModel | None = None,
    max_events: int = MAX_EVENTS,
) -> float:
    """Simulate ``action`` from ``state`` (with ``noise`` drawn from ``rng`` if given),
    judge it with ``rules`` (the player's ruleset) and score it with ``table``."""
    outcome = simulate_and_judge(state, action, rules=rules, rng=rng, noise=noise, max_events=max_events)
    return score_outcome(table, outcome)
