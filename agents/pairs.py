"""The geometric pre-analysis of (target ball, pocket) pairs that NewAgent's step 1 is
built on (``docs/agents.md``); also the pre-score of a cue ball placement."""

from __future__ import annotations

import attrs
import numpy as np

from pool_marl.geometry import aim_phi, cut_angle, distance, min_path_distance, pot_lines
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, R, TableState


@attrs.frozen
class PairPlan:
    """The geometric pre-analysis of one (target ball, pocket) pair.

    Attributes:
        target: the object ball id.
        pocket: the pocket id.
        phi: aim angle from the cue ball to the ghost ball (degrees).
        d_cue: cue ball to ghost ball distance (m).
        d_pocket: target to pocket distance (m).
        cut: cut angle (degrees).
        n_clear: how many of the two paths are clear (0, 1, 2).
        eight_risk: the 8 lies within 3.5 R of either path.
        s_geo: the geometric score.
    """

    target: str
    pocket: str
    phi: float
    d_cue: float
    d_pocket: float
    cut: float
    n_clear: int
    eight_risk: bool
    s_geo: float


S_PATH: dict[int, float] = {2: 100.0, 1: 50.0, 0: 25.0}
"""S_path by the number of clear paths (both, one, none)."""


@attrs.frozen(eq=False)
class PotLine:
    """The part of a (target, pocket) pair's analysis that does not depend on where
    the cue ball is: computed once for every cue ball placement of a position.

    Attributes:
        target, pocket: the object ball id, the pocket id.
        tp, pk, ghost: target, pocket and ghost ball centres.
        others: centres of the balls that may block a path (all but the cue ball and
            the target).
        d_pocket: target to pocket distance (m).
        object_clear: the target's path to the pocket is clear.
        eight_watch: the 8 is on the table and not the target (its risk counts).
        eight_on_object_path: the 8 lies within 3.5 R of the target's path.
    """

    target: str
    pocket: str
    tp: np.ndarray
    pk: np.ndarray
    ghost: np.ndarray
    others: np.ndarray
    d_pocket: float
    object_clear: bool
    eight_watch: bool
    eight_on_object_path: bool


_LAST_TABLE: list = [None, None]  # the key and lines of the last pot_line_table call


def pot_line_table(state: TableState, targets: tuple[str, ...]) -> list[PotLine]:
    """The cue-independent part of every (target, pocket) pair of ``state``. The last
    result is kept: the placements of one position (and the decision that follows)
    share it; its key is every ball but the cue ball (row 0) and the targets."""
    key = (state.xy[1:].tobytes(), state.pocketed[1:].tobytes(), targets)
    if _LAST_TABLE[0] == key:
        return _LAST_TABLE[1]
    eight_on = EIGHT in state.balls_on_table()
    eight = state.xy[BALL_INDEX[EIGHT]].copy()
    lines = [
        PotLine(t, pid, tp.copy(), pk, ghost, others, distance(tp, pk), min_path_distance(tp, pk, others) >= 2.5 * R,
                eight_on and t != EIGHT, eight_on and t != EIGHT and min_path_distance(tp, pk, eight) < 3.5 * R)
        for t, tp, pid, pk, ghost, others in pot_lines(state, targets)
    ]
    _LAST_TABLE[:] = key, lines
    return lines


def _s_geo(n_clear: int, d_cue: float, d_pocket: float, cut: float, risk: bool) -> float:
    return S_PATH[n_clear] - 8.0 * (d_cue + d_pocket) + 25.0 * (1 - abs(cut) / 180.0) - (300.0 if risk else 0.0)


def plan_line(cue: np.ndarray, line: PotLine, eight: np.ndarray) -> PairPlan:
    """The pair's plan with the cue ball at ``cue`` (``eight``: the 8's centre)."""
    d_cue = distance(cue, line.ghost)
    n_clear = int(min_path_distance(cue, line.ghost, line.others) >= 2.5 * R) + int(line.object_clear)
    risk = line.eight_watch and (line.eight_on_object_path or min_path_distance(cue, line.ghost, eight) < 3.5 * R)
    cut = cut_angle(cue, line.ghost, line.tp, line.pk)
    return PairPlan(line.target, line.pocket, aim_phi(cue, line.ghost), d_cue, line.d_pocket, cut, n_clear, risk,
                    _s_geo(n_clear, d_cue, line.d_pocket, cut, risk))


def analyse_pairs(state: TableState, targets: tuple[str, ...]) -> list[PairPlan]:
    """Step 1: the geometric pre-analysis of every (target, pocket) pair, best first."""
    cue, eight = state.xy[BALL_INDEX[CUE]], state.xy[BALL_INDEX[EIGHT]]
    plans = [plan_line(cue, line, eight) for line in pot_line_table(state, targets)]
    plans.sort(key=lambda p: -p.s_geo)
    return plans


def best_s_geo(cue: np.ndarray, lines: list[PotLine], eight: np.ndarray) -> float:
    """The best pair's ``s_geo`` with the cue ball at ``cue`` (``-inf`` without a pair):
    the same value as ``analyse_pairs`` gives first, found by planning the pairs in
    order of an upper bound of their score (both paths clear, a straight cut) and
    stopping at the first bound below the best score so far."""
    bounds = [_s_geo(1 + int(line.object_clear), distance(cue, line.ghost), line.d_pocket, 0.0,
                     line.eight_on_object_path) for line in lines]
    best = -np.inf
    for i in sorted(range(len(lines)), key=lambda i: -bounds[i]):
        if bounds[i] < best:
            break
        best = max(best, plan_line(cue, lines[i], eight).s_geo)
    return best


def base_speed(plan: PairPlan) -> float:
    """Step 2: V0 = min(4.5, max(1.8, 1.5 + 0.7 (d_cue + d_pocket)))."""
    return min(4.5, max(1.8, 1.5 + 0.7 * (plan.d_cue + plan.d_pocket)))
