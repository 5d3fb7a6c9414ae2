"""The next-event search of pooltool 0.6.0's loop on arrays: its caches of event times
(per ball pair, per ball and table object, per ball's next transition), refreshed for
the entries an event invalidates and searched with pooltool's tie rules, and the
evolution of every ball to the next event.

Entries are numbered in the order pooltool's dicts receive them (``Q``), so that the
least number wins a tie of times within a kind of event, as pooltool's ``min`` over a
dict does. Collision times are pooltool's own numba kernels (``solve.*``)."""

from __future__ import annotations

import numpy as np

from pooltool.evolution.event_based import solve
from pooltool.physics.evolve import evolve_ball_motion
from pooltool.ptmath.utils import norm3d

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
def pair_time(rvw, s, P, i, j, t):
    """pooltool's ball-ball cache entry for balls ``i < j`` at time ``t``."""
    si, sj = s[i], s[j]
    if si == POCKETED or sj == POCKETED:
        return np.inf
    if not _moving(si) and not _moving(sj):
        return np.inf
    if norm3d(rvw[i, 0] - rvw[j, 0]) < P[i, R_] + P[j, R_]:
        return t
    return t + solve.ball_ball_collision_time(
        rvw[i], rvw[j], si, sj, _mu(P, i, si), _mu(P, j, sj),
        P[i, M_], P[j, M_], P[i, G_], P[j, G_], P[i, R_],
    )


@kernel
def object_time(rvw, s, P, G, nl, nc, i, k, t):
    """pooltool's cache entry for ball ``i`` and table object ``k`` (the linear
    cushions, then the circular ones, then the pockets) at time ``t``."""
    si = s[i]
    if not _moving(si):
        return np.inf
    mu, m, g, R = _mu(P, i, si), P[i, M_], P[i, G_], P[i, R_]
    if k < nl:
        return t + solve.ball_linear_cushion_collision_time(
            rvw[i], si, G[k, 0], G[k, 1], G[k, 2], G[k, 3:6], G[k, 6:9], int(G[k, 9]),
            mu, m, g, R,
        )
    if k < nl + nc:
        return t + solve.ball_circular_cushion_collision_time(
            rvw[i], si, G[k, 0], G[k, 1], G[k, 2], mu, m, g, R
        )
    return t + solve.ball_pocket_collision_time(rvw[i], si, G[k, 0], G[k, 1], G[k, 2], mu, m, g, R)


@kernel
def refresh(rvw, s, bt, P, G, cnt, T, Q, seq_, a, b, t):
    """Recompute what pooltool's caches drop after an event of balls ``a`` and ``b``
    (-1: none; ``a == -2``: every ball, the start), numbering the new entries in the
    order pooltool's dicts receive them. ``T[i, -1]`` is ball ``i``'s next transition
    (its kind in ``Q[i, -1]``)."""
    n = rvw.shape[0]
    nl, nc, npk = cnt[0], cnt[1], cnt[2]
    every = a == -2
    tc = T.shape[1] - 1
    for i in range(n):
        if every or i == a or i == b:
            T[i, tc], Q[i, tc] = next_transition(rvw[i], s[i], bt[i], P[i, R_], P[i, US_], P[i, USP_], P[i, UR_],
                                                 P[i, G_])
    bt[:] = t
    seq = seq_[0]
    for i in range(n):  # ball-ball, in itertools.combinations order
        for j in range(i + 1, n):
            if every or i == a or i == b or j == a or j == b:
                T[i, j] = pair_time(rvw, s, P, i, j, t)
                Q[i, j] = seq
                seq += 1
    for lo, hi in ((0, nl), (nl, nl + nc), (nl + nc, nl + nc + npk)):
        for i in range(n):  # ball-major, then the table's dict order
            if every or i == a or i == b:
                for k in range(lo, hi):
                    T[i, n + k] = object_time(rvw, s, P, G, nl, nc, i, k, t)
                    Q[i, n + k] = seq
                    seq += 1
    seq_[0] = seq


@kernel
def _best(T, Q, n, lo, hi, pairs):
    """First entry pooltool's ``min`` over a cache meets: least time, then least seq."""
    bt_, bq, ba, bb = np.inf, np.iinfo(np.int64).max, -1, -1
    bad = False
    for i in range(n):
        for c in range(i + 1 if pairs else lo, hi):
            t = T[i, c]
            if t != t:
                bad = True
            elif t < bt_ or (t == bt_ and Q[i, c] < bq):
                bt_, bq, ba, bb = t, Q[i, c], i, c
    return bt_, ba, bb, bad


@kernel
def evolve_all(rvw, s, bt, P, t_now, t_event):
    """pooltool's ``_SimulationState.evolve``: every ball moved ``t_event - t_now``."""
    dt = t_event - t_now
    for i in range(rvw.shape[0]):
        if s[i] != STATIONARY and s[i] != POCKETED:
            new, _ = evolve_ball_motion(
                s[i], rvw[i], P[i, R_], P[i, M_], P[i, US_], P[i, USP_], P[i, UR_], P[i, G_], dt
            )
            rvw[i] = new
        bt[i] = t_now + dt


@kernel
def next_event(rvw, s, bt, P, G, cnt, T, Q, cand_i, cand_t, with_stick, t, t_stick):
    """pooltool's ``get_next_event`` on the refreshed caches, and (unless it ties across
    kinds or is an anomaly) every ball evolved to it. Returns ``(status, kind, i, j,
    time)``: for a transition ``j`` is its kind, for a table object its column."""
    n = rvw.shape[0]
    nl, nc, npk = cnt[0], cnt[1], cnt[2]
    tc = T.shape[1] - 1
    cand_t[:] = np.inf
    cand_i[:] = -1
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
        tk, ik, jk, badk = _best(T, Q, n, lo, hi, kind == BALL_BALL)
        cand_t[kind], cand_i[kind, 0], cand_i[kind, 1] = tk, ik, jk
        bad = bad or badk
    first = STICK if with_stick else TRANSITION
    for c in range(first + 1, 6):
        if cand_t[c] < cand_t[first]:
            first = c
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
