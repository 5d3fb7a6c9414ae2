"""pooltool's event loop, with the search for the next event compiled.

pooltool 0.6.0 finds each next event in Python: per event it walks every ball pair and
every ball-cushion and ball-pocket pair, looks each up in a dict cache and takes the
``min`` of every cache. :func:`simulate` runs the same algorithm with the ball states and
the per-pair event times held in arrays and one numba call per event that

1. updates the caches for the balls of the last event (the same entries pooltool
   invalidates, recomputed at the same time from the same states),
2. picks the next event as pooltool does: the earliest time; within a kind of event
   the entry pooltool's dict would meet first (entries are numbered as they are
   inserted, so the least number wins a tie),
3. evolves every ball to that time (pooltool's ``evolve_ball_motion``, interval by
   interval as pooltool chains it).

Collision times come from pooltool's numba kernels (``solve.ball_*_collision_time``) and
every event is resolved by the engine's own resolver on the ``System``'s balls (the
default Stronge cushion model by the same calls without its debug logging, see
:func:`_resolve_cushion`), so the events (types, times, ids, agent states), the ball
histories and the final states are bit-identical to stock ``pooltool.simulate``;
``tests/pool_marl/test_fast_simulate.py`` checks this event by event. Whatever lies
outside that path reruns the shot with stock pooltool from the untouched input, so its
outcome is stock's by construction: balls moving at the start, ``t_final`` or a custom
``include``, two kinds of event at exactly the same time (pooltool then ranks them by
energy; none occurred in the 2,000+ shots of the tests), a NaN or a time running
backwards, and any exception (pooltool's own assertions fail on a few shots; stock
then raises the same error).
"""

from __future__ import annotations

import contextlib
import gc
import math

import numpy as np
from numba import njit

import pooltool as pt
import pooltool.constants as const
import pooltool.evolution.event_based.simulate as _stock
from pooltool.events import (
    ball_ball_collision,
    ball_circular_cushion_collision,
    ball_linear_cushion_collision,
    ball_pocket_collision,
    null_event,
    rolling_spinning_transition,
    rolling_stationary_transition,
    sliding_rolling_transition,
    spinning_stationary_transition,
    stick_ball_collision,
)
from pooltool.evolution.continuous import continuize
from pooltool.evolution.event_based import solve
from pooltool.evolution.event_based.config import INCLUDED_EVENTS
from pooltool.objects.ball.datatypes import BallHistory, BallState
from pooltool.physics.evolve import evolve_ball_motion
from pooltool.physics.resolve.ball_cushion.stronge_compliant.model import (
    StrongeCompliantCircular,
    StrongeCompliantLinear,
)
from pooltool.physics.resolve.stronge_compliant import (
    resolve_collinear_compliant_frictional_inelastic_collision as _stronge_1d,
)
from pooltool.ptmath import get_ball_energy
from pooltool.ptmath.utils import (
    cross,
    decompose_normal_tangent,
    get_roll_time,
    get_slide_time,
    get_spin_time,
    norm3d,
    surface_velocity,
)

# Columns of the ball-parameter array P.
_R, _M, _US, _USP, _UR, _G = range(6)
# Candidate kinds, in the order pooltool lists its candidates.
STICK, TRANSITION, BALL_BALL, CIRCULAR, LINEAR, POCKET = range(6)
# Transition kinds (Q's last column).
NO_TRANSITION, SPIN_STAT, ROLL_STAT, ROLL_SPIN, SLIDE_ROLL = range(5)
# What advance reports besides an event to resolve.
OK, DONE, TIE, ANOMALY = range(4)

_TRANSITION_EVENTS = {
    SPIN_STAT: spinning_stationary_transition,
    ROLL_STAT: rolling_stationary_transition,
    ROLL_SPIN: rolling_spinning_transition,
    SLIDE_ROLL: sliding_rolling_transition,
}


@njit(cache=True)
def _moving(s):
    return s == const.sliding or s == const.rolling


@njit(cache=True)
def _mu(P, i, s):
    return P[i, _US] if s == const.sliding else P[i, _UR]


@njit(cache=True)
def _pair_time(rvw, s, P, i, j, t):
    """pooltool's ball-ball cache entry for balls ``i < j`` at time ``t``."""
    si, sj = s[i], s[j]
    if si == const.pocketed or sj == const.pocketed:
        return np.inf
    if not _moving(si) and not _moving(sj):
        return np.inf
    if norm3d(rvw[i, 0] - rvw[j, 0]) < P[i, _R] + P[j, _R]:
        return t
    return t + solve.ball_ball_collision_time(
        rvw[i], rvw[j], si, sj, _mu(P, i, si), _mu(P, j, sj),
        P[i, _M], P[j, _M], P[i, _G], P[j, _G], P[i, _R],
    )


@njit(cache=True)
def _object_time(rvw, s, P, G, nl, nc, i, k, t):
    """pooltool's cache entry for ball ``i`` and table object ``k`` (the linear
    cushions, then the circular ones, then the pockets) at time ``t``."""
    si = s[i]
    if not _moving(si):
        return np.inf
    mu, m, g, R = _mu(P, i, si), P[i, _M], P[i, _G], P[i, _R]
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


@njit(cache=True)
def _transition(rvw, s, bt, P, i):
    """pooltool's next transition of ball ``i`` (``_next_transition``): (time, kind)."""
    si = s[i]
    if si == const.stationary or si == const.pocketed:
        return np.inf, NO_TRANSITION
    if si == const.spinning:
        return bt[i] + get_spin_time(rvw[i], P[i, _R], P[i, _USP], P[i, _G]), SPIN_STAT
    if si == const.rolling:
        spin = get_spin_time(rvw[i], P[i, _R], P[i, _USP], P[i, _G])
        roll = get_roll_time(rvw[i], P[i, _UR], P[i, _G])
        return bt[i] + roll, (ROLL_SPIN if spin > roll else ROLL_STAT)
    if si == const.sliding:
        return bt[i] + get_slide_time(rvw[i], P[i, _R], P[i, _US], P[i, _G]), SLIDE_ROLL
    return np.nan, NO_TRANSITION


@njit(cache=True)
def _refresh(rvw, s, bt, P, G, cnt, T, Q, seq_, a, b, t):
    """Recompute what pooltool's caches drop after an event of balls ``a`` and ``b``
    (-1: none; ``a == -2``: every ball, the start), numbering the new entries in the
    order pooltool's dicts receive them."""
    n = rvw.shape[0]
    nl, nc, npk = cnt[0], cnt[1], cnt[2]
    every = a == -2
    tc = T.shape[1] - 1
    for i in range(n):
        if every or i == a or i == b:
            T[i, tc], Q[i, tc] = _transition(rvw, s, bt, P, i)
    bt[:] = t
    seq = seq_[0]
    for i in range(n):  # ball-ball, in itertools.combinations order
        for j in range(i + 1, n):
            if every or i == a or i == b or j == a or j == b:
                T[i, j] = _pair_time(rvw, s, P, i, j, t)
                Q[i, j] = seq
                seq += 1
    for lo, hi in ((0, nl), (nl, nl + nc), (nl + nc, nl + nc + npk)):
        for i in range(n):  # ball-major, then the table's dict order
            if every or i == a or i == b:
                for k in range(lo, hi):
                    T[i, n + k] = _object_time(rvw, s, P, G, nl, nc, i, k, t)
                    Q[i, n + k] = seq
                    seq += 1
    seq_[0] = seq


@njit(cache=True)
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


@njit(cache=True)
def evolve_all(rvw, s, bt, P, t_now, t_event):
    """pooltool's ``_SimulationState.evolve``: every ball moved ``t_event - t_now``."""
    dt = t_event - t_now
    for i in range(rvw.shape[0]):
        if s[i] != const.stationary and s[i] != const.pocketed:
            new, _ = evolve_ball_motion(
                s[i], rvw[i], P[i, _R], P[i, _M], P[i, _US], P[i, _USP], P[i, _UR], P[i, _G], dt
            )
            rvw[i] = new
        bt[i] = t_now + dt


@njit(cache=True)
def advance(rvw, s, bt, P, G, cnt, T, Q, seq, cand_i, cand_t, H, Hs, a, b, k, with_stick, t, t_stick):
    """One step of pooltool's loop after the event of balls ``a``, ``b`` at time ``t``
    was resolved: record the history row ``k``, refresh the caches, find the next event
    and (unless it ties or is an anomaly, for Python) evolve every ball to it.

    Returns ``(status, kind, i, j, time)``; the candidates of each kind are left in
    ``cand_i``, ``cand_t``, in pooltool's order."""
    n = rvw.shape[0]
    nl, nc, npk = cnt[0], cnt[1], cnt[2]
    _refresh(rvw, s, bt, P, G, cnt, T, Q, seq, a, b, t)
    H[k] = rvw
    Hs[k] = s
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


STATS: dict = {"fast": 0, "stock": 0, "last_reason": None}
"""Shots run by the compiled loop and shots handed to stock pooltool (diagnostics)."""


@contextlib.contextmanager
def collector_paused():
    """Python's cyclic garbage collector off for the block (and back as it was after).

    The event loop makes no reference cycles, so a collection during it only costs
    time: it would walk every ball state and event made so far. A caller that also
    drops the simulated ``System`` inside the block frees those objects before any
    collection meets them."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()


class _Fallback(Exception):
    """The shot leaves the path this loop reproduces: stock pooltool runs it."""


_GEOMETRY: dict = {}


def _geometry(table):
    """The table as arrays: linear cushions (lx, ly, l0, p1, p2, direction), then
    circular ones (a, b, r), then pockets (a, b, r), one row each, their counts, and the
    objects in the same order (the order pooltool's loops visit them). The cushion rows
    are cached per (immutable) cushion set."""
    cushions = table.cushion_segments
    pockets = list(table.pockets.values()) if table.has_pockets else []
    key = (id(cushions), tuple((p.id, p.a, p.b, p.radius) for p in pockets))
    hit = _GEOMETRY.get(key)
    if hit is None or hit[0] is not cushions:
        lin = list(cushions.linear.values()) if table.has_linear_cushions else []
        circ = list(cushions.circular.values()) if table.has_circular_cushions else []
        G = np.zeros((len(lin) + len(circ) + len(pockets), 10))
        for k, c in enumerate(lin):
            G[k, :3] = c.lx, c.ly, c.l0
            G[k, 3:6], G[k, 6:9], G[k, 9] = c.p1, c.p2, c.direction
        for k, c in enumerate(circ + pockets, start=len(lin)):
            G[k, :3] = c.a, c.b, c.radius
        if len(_GEOMETRY) > 16:
            _GEOMETRY.clear()
        hit = _GEOMETRY[key] = (cushions, G, np.array([len(lin), len(circ), len(pockets)], dtype=np.int64),
                                lin + circ)
    _, G, cnt, objects = hit
    return G, cnt, objects + pockets


def simulate(
    shot: pt.System,
    engine=None,
    inplace: bool = False,
    continuous: bool = False,
    dt: float | None = None,
    t_final: float | None = None,
    include=INCLUDED_EVENTS,
    max_events: int = 0,
    *,
    history: bool = True,
) -> pt.System:
    """Drop-in for ``pooltool.simulate`` (same arguments, same result, bit for bit).

    ``history=False`` (ours) leaves every ball's ``history`` empty (a state per ball and
    event, a fifth of a shot's objects, only drawing reads them); the events and the
    final states are the same. A shot handed to stock pooltool keeps its history."""
    if not inplace:
        shot = shot.copy()
    engine = engine or _stock.DEFAULT_ENGINE
    if t_final is not None or include != INCLUDED_EVENTS:
        return _stock.simulate(shot, engine, True, continuous, dt, t_final, include, max_events)
    balls = list(shot.balls.values())
    start = [b.state for b in balls]
    contains = {k: set(p.contains) for k, p in shot.table.pockets.items()}
    with collector_paused():
        try:
            _run(shot, engine, balls, start, max_events, history)
            STATS["fast"] += 1
        except Exception as e:  # noqa: BLE001  stock decides: same result, or the same error
            STATS["stock"] += 1
            STATS["last_reason"] = repr(e)
            for b, st in zip(balls, start):
                b.state = st
            for k, p in shot.table.pockets.items():
                p.contains.clear()
                p.contains.update(contains[k])
            shot.reset_history()
            _stock.simulate(shot, engine, True, False, None, None, include, max_events)
    if continuous:
        continuize(shot, dt=0.01 if dt is None else dt, inplace=True)
    return shot


def _run(shot, engine, balls, start, max_events, history):
    n = len(balls)
    ids = [b.id for b in balls]
    index = {b: i for i, b in enumerate(ids)}
    cue_id = shot.cue.cue_ball_id
    if n == 0 or cue_id not in index:
        raise _Fallback
    rvw = np.array([b.state.rvw for b in balls], dtype=np.float64)
    s = np.array([b.state.s for b in balls], dtype=np.int64)
    if any(x not in (const.stationary, const.pocketed) for x in s) or _has_energy(balls, rvw):
        raise _Fallback  # pooltool's loop is only reproduced from a table at rest
    P = np.array([[b.params.R, b.params.m, b.params.u_s, b.params.u_sp, b.params.u_r, b.params.g]
                  for b in balls], dtype=np.float64)
    G, cnt, objects = _geometry(shot.table)
    bt = np.array([b.state.t for b in balls], dtype=np.float64)
    width = n + len(objects) + 1
    T = np.full((n, width), np.inf)
    Q = np.zeros((n, width), dtype=np.int64)
    seq = np.zeros(1, dtype=np.int64)
    cand_i = np.empty((6, 2), dtype=np.int64)
    cand_t = np.empty(6)
    cap = 64 if max_events <= 0 else min(max_events + 3, 1024)
    H = np.empty((cap, n, 3, 3))
    Hs = np.empty((cap, n), dtype=np.int64)
    times = [0]  # pooltool's first null event and clock are the int 0
    events = [null_event(time=0)]
    resolver = engine.resolver
    cue = shot.cue
    cue_i = index[cue_id]
    a = b = -2  # the balls of the last event; -2: every ball, at the start
    shot_t = 0
    stick_t = None
    num_events = 0
    while True:
        k = len(times) - 1
        if k >= H.shape[0]:
            H = np.concatenate([H, np.empty_like(H)])
            Hs = np.concatenate([Hs, np.empty_like(Hs)])
        with_stick = shot_t == 0
        if with_stick and stick_t is None:
            stick_t = 0.0 if cue.V0 > 0 and not _has_energy(balls, rvw) else np.inf
        status, code, a, b, t_ev = advance(rvw, s, bt, P, G, cnt, T, Q, seq, cand_i, cand_t, H, Hs, a, b, k,
                                           with_stick, shot_t, np.inf if stick_t is None else stick_t)
        if status != OK and status != DONE:  # a tie across kinds, or an anomaly: stock decides
            raise _Fallback(status)
        if status == DONE:  # nothing left: pooltool closes with a null event
            events.append(null_event(time=shot_t))
            _finish(shot, balls, start, H, Hs, times, events, history)
            return
        if code == STICK:
            a = cue_i
        event = _event(code, a, b, t_ev, cue, balls, objects, n)
        involved = (a, b) if code == BALL_BALL else (a,)
        for i in involved:
            balls[i].state = BallState(rvw[i].copy(), s[i], bt[i])
        if code == LINEAR and type(resolver.ball_linear_cushion) is StrongeCompliantLinear:
            _resolve_cushion(resolver.ball_linear_cushion, event, balls[a], objects[b - n])
        elif code == CIRCULAR and type(resolver.ball_circular_cushion) is StrongeCompliantCircular:
            _resolve_cushion(resolver.ball_circular_cushion, event, balls[a], objects[b - n])
        else:
            resolver.resolve(shot, event)
        for i in involved:
            st = balls[i].state
            rvw[i] = st.rvw
            s[i] = st.s
            bt[i] = st.t
        events.append(event)
        times.append(t_ev)
        shot_t = t_ev
        if max_events > 0 and num_events > max_events:  # pooltool stops every ball
            k = len(times) - 1
            if k >= H.shape[0]:
                H = np.concatenate([H, np.empty_like(H)])
                Hs = np.concatenate([Hs, np.empty_like(Hs)])
            H[k] = rvw
            Hs[k] = s
            H[k, :, 1:] = 0.0
            Hs[k] = const.stationary
            events.append(null_event(time=shot_t))
            _finish(shot, balls, start, H, Hs, times, events, history)
            return
        num_events += 1
        if cue_i in involved:
            stick_t = None
        if code != BALL_BALL:
            b = -1


def _resolve_cushion(model, event, ball, cushion) -> None:
    """``Resolver.resolve`` of a cushion event under pooltool's Stronge compliant model
    (the default): the same snapshots, ``make_kiss`` and arithmetic, in the same order,
    without the model's debug logging, whose f-strings format numpy arrays on every
    call (most of a cushion event's time) whether or not anything is logged."""
    ball_agent, cushion_agent = event.agents
    ball_agent.set_initial(ball)
    cushion_agent.set_initial(cushion)
    model.make_kiss(ball, cushion)
    R = ball.params.R
    rvw = ball.state.rvw.copy()
    normal = cushion.get_normal_3d(ball.xyz)
    v_n_0, v_t_0, tangent = decompose_normal_tangent(surface_velocity(rvw, -normal, R), normal, True)
    beta_t, beta_n = 3.5, 1.0  # the sphere on a half-space, as in pooltool's model
    v_t_f, v_n_f = _stronge_1d(
        v_t_0=v_t_0, v_n_0=v_n_0, m=ball.params.m, beta_t=beta_t, beta_n=beta_n, mu=ball.params.f_c,
        e_n=ball.params.e_c, k_n=1e3, eta_squared=(beta_t / beta_n / model.omega_ratio**2),
    )
    dv_n = (v_n_f - v_n_0) / beta_n
    rvw[1] += dv_n * normal
    dv_t = (v_t_f - v_t_0) / beta_t
    rvw[1] += dv_t * tangent
    rvw[2] += (2.5 / R) * cross(-normal, dv_t * tangent)
    contact = v_n_f * normal + v_t_f * tangent
    assert _allclose(contact, surface_velocity(rvw, -normal, R))  # pooltool's own check
    rvw[1][2] = 0.0
    ball.state = BallState(rvw, const.sliding)
    ball.state.t = event.time
    ball_agent.set_final(ball)


def _allclose(x, y) -> bool:
    """``np.allclose(x, y)`` of two small float arrays, by numpy's own formula
    (``|x - y| <= atol + rtol * |y|`` for a finite ``y``, or ``x == y``), minus its
    per-call overhead."""
    return all((abs(a - b) <= 1e-08 + 1e-05 * abs(b) and math.isfinite(b)) or a == b
               for a, b in zip(x.tolist(), y.tolist()))


def _has_energy(balls, rvw) -> bool:
    return any(bool(get_ball_energy(rvw[i], b.params.R, b.params.m)) for i, b in enumerate(balls))


def _event(code, a, b, t, cue, balls, objects, n):
    if code == STICK:
        return stick_ball_collision(stick=cue, ball=balls[a], time=t)
    if code == TRANSITION:
        return _TRANSITION_EVENTS[b](balls[a], t)
    if code == BALL_BALL:
        return ball_ball_collision(balls[a], balls[b], t)
    obj = objects[b - n]
    if code == LINEAR:
        return ball_linear_cushion_collision(balls[a], obj, t)
    if code == CIRCULAR:
        return ball_circular_cushion_collision(balls[a], obj, t)
    return ball_pocket_collision(balls[a], obj, t)


def _finish(shot, balls, start, H, Hs, times, events, history):
    """Write pooltool's end state: per ball the history (the state at the start, one
    state per event, the last one again for the closing null event; empty unless
    ``history``), the final state; the events and the clock."""
    K = len(times)
    if not history:
        for i, ball in enumerate(balls):
            if K == 1:  # no event: the state it started in, its clock reset (as below)
                start[i].t = 0.0
                ball.state = start[i]
            else:
                ball.state = BallState(H[K - 1, i], Hs[K - 1, i], times[K - 1])
            if ball.history.states or ball.history_cts.states:
                ball.history, ball.history_cts = BallHistory(), BallHistory()
        shot.t = times[-1]
        shot.events = events
        return
    for i, ball in enumerate(balls):
        first = start[i]
        first.t = 0.0
        states = [first] + [BallState(H[k, i], Hs[k, i], times[k]) for k in range(1, K)]
        states.append(states[-1])
        ball.history = BallHistory(states)
        ball.history_cts = BallHistory()
        ball.state = states[-1]
    shot.t = times[-1]
    shot.events = events
