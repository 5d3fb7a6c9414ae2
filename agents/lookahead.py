"""One scored look-ahead shot: simulate-and-judge, then the agent's reward table.

Every planner in :mod:`agents` evaluates a candidate action through :func:`score_shot`
(several independent ones at once through :func:`score_shots`, the batch call on the
process's cores), so the judge (``pool_marl``'s ruleset) is the only place a rule lives.
"""

from __future__ import annotations

import math

import attrs
import numpy as np

from pool_marl import batch
from pool_marl.action import Action, parse_action
from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS
from pool_marl.shot import simulate_and_judge
from pool_marl.rewards import RewardTable
from pool_marl.rules import EndReason, Ruleset, ShotOutcome
from pool_marl.table_state import CUE, EIGHT, POCKETS, TableState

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
    judge it with ``rules`` (the player's ruleset) and score it with ``table``.
    Under ball in hand ``state`` is a placed state (the cue ball shoots from where it
    stands, see :func:`as_action`)."""
    outcome = simulate_and_judge(state, as_action(state, action), rules=rules, rng=rng, noise=noise,
                                 max_events=max_events)
    return score_outcome(table, outcome)


def score_shots(
    state: TableState,
    actions: list[np.ndarray | Action],
    table: RewardTable,
    *,
    rules: str | Ruleset = "classroom",
    rng: np.random.Generator | None = None,
    noise: NoiseModel | None = None,
    max_events: int = MAX_EVENTS,
    threads: int | None = None,
) -> list[float]:
    """``[score_shot(state, a, ...) for a in actions]`` in one batch call
    (:func:`pool_marl.batch.simulate_batch` on ``threads`` threads): the same scores and
    the same draws from ``rng``, in the same order."""
    outcomes = batch.simulate_batch(state, [as_action(state, a) for a in actions], rules=rules, rng=rng,
                                    noise=noise, max_events=max_events, threads=threads)
    return [score_outcome(table, o) for o in outcomes]


def as_action(state: TableState, action: np.ndarray | Action, pocket: str | None = None) -> Action:
    """``action`` as an :class:`Action` played from ``state``: under ball in hand the cue
    ball's placement is where ``state`` has it (a state the ruleset's ``place_cue``
    placed), and ``pocket`` (if given) is the call, which the judge reads on the 8."""
    a = action if isinstance(action, Action) else Action.from_array(parse_action(action))
    if state.ball_in_hand is not None and a.cue is None:
        a = attrs.evolve(a, cue=state.position(CUE))
    return a if pocket is None else attrs.evolve(a, pocket=pocket)


def nearest_pocket(state: TableState, ball: str = EIGHT) -> str:
    """The pocket nearest ``ball`` (a first guess of a call)."""
    x, y = state.position(ball)
    return min(POCKETS, key=lambda p: math.hypot(POCKETS[p][0] - x, POCKETS[p][1] - y))


def score_and_call(
    state: TableState,
    action: np.ndarray,
    table: RewardTable,
    *,
    rules: str | Ruleset,
    max_events: int = MAX_EVENTS,
) -> tuple[float, str]:
    """The noise-free score of ``action`` called in the pocket its 8 drops in (a player
    calls where its plan sends the 8), and that call. One simulation, two when the
    first guess (the pocket nearest the 8) was not where the 8 went."""
    call = nearest_pocket(state) if state.on_table(EIGHT) else next(iter(POCKETS))
    outcome = simulate_and_judge(state, as_action(state, action, call), rules=rules, max_events=max_events)
    if outcome.end is EndReason.EIGHT_WRONG_POCKET:
        call = next(p for b, p, _ in outcome.shot.pocketed if b == EIGHT)
        outcome = simulate_and_judge(state, as_action(state, action, call), rules=rules, max_events=max_events)
    return score_outcome(table, outcome), call
