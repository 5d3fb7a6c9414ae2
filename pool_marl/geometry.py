"""Shot geometry shared by planners and the candidate-shot wrapper: ghost ball, aim
angle, cut angle, path clearance, pot lines.

Plain 2-D vector maths on table coordinates (metres); the physics stays in pooltool.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from pool_marl.table_state import BALL_INDEX, CUE, POCKETS, R


def ghost_ball(target: NDArray, pocket: NDArray) -> NDArray[np.float64]:
    """The cue ball's centre at contact for a straight pot: ``2R`` behind ``target`` on
    the pocket-to-target line."""
    target = np.asarray(target, dtype=np.float64)
    d = np.asarray(pocket, dtype=np.float64) - target
    n = math.hypot(d[0], d[1])
    return target - 2 * R * d / n if n > 0 else target.copy()


def aim_phi(start: NDArray, point: NDArray) -> float:
    """pooltool's ``phi`` (degrees, [0, 360), counter-clockwise from +x) to aim the cue
    ball from ``start`` at ``point``."""
    return math.degrees(math.atan2(point[1] - start[1], point[0] - start[0])) % 360.0


def distance(p: NDArray, q: NDArray) -> float:
    return math.hypot(q[0] - p[0], q[1] - p[1])


def cut_angle(cue: NDArray, ghost: NDArray, target: NDArray, pocket: NDArray) -> float:
    """Angle in degrees [0, 180] between the cue ball's path (cue -> ghost ball) and the
    object ball's path (target -> pocket); 0 is a straight-in shot."""
    u = np.asarray(ghost, dtype=np.float64) - cue
    v = np.asarray(pocket, dtype=np.float64) - target
    nu, nv = math.hypot(*u), math.hypot(*v)
    if nu == 0 or nv == 0:
        return 0.0
    c = float(np.dot(u, v)) / (nu * nv)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def min_path_distance(a: NDArray, b: NDArray, points: NDArray) -> float:
    """Smallest perpendicular distance from ``points`` ``(n, 2)`` to the segment
    ``a -> b``, counting only points whose foot lies on the segment (a ball behind the
    start or beyond the end is not on the path); ``inf`` if there are none."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(points) == 0:
        return math.inf
    ab = np.asarray(b, dtype=np.float64) - a
    L2 = float(ab @ ab)
    if L2 == 0:
        return math.inf
    ap = points - a
    t = ap @ ab / L2
    on = (t > 0) & (t < 1)
    if not on.any():
        return math.inf
    cross = np.abs(ap[on, 0] * ab[1] - ap[on, 1] * ab[0]) / math.sqrt(L2)
    return float(cross.min())


def is_clear(a: NDArray, b: NDArray, obstacles: NDArray, clearance: float) -> bool:
    """True when no obstacle centre is within ``clearance`` of the path ``a -> b``."""
    return min_path_distance(a, b, obstacles) >= clearance


def pot_lines(state, targets: tuple[str, ...]):
    """Every (target, pocket) straight line of ``state``: yields ``(target, target_xy,
    pocket, pocket_xy, ghost_xy, others)`` with ``others`` the ``(n, 2)`` centres of the
    balls that may block it (all on the table but the cue ball and the target)."""
    on = state.balls_on_table()
    for t in targets:
        tp = state.xy[BALL_INDEX[t]]
        others = np.array([state.xy[BALL_INDEX[b]] for b in on if b not in (CUE, t)]).reshape(-1, 2)
        for pid, pxy in POCKETS.items():
            pk = np.asarray(pxy)
            yield t, tp, pid, pk, ghost_ball(tp, pk), others
