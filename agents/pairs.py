"""The geometric pre-analysis of (target ball, pocket) pairs that NewAgent's step 1 is
built on (``docs/agents.md``); also the pre-score of a cue ball placement."""

from __future__ import annotations

import attrs

from agents.geometry import aim_phi, cut_angle, distance, min_path_distance, pot_lines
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


def analyse_pairs(state: TableState, targets: tuple[str, ...]) -> list[PairPlan]:
    """Step 1: the geometric pre-analysis of every (target, pocket) pair, best first."""
    on = state.balls_on_table()
    cue = state.xy[BALL_INDEX[CUE]]
    eight_on = EIGHT in on
    eight = state.xy[BALL_INDEX[EIGHT]]
    plans = []
    for t, tp, pid, pk, ghost, others in pot_lines(state, targets):
        d_cue, d_pocket = distance(cue, ghost), distance(tp, pk)
        n_clear = int(min_path_distance(cue, ghost, others) >= 2.5 * R) + int(
            min_path_distance(tp, pk, others) >= 2.5 * R
        )
        risk = eight_on and t != EIGHT and (
            min(min_path_distance(cue, ghost, eight), min_path_distance(tp, pk, eight)) < 3.5 * R
        )
        cut = cut_angle(cue, ghost, tp, pk)
        s_geo = S_PATH[n_clear] - 8.0 * (d_cue + d_pocket) + 25.0 * (1 - abs(cut) / 180.0) - (300.0 if risk else 0.0)
        plans.append(PairPlan(t, pid, aim_phi(cue, ghost), d_cue, d_pocket, cut, n_clear, risk, s_geo))
    plans.sort(key=lambda p: -p.s_geo)
    return plans


def base_speed(plan: PairPlan) -> float:
    """Step 2: V0 = min(4.5, max(1.8, 1.5 + 0.7 (d_cue + d_pocket)))."""
    return min(4.5, max(1.8, 1.5 + 0.7 * (plan.d_cue + plan.d_pocket)))
