"""One shot through the compiled loop, from a pooltool ``System``: its arrays built,
:func:`pool_marl.engine.loop.run` called (once, unless its log fills), the result as a :class:`~pool_marl.engine.log.ShotLog`; and
:func:`simulate`, a drop-in for ``pooltool.simulate`` on top of it.

Whatever the compiled loop does not reproduce bit for bit is handed to stock pooltool
from the untouched input, so its outcome is stock's by construction, and counted in
:data:`STATS`: a model other than pooltool's defaults, ``t_final`` or a custom
``include``, balls moving at the start, two kinds of event at exactly the same time
(pooltool then ranks them by energy), a NaN or time running backwards, and a resolver
meeting one of pooltool's failing assertions (stock then raises the same error)."""

from __future__ import annotations

import contextlib
import gc
import itertools

import numpy as np

import pooltool as pt
import pooltool.constants as const
import pooltool.evolution.event_based.simulate as _stock
from pooltool.evolution.continuous import continuize
from pooltool.evolution.event_based.config import INCLUDED_EVENTS
from pooltool.physics.resolve.ball_ball.frictional_inelastic import FrictionalInelastic
from pooltool.physics.resolve.ball_ball.friction import AlciatoreBallBallFriction
from pooltool.physics.resolve.ball_cushion.stronge_compliant.model import (
    StrongeCompliantCircular,
    StrongeCompliantLinear,
)
from pooltool.physics.resolve.ball_pocket import CanonicalBallPocket
from pooltool.physics.resolve.stick_ball.instantaneous_point import InstantaneousPoint
from pooltool.physics.resolve.transition import CanonicalTransition

from pool_marl.engine import loop as L
from pool_marl.engine.log import ShotLog
from pool_marl.engine.search import N_PARAMS


STATS: dict = {"compiled": 0, "stock": 0, "last_reason": None, "reasons": {}}
"""Shots run by the compiled loop, shots handed to stock pooltool, and why."""

LOG_ROWS = 32
"""Event-log rows :func:`run_tables` starts with per shot (the log doubles when full)."""

_REASONS = {L.TIED: "tie between kinds of event", L.ANOMALOUS: "NaN or time backwards",
            L.REFUSED: "a resolver's assertion fails"}


class Fallback(Exception):
    """The shot leaves the path the compiled loop reproduces: stock pooltool runs it."""


@contextlib.contextmanager
def collector_paused():
    """Python's cyclic garbage collector off for the block (and back as it was after).

    The shot makes no reference cycles, so a collection during it only costs time. A
    caller that also drops the simulated ``System`` inside the block frees its objects
    before any collection meets them."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()


def _models(engine):
    """The parameters of pooltool's default models, or None for any other model."""
    r = engine.resolver
    if not (type(r.ball_ball) is FrictionalInelastic and type(r.ball_ball.friction) is AlciatoreBallBallFriction
            and type(r.ball_linear_cushion) is StrongeCompliantLinear
            and type(r.ball_circular_cushion) is StrongeCompliantCircular
            and type(r.ball_pocket) is CanonicalBallPocket and type(r.stick_ball) is InstantaneousPoint
            and type(r.transition) is CanonicalTransition):
        return None
    f, st = r.ball_ball.friction, r.stick_ball
    mp = np.empty(L.N_MP)
    mp[L.FRIC_A], mp[L.FRIC_B], mp[L.FRIC_C] = f.a, f.b, f.c
    mp[L.ENGLISH], mp[L.SQUIRT] = st.english_throttle, st.squirt_throttle
    mp[L.OMEGA_LINEAR], mp[L.OMEGA_CIRCULAR] = r.ball_linear_cushion.omega_ratio, r.ball_circular_cushion.omega_ratio
    return mp


_GEOMETRY: dict = {}


def _geometry(table):
    """The table as arrays: linear cushions (lx, ly, l0, p1, p2, direction), then
    circular ones (a, b, r, centre), then pockets (a, b, r, depth), one row each, their counts,
    and the objects in the same order (the order pooltool's loops visit them). The rows
    are cached per cushion set and pocket objects (whose geometry a shot never
    changes)."""
    cushions = table.cushion_segments
    pockets = list(table.pockets.values()) if table.has_pockets else []
    key = (id(cushions), tuple(map(id, pockets)))
    hit = _GEOMETRY.get(key)
    if hit is None or hit[0] is not cushions or any(a is not b for a, b in zip(hit[4], pockets)):
        lin = list(cushions.linear.values()) if table.has_linear_cushions else []
        circ = list(cushions.circular.values()) if table.has_circular_cushions else []
        G = np.zeros((len(lin) + len(circ) + len(pockets), 10))
        for k, c in enumerate(lin):
            G[k, :3] = c.lx, c.ly, c.l0
            G[k, 3:6], G[k, 6:9], G[k, 9] = c.p1, c.p2, c.direction
        for k, c in enumerate(circ, start=len(lin)):
            G[k, :3] = c.a, c.b, c.radius
            G[k, 3:6] = c.center
        for k, p in enumerate(pockets, start=len(lin) + len(circ)):
            G[k, :4] = p.a, p.b, p.radius, p.depth
        if len(_GEOMETRY) > 16:
            _GEOMETRY.clear()
        hit = _GEOMETRY[key] = (cushions, G, np.array([len(lin), len(circ), len(pockets)], dtype=np.int64),
                                lin + circ, pockets)
    _, G, cnt, objects, _ = hit
    return G, cnt, objects + pockets


def _params(b) -> list[float]:
    return _params_of(b.params)


def run_log(shot: pt.System, engine=None, max_events: int = 0, history: bool = False) -> ShotLog:
    """Run ``shot`` (not modified) through the compiled loop. Raises :class:`Fallback`
    where stock pooltool must run it instead."""
    engine = engine or _stock.DEFAULT_ENGINE
    mp = _models(engine)
    if mp is None:
        raise Fallback("a model other than pooltool's defaults")
    balls = list(shot.balls.values())
    ids = tuple(b.id for b in balls)
    cue = shot.cue
    if not balls or cue.cue_ball_id not in ids:
        raise Fallback("no cue ball")
    n = len(balls)
    rvw = np.array([b.state.rvw for b in balls], dtype=np.float64)
    s = np.array([b.state.s for b in balls], dtype=np.int64)
    if any(x not in (const.stationary, const.pocketed) for x in s.tolist()):
        raise Fallback("balls moving at the start")
    P = np.array([_params(b) for b in balls], dtype=np.float64).reshape(n, N_PARAMS)
    if L.any_energy(rvw, P):
        raise Fallback("balls moving at the start")
    bt = np.array([b.state.t for b in balls], dtype=np.float64)
    G, cnt, objects = _geometry(shot.table)
    C = np.array([cue.V0, cue.phi, cue.theta, cue.a, cue.b, cue.specs.M, cue.specs.end_mass], dtype=np.float64)
    T, Q, LZ, PR, PM, PT, E, LS, LT = L.init_state(n, n + len(objects) + 1)
    cap = 64 if max_events <= 0 else min(max_events + 3, 1024)
    LI = np.zeros((cap, L.N_LI), dtype=np.int64)
    LF = np.zeros((cap, L.N_LF))
    H = np.empty((cap + 2 if history else 1, n, 3, 3))
    Hs = np.empty((H.shape[0], n), dtype=np.int64)
    cue_i = ids.index(cue.cue_ball_id)
    while True:
        status = L.run(rvw, s, bt, P, G, cnt, C, mp, cue_i, max_events, T, Q, LZ, PR, PM, PT, E, LS, LT, LI, LF, H, Hs,
                       history)
        if status == L.LOG_FULL:
            LI = np.concatenate([LI, np.zeros_like(LI)])
            LF = np.concatenate([LF, np.zeros_like(LF)])
            if history:
                H = np.concatenate([H, np.empty_like(H)])
                Hs = np.concatenate([Hs, np.empty_like(Hs)])
        elif status in (L.FINISHED, L.CAPPED):
            break
        else:
            raise Fallback(_REASONS[status])
    K = int(LS[L.N_LOGGED])
    return ShotLog(ids, LI, LF, K, rvw, s, status == L.CAPPED, objects, int(cnt[0]), int(cnt[1]),
                   H if history else None, Hs if history else None, tuple(LS[L.CALLS:L.CALLS + 4].tolist()))


class Tables:
    """The fixed part of many shots on one table: the balls' ids and parameters per slot,
    the table's rows and objects, the cue's specs (a shot's table gives which slots are
    on it, their positions and the strike).

    Attributes:
        ids: the slots' ball ids; ``cue``: the cue ball's slot.
        P: the slots' ball parameters (one row each, :data:`search.N_PARAMS` columns).
        G, cnt, objects: :func:`_geometry` of the table.
        M, end_mass: the cue's mass and its end mass.
    """

    def __init__(self, ids, params, table, cue_ball_id: str, cue_specs) -> None:
        self.ids = tuple(ids)
        self.cue = self.ids.index(cue_ball_id)
        self.P = np.array([_params_of(p) for p in params], dtype=np.float64).reshape(len(self.ids), N_PARAMS)
        self.G, self.cnt, self.objects = _geometry(table)
        self.M, self.end_mass = cue_specs.M, cue_specs.end_mass


def _params_of(p) -> list[float]:
    return [p.R, p.m, p.u_s, p.u_sp, p.u_r, p.g, p.e_b, p.f_c, p.e_c]


def run_tables(tables: Tables, XY: np.ndarray, ON: np.ndarray, C: np.ndarray, max_events: int = 0,
               engine=None) -> list:
    """The shots of many tables at rest through the compiled loop, in one call that
    holds no GIL while the shots run: shot ``b`` has the balls of the slots where
    ``ON[b]`` (at ``XY[b]``) and the strike ``C[b]`` (``V0, phi, theta, a, b``; the
    cue's specs are appended). Returns per shot its :class:`ShotLog`, or why stock
    pooltool must run it instead (its ``System`` is then the caller's to build), as
    :func:`run_log` gives them for the System of that table. Counts nothing."""
    mp = _models(engine or _stock.DEFAULT_ENGINE)
    n = len(ON)
    if mp is None:
        return ["a model other than pooltool's defaults"] * n
    CC = np.empty((n, L.N_C))
    CC[:, :5] = C
    CC[:, L.CUE_M], CC[:, L.END_MASS] = tables.M, tables.end_mass
    XY = np.ascontiguousarray(XY, dtype=np.float64)
    ON = np.ascontiguousarray(ON, dtype=np.bool_)
    slots = ON.shape[1]
    RVW = np.empty((n, slots, 3, 3))
    S = np.empty((n, slots), dtype=np.int64)
    XYF = np.empty((n, slots, 2))
    PKF = np.empty((n, slots), dtype=np.bool_)
    OUT = np.empty((n, L.N_OUT), dtype=np.int64)
    LI, LF, NI, NF = L.run_tables(XY, ON, tables.P, tables.G, tables.cnt, CC, mp, tables.cue, max_events,
                                  LOG_ROWS * n, RVW, S, XYF, PKF, OUT)
    rows = OUT.tolist()
    noted = rows[-1][L.FIRST_NOTE] + rows[-1][L.NOTES] if n else 0
    ni, nf = NI[:noted].tolist(), NF[:noted].tolist()  # the notes of every shot, as Python numbers at once
    out: list = []
    ids, objects, nl, nc = tables.ids, tables.objects, int(tables.cnt[0]), int(tables.cnt[1])
    on_ids: dict = {}  # the balls' ids by the table's slots on it
    for b, (status, logged, balls, first, note, notes, *calls) in enumerate(rows):
        if status == L.FINISHED or status == L.CAPPED:
            on = ON[b].tobytes()
            balls_ids = on_ids.get(on)
            if balls_ids is None:
                balls_ids = on_ids[on] = tuple(itertools.compress(ids, ON[b].tolist()))
            events = slice(first, first + logged)
            out.append(ShotLog(balls_ids, LI[events], LF[events], logged, RVW[b, :balls], S[b, :balls],
                               status == L.CAPPED, objects, nl, nc, None, None, tuple(calls), ids,
                               (ni[note:note + notes], nf[note:note + notes]), XYF[b], PKF[b]))
        else:
            out.append("no cue ball" if status == L.NO_CUE else _REASONS[status])
    return out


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

    ``history=False`` leaves every ball's ``history`` empty (a state per ball and
    event, only drawing reads them); the events and the final states are the same. A
    shot handed to stock pooltool keeps its history."""
    if not inplace:
        shot = shot.copy()
    engine = engine or _stock.DEFAULT_ENGINE
    if t_final is not None or include != INCLUDED_EVENTS:
        _count_stock("t_final or include")
        return _stock.simulate(shot, engine, True, continuous, dt, t_final, include, max_events)
    with collector_paused():
        try:
            log = run_log(shot, engine, max_events, history)
        except Exception as e:  # noqa: BLE001  stock decides: the same result, or the same error
            _count_stock(str(e) if isinstance(e, Fallback) else repr(e))
            _stock.simulate(shot, engine, True, False, None, None, include, max_events)
        else:
            STATS["compiled"] += 1
            balls = list(shot.balls.values())
            log.write_into(shot, balls, [b.state for b in balls], history)
    if continuous:
        continuize(shot, dt=0.01 if dt is None else dt, inplace=True)
    return shot


def stock_in_place(shot: pt.System, max_events: int, reason: str) -> None:
    """Stock pooltool simulates ``shot`` in place (its error, if any, propagates), counted
    with ``reason`` (why the compiled loop handed the shot over)."""
    _count_stock(reason)
    _stock.simulate(shot, None, True, False, None, None, INCLUDED_EVENTS, max_events)


def _count_stock(reason: str) -> None:
    STATS["stock"] += 1
    STATS["last_reason"] = reason
    STATS["reasons"][reason] = STATS["reasons"].get(reason, 0) + 1
