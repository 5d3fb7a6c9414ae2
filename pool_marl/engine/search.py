"""The next-event search of pooltool 0.6.0's loop on arrays: its caches of event times
(per ball pair, per ball and table object, per ball's next transition), refreshed for
the entries an event invalidates and searched with pooltool's tie rules, and the
evolution of every ball to the next event.

Entries are numbered in the order pooltool's dicts receive them (``Q``), so that the
least number wins a tie of times within a kind of event, as pooltool's ``min`` over a
dict does. Collision times are pooltool's kernels (``solve.*``) as
:mod:`pool_marl.engine.collision_time` writes them out.

Most entries never matter: a ball far from a pocket reaches it (if ever) long after
its next transition, which invalidates the entry first. So an entry whose ball (or
pair of balls) cannot reach its object before its next transition (the region its
path can sweep until then misses it), or at its top speed before the event found
next, is not solved at once:
``T`` holds a lower bound of its time (just past the transition, or distance over top
speed; ``LZ`` marks it) and the states it would be solved from are kept (``RS``; ``PR`` for
pairs). Whenever the next event is not earlier than a bound, that entry is solved
from the kept states, exactly as pooltool solved it when it was refreshed, and the
search runs again; so the event found, its ties and its time are pooltool's."""

from __future__ import annotations

import math

import numpy as np

from pool_marl.engine import collision_time, vec
from pool_marl.engine.evolve import evolve_ball
from pool_marl.engine.jit import POCKETED, ROLLING, SLIDING, STATIONARY, kernel
from pool_marl.engine.transition import next_transition

# Columns of the ball-parameter array P.
R_, M_, US_, USP_, UR_, G_, EB_, FC_, EC_ = range(9)
N_PARAMS = 9
# Event kinds, in the order pooltool lists its candidates (the event log's codes).
STICK, TRANSITION, BALL_BALL, CIRCULAR, LINEAR, POCKET = range(6)
# What the search reports besides an event to resolve.
OK, DONE, TIE, ANOMALY = range(4)


@kernel
def _moving(s):
    return s == SLIDING or s == ROLLING


@kernel
def _mu(P, i, s):
    return P[i, US_] if s == SLIDING else P[i, UR_]


@kernel
def pair_time(rvw_i, ri, rvw_j, rj, si, sj, P, i, j, t):
    """pooltool's ball-ball cache entry for balls ``i < j`` (in the states ``rvw_i[ri]``,
    ``rvw_j[rj]``) at time ``t``, past its checks for pocketed, resting and overlapping
    balls."""
    return t + collision_time.ball_ball(rvw_i, ri, rvw_j, rj, si, sj, _mu(P, i, si), _mu(P, j, sj),
                                        P[i, G_], P[j, G_], P[i, R_])


@kernel
def object_time(rvw, r, si, P, G, nl, nc, i, k, t, E):
    """pooltool's cache entry for ball ``i`` (in the state ``rvw[r]``) and table object
    ``k`` (the linear cushions, then the circular ones, then the pockets) at time ``t``
    (``E``: a scratch state)."""
    if not _moving(si):
        return np.inf
    mu, g, R = _mu(P, i, si), P[i, G_], P[i, R_]
    if k < nl:
        return t + collision_time.linear(rvw, r, si, G[k, 0], G[k, 1], G[k, 2], G[k, 3:6], G[k, 6:9], int(G[k, 9]),
                                         mu, g, R, E)
    if k < nl + nc:
        return t + collision_time.circular(rvw, r, si, G[k, 0], G[k, 1], G[k, 2], mu, g, R)
    return t + collision_time.pocket(rvw, r, si, G[k, 0], G[k, 1], G[k, 2], mu, g, R)


_GAP = 1e-6  # metres taken off every distance before it bounds a time
_AFTER = 1e-12
"""Seconds past a ball's transition for the bound of an entry it cannot reach before it:
the entry's own time is later by at least the time to cover ``_GAP`` (far more), and
the transition, when it comes first, invalidates the entry unsolved."""


@kernel
def top_speed(rvw, i, s, R):
    """An upper bound of ball ``i``'s speed until its next transition: its speed, plus
    for a sliding ball what friction can add before it rolls (2/7 of the contact
    point's slip speed); 0 for a ball that does not translate."""
    if not _moving(s):
        return 0.0
    vx, vy, vz = rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2]
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if s == SLIDING:
        ux, uy, uz = vx - R * rvw[i, 2, 1], vy + R * rvw[i, 2, 0], vz
        speed += 2 / 7 * math.sqrt(ux * ux + uy * uy + uz * uz)
    return speed * (1 + 1e-6) + 1e-12


@kernel
def reach(rvw, s, P, i, t, t_transition):
    """An upper bound of how far ball ``i`` travels from ``t`` until its next
    transition at ``t_transition``: a rolling ball's stopping distance, else its top
    speed for that long."""
    if s[i] == ROLLING:
        vx, vy, vz = rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2]
        return (vx * vx + vy * vy + vz * vz) / (2 * P[i, UR_] * P[i, G_]) * (1 + 1e-6) + 1e-12
    return top_speed(rvw, i, s[i], P[i, R_]) * (t_transition - t) * (1 + 1e-6) + 1e-12


@kernel
def sweep(rvw, s, P, i, t, t_transition):
    """Where ball ``i``'s centre can be until its next transition: the triangle
    (x0, y0), (x1, y1), (x2, y2), grown by ``D``. Its path is a parabola (sliding:
    a constant deceleration ``u_s g`` along the slip; rolling: ``u_r g`` along its
    velocity, up to its stop), which lies in the triangle of its start, the crossing
    of its end tangents, and its end."""
    rx, ry = rvw[i, 0, 0], rvw[i, 0, 1]
    vx, vy, vz = rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2]
    R = P[i, R_]
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if s[i] == ROLLING:
        dt = speed / (P[i, UR_] * P[i, G_])
        ax, ay = -P[i, UR_] * P[i, G_] * vx / speed, -P[i, UR_] * P[i, G_] * vy / speed
    else:
        dt = t_transition - t
        ux, uy = vx - R * rvw[i, 2, 1], vy + R * rvw[i, 2, 0]
        slip = math.sqrt(ux * ux + uy * uy + vz * vz)
        ax, ay = (0.0, 0.0) if slip == 0.0 else (-P[i, US_] * P[i, G_] * ux / slip, -P[i, US_] * P[i, G_] * uy / slip)
    x1, y1 = rx + vx * dt / 2, ry + vy * dt / 2
    x2, y2 = rx + vx * dt + ax * dt * dt / 2, ry + vy * dt + ay * dt * dt / 2
    size = abs(vx * dt) + abs(vy * dt) + abs(ax * dt * dt) + abs(ay * dt * dt)
    return rx, ry, x1, y1, x2, y2, 1e-6 * size + 1e-9


@kernel
def _point_segment(px, py, x0, y0, x1, y1):
    """Distance from (px, py) to the segment (x0, y0)-(x1, y1)."""
    dx, dy = x1 - x0, y1 - y0
    L2 = dx * dx + dy * dy
    u = 0.0 if L2 == 0.0 else max(0.0, min(1.0, ((px - x0) * dx + (py - y0) * dy) / L2))
    ex, ey = x0 + u * dx - px, y0 + u * dy - py
    return math.sqrt(ex * ex + ey * ey)


@kernel
def _point_triangle(px, py, x0, y0, x1, y1, x2, y2):
    """Distance from (px, py) to the triangle (0 inside)."""
    c0 = (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)
    c1 = (x2 - x1) * (py - y1) - (y2 - y1) * (px - x1)
    c2 = (x0 - x2) * (py - y2) - (y0 - y2) * (px - x2)
    if (c0 >= 0 and c1 >= 0 and c2 >= 0) or (c0 <= 0 and c1 <= 0 and c2 <= 0):
        return 0.0
    return min(_point_segment(px, py, x0, y0, x1, y1), _point_segment(px, py, x1, y1, x2, y2),
               _point_segment(px, py, x2, y2, x0, y0))


@kernel
def _orient(ax, ay, bx, by, px, py):
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@kernel
def _segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
    """Whether the segments a-b and c-d may meet (touching and collinear ones do)."""
    return (_orient(ax, ay, bx, by, cx, cy) * _orient(ax, ay, bx, by, dx, dy) <= 0.0
            and _orient(cx, cy, dx, dy, ax, ay) * _orient(cx, cy, dx, dy, bx, by) <= 0.0)


@kernel(inline=True)
def _segment_triangle(ax, ay, bx, by, x0, y0, x1, y1, x2, y2):
    """Distance from the segment (ax, ay)-(bx, by) to the triangle (0 where they meet):
    two disjoint convex sets are nearest at a corner of one of them."""
    if (_segments_meet(ax, ay, bx, by, x0, y0, x1, y1) or _segments_meet(ax, ay, bx, by, x1, y1, x2, y2)
            or _segments_meet(ax, ay, bx, by, x2, y2, x0, y0)):
        return 0.0
    return min(_point_triangle(ax, ay, x0, y0, x1, y1, x2, y2), _point_triangle(bx, by, x0, y0, x1, y1, x2, y2),
               _point_segment(x0, y0, ax, ay, bx, by), _point_segment(x1, y1, ax, ay, bx, by),
               _point_segment(x2, y2, ax, ay, bx, by))


@kernel
def _flat(G, k):
    """Whether linear cushion ``k``'s ends are at one height: its kernel's contact
    then lies on the segment in the plane (the centre R from the segment's points)."""
    return G[k, 5] == G[k, 8]


@kernel
def _out_of_reach(G, nl, k, R, x0, y0, x1, y1, x2, y2, D):
    """Whether no point within ``D`` of the triangle comes within touching distance of
    table object ``k`` (a linear cushion's segment, a jaw's or pocket's circle). A
    linear cushion's kernel finds only contacts whose centre projects onto the segment,
    so its centre is then R from the segment itself."""
    if k < nl:
        if _flat(G, k):
            return _segment_triangle(G[k, 3], G[k, 4], G[k, 6], G[k, 7], x0, y0, x1, y1, x2, y2) - D - R > _GAP
        lx, ly, l0 = G[k, 0], G[k, 1], G[k, 2]
        norm = math.sqrt(lx * lx + ly * ly)
        d0 = (lx * x0 + ly * y0 + l0) / norm
        d1 = (lx * x1 + ly * y1 + l0) / norm
        d2 = (lx * x2 + ly * y2 + l0) / norm
        if not ((d0 > 0.0 and d1 > 0.0 and d2 > 0.0) or (d0 < 0.0 and d1 < 0.0 and d2 < 0.0)):
            return False
        return min(abs(d0), abs(d1), abs(d2)) - D - R > _GAP
    return _point_triangle(G[k, 0], G[k, 1], x0, y0, x1, y1, x2, y2) - D - G[k, 2] - R > _GAP


@kernel
def _bound(t, distance, speed):
    """A lower bound of when something ``distance`` away at top ``speed`` arrives (no
    later than ``t`` when it may already be there)."""
    gap = distance - _GAP
    if gap <= 0.0 or not (speed > 0.0):
        return t
    return t + gap / speed * (1 - 1e-6)


@kernel
def _object_gap(x, y, R, G, nl, nc, k):
    """How far the ball's centre at ``(x, y)`` is from touching table object ``k``, at least."""
    if k < nl:
        if _flat(G, k):
            return _point_segment(x, y, G[k, 3], G[k, 4], G[k, 6], G[k, 7]) - R
        lx, ly, l0 = G[k, 0], G[k, 1], G[k, 2]
        return abs(lx * x + ly * y + l0) / math.sqrt(lx * lx + ly * ly) - R
    dx, dy = x - G[k, 0], y - G[k, 1]
    return math.sqrt(dx * dx + dy * dy) - G[k, 2] - R


@kernel(inline=True)
def refresh(rvw, s, bt, P, G, cnt, T, Q, LZ, PR, PM, PT, E, seq_, calls, a, b, t):
    """Recompute what pooltool's caches drop after an event of balls ``a`` and ``b``
    (-1: none; ``a == -2``: every ball, the start), numbering the new entries in the
    order pooltool's dicts receive them. ``T[i, -1]`` is ball ``i``'s next transition
    (its kind in ``Q[i, -1]``). An entry far from mattering gets a bound (``LZ``) and
    its states are kept: ``PR``, ``PM``, ``PT`` hold the states, motion states and
    clock a pair ``i < j`` was refreshed with at ``[i, j]`` (ball i) and ``[j, i]``
    (ball j), and those of ball ``i``'s table entries at ``[i, i]``. ``calls`` counts
    the kernels solved (:func:`_count`); ``E`` is a scratch state."""
    n = rvw.shape[0]
    nl, nc, npk = cnt[0], cnt[1], cnt[2]
    every = a == -2
    tc = T.shape[1] - 1
    for i in range(n):
        if every or i == a or i == b:
            T[i, tc], Q[i, tc] = next_transition(rvw, i, s[i], bt[i], P[i, R_], P[i, US_], P[i, USP_], P[i, UR_],
                                                 P[i, G_])
    for i in range(n):
        bt[i] = t
    seq = seq_[0]
    for i in range(n):  # ball-ball, in itertools.combinations order
        for j in range(i + 1, n):
            if every or i == a or i == b or j == a or j == b:
                Q[i, j] = seq
                seq += 1
                LZ[i, j] = False
                si, sj = s[i], s[j]
                if si == POCKETED or sj == POCKETED or (not _moving(si) and not _moving(sj)):
                    T[i, j] = np.inf
                    continue
                distance = vec.norm(vec.sub(vec.row(rvw[i], 0), vec.row(rvw[j], 0)))  # ptmath.norm3d
                if distance < P[i, R_] + P[j, R_]:
                    T[i, j] = t
                    continue
                gap = distance - P[i, R_] - P[j, R_] - _GAP
                far = np.inf
                if gap > reach(rvw, s, P, i, t, T[i, tc]) + reach(rvw, s, P, j, t, T[j, tc]):
                    far = min(T[i, tc], T[j, tc]) + _AFTER  # neither reaches the other before it changes
                speed = top_speed(rvw, i, si, P[i, R_]) + top_speed(rvw, j, sj, P[j, R_])
                bound = max(_bound(t, distance - P[i, R_] - P[j, R_], speed), far if far < np.inf else t)
                if bound > t:
                    T[i, j] = bound
                    LZ[i, j] = True
                    _keep(PR, i, j, rvw, i)
                    _keep(PR, j, i, rvw, j)
                    PM[i, j], PM[j, i] = si, sj
                    PT[i, j] = t
                else:
                    T[i, j] = pair_time(rvw, i, rvw, j, si, sj, P, i, j, t)
                    calls[0] += 1
    for lo, hi in ((0, nl), (nl, nl + nc), (nl + nc, nl + nc + npk)):
        for i in range(n):  # ball-major, then the table's dict order
            if every or i == a or i == b:
                speed = top_speed(rvw, i, s[i], P[i, R_])
                x0, y0, x1, y1, x2, y2, D = sweep(rvw, s, P, i, t, T[i, tc])
                xi, yi = rvw[i, 0, 0], rvw[i, 0, 1]
                if lo == 0:
                    _keep(PR, i, i, rvw, i)
                    PM[i, i] = s[i]
                    PT[i, i] = t
                for k in range(lo, hi):
                    Q[i, n + k] = seq
                    seq += 1
                    LZ[i, n + k] = False
                    if speed > 0.0:
                        bound = _bound(t, _object_gap(xi, yi, P[i, R_], G, nl, nc, k), speed)
                        if T[i, tc] > bound and _out_of_reach(G, nl, k, P[i, R_], x0, y0, x1, y1, x2, y2, D):
                            bound = T[i, tc] + _AFTER  # out of its reach before it changes
                        if bound > t:
                            T[i, n + k] = bound
                            LZ[i, n + k] = True
                            continue
                    T[i, n + k] = object_time(rvw, i, s[i], P, G, nl, nc, i, k, t, E)
                    if speed > 0.0:
                        _count(calls, nl, nc, k)
    seq_[0] = seq


@kernel
def _keep(PR, a, b, rvw, i):
    """``PR[a, b] = rvw[i]``, number by number (no views)."""
    for r in range(3):
        for c in range(3):
            PR[a, b, r, c] = rvw[i, r, c]


@kernel
def _count(calls, nl, nc, k):
    """One more solve of table object ``k``'s kernel."""
    calls[1 if k < nl else (2 if k < nl + nc else 3)] += 1


@kernel(inline=True)
def _settle(T, LZ, PR, PM, PT, E, P, G, cnt, calls, n, t_next):
    """Solve every bounded entry whose bound is not later than ``t_next`` (from the
    states it was refreshed with); True if any was."""
    nl, nc = cnt[0], cnt[1]
    solved = False
    for i in range(n):
        for c in range(i + 1, T.shape[1] - 1):
            if LZ[i, c] and T[i, c] <= t_next:
                LZ[i, c] = False
                solved = True
                if c < n:
                    T[i, c] = pair_time(PR[i], c, PR[c], i, PM[i, c], PM[c, i], P, i, c, PT[i, c])
                    calls[0] += 1
                else:
                    T[i, c] = object_time(PR[i], i, PM[i, i], P, G, nl, nc, i, c - n, PT[i, i], E)
                    _count(calls, nl, nc, c - n)
    return solved


@kernel
def _best(T, Q, LZ, n, lo, hi, pairs):
    """First entry pooltool's ``min`` over a cache meets: least time, then least seq
    (bounded entries left out)."""
    bt_, bq, ba, bb = np.inf, np.iinfo(np.int64).max, -1, -1
    bad = False
    for i in range(n):
        for c in range(i + 1 if pairs else lo, hi):
            if LZ[i, c]:
                continue
            t = T[i, c]
            if t != t:
                bad = True
            elif t < bt_ or (t == bt_ and Q[i, c] < bq):
                bt_, bq, ba, bb = t, Q[i, c], i, c
    return bt_, ba, bb, bad


@kernel(inline=True)
def evolve_all(rvw, s, bt, P, t_now, t_event):
    """pooltool's ``_SimulationState.evolve``: every ball moved ``t_event - t_now``."""
    dt = t_event - t_now
    for i in range(rvw.shape[0]):
        if s[i] != STATIONARY and s[i] != POCKETED:  # its motion state changes only by events
            evolve_ball(rvw, i, s[i], P[i, R_], P[i, US_], P[i, USP_], P[i, UR_], P[i, G_], dt)
        bt[i] = t_now + dt


@kernel(inline=True)
def next_event(rvw, s, bt, P, G, cnt, T, Q, LZ, PR, PM, PT, E, calls, cand_i, cand_t, with_stick, t, t_stick):
    """pooltool's ``get_next_event`` on the refreshed caches, and (unless it ties across
    kinds or is an anomaly) every ball evolved to it. Returns ``(status, kind, i, j,
    time)``: for a transition ``j`` is its kind, for a table object its column."""
    while True:
        first, bad = _candidates(T, Q, LZ, cnt, cand_i, cand_t, with_stick, rvw.shape[0], t_stick)
        if not _settle(T, LZ, PR, PM, PT, E, P, G, cnt, calls, rvw.shape[0], cand_t[first]):
            break
    t_ev = cand_t[first]
    count = 0
    for c in range(0 if with_stick else 1, 6):
        if cand_t[c] == t_ev:
            count += 1
    if bad or t_ev < t:
        return ANOMALY, first, -1, -1, t_ev
    if t_ev == np.inf:
        return DONE, first, -1, -1, t_ev
    if count > 1:
        return TIE, first, -1, -1, t_ev
    evolve_all(rvw, s, bt, P, t, t_ev)
    return OK, first, cand_i[first, 0], cand_i[first, 1], t_ev


@kernel(inline=True)
def _candidates(T, Q, LZ, cnt, cand_i, cand_t, with_stick, n, t_stick):
    """The next event of each kind (in ``cand_i``, ``cand_t``), the earliest kind and
    whether a time is NaN."""
    nl, nc, npk = cnt[0], cnt[1], cnt[2]
    tc = T.shape[1] - 1
    for c in range(6):
        cand_t[c] = np.inf
        cand_i[c, 0] = cand_i[c, 1] = -1
    bad = False
    if with_stick:
        cand_t[STICK] = t_stick
    for i in range(n):  # transitions: pooltool's dict keeps ball order
        tt = T[i, tc]
        if tt != tt:
            bad = True
        elif tt < cand_t[TRANSITION]:
            cand_t[TRANSITION], cand_i[TRANSITION, 0], cand_i[TRANSITION, 1] = tt, i, Q[i, tc]
    for kind, lo, hi in ((BALL_BALL, 0, n), (CIRCULAR, n + nl, n + nl + nc),
                         (LINEAR, n, n + nl), (POCKET, n + nl + nc, n + nl + nc + npk)):
        tk, ik, jk, badk = _best(T, Q, LZ, n, lo, hi, kind == BALL_BALL)
        cand_t[kind], cand_i[kind, 0], cand_i[kind, 1] = tk, ik, jk
        bad = bad or badk
    first = STICK if with_stick else TRANSITION
    for c in range(first + 1, 6):
        if cand_t[c] < cand_t[first]:
            first = c
    return first, bad
