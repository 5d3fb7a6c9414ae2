"""The physics bridge: simulate one shot of a :class:`TableState` with pooltool.

Physics is pooltool's. This module builds a ``System`` straight from the state's arrays
(no deep copy of a table per call), runs it with a deterministic ``max_events`` cap
through :func:`run_pooltool` (by default :mod:`pool_marl.engine`, the whole shot in
compiled code, bit-identical to ``pooltool.simulate``; or stock pooltool), and reads the
events back as a :class:`ShotEvents` (from the compiled loop's event log, or from the
``System``'s events).
"""

from __future__ import annotations

import os
import threading

import attrs
import numpy as np

import pooltool as pt
from pooltool.events import EventType
from pooltool.objects.ball.datatypes import BallOrientation, BallState

from pool_marl import jit_cache
from pool_marl.engine import loop
from pool_marl.engine import shot as compiled
from pool_marl.engine.log import ShotLog
from pool_marl.action import Action
from pool_marl.noise import NoiseModel
from pool_marl.table_state import BALL_IDS, BALL_INDEX, BALL_PARAMS, CUE, R, TABLE, TableState

MAX_EVENTS: int = 5000
"""Default event cap of one shot: pooltool stops every ball where it stands once a shot
has more events. Deterministic, unlike a wall clock. Measured on 150 random shots into a
full rack: median 146 events, p99 about 1300, max 3769 (2.9 s); so the cap almost never
binds and bounds a runaway shot to a few seconds."""

ENGINES = ("compiled", "stock")
"""The engines a shot can run on (``engine=``): the compiled loop of
:mod:`pool_marl.engine`, or stock ``pooltool.simulate``; the same events bit for bit."""
STOCK_POOLTOOL: bool = os.environ.get("POOL_MARL_STOCK_POOLTOOL") == "1"
"""``POOL_MARL_STOCK_POOLTOOL=1`` makes stock pooltool the default engine."""
ENGINE: str = "stock" if STOCK_POOLTOOL else "compiled"
"""The engine of a shot that names none."""


def engine_name(engine: str | None) -> str:
    """``engine`` checked (None: :data:`ENGINE`)."""
    if engine is None:
        return ENGINE
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)}, not {engine!r}")
    return engine

_ORIENTATION = BallOrientation(pos=(1.0, 1.0, 1.0, 1.0), sphere=(1.0, 0.0, 0.0, 0.0))
_POCKETED = pt.constants.pocketed


@attrs.frozen
class ShotEvents:
    """What happened in one simulated shot, as plain data.

    Attributes:
        action: the action actually played (after noise and clipping).
        first_contact: the first object ball the cue ball hit, or None.
        first_contact_time: when it hit it (s), or None.
        cushions: ``(ball_id, time)`` of every ball-cushion contact, in time order.
        pocketed: ``(ball_id, pocket_id, time)`` of every ball pocketed, in time order.
        final: the state after the shot: balls where they stopped, game fields
            unchanged (judging the shot is the ruleset's job).
        n_events: pooltool events in the shot (the null markers not counted).
        capped: the shot reached the event cap and its balls were stopped.
        error: the message if pooltool raised; then ``final`` is the state before.
        requested: the strike asked for, before noise (as the ruleset prepared it).
        cue_path: ``(x, y)`` of the cue ball at every event it takes part in, up to
            its first contact with a ball (that event included, at the contact), in
            time order: where it went before the contact (the kitchen rule).
    """

    action: Action
    first_contact: str | None
    cushions: tuple[tuple[str, float], ...]
    pocketed: tuple[tuple[str, str, float], ...]
    final: TableState
    n_events: int = 0
    capped: bool = False
    error: str | None = None
    first_contact_time: float | None = None
    requested: Action | None = None
    cue_path: tuple[tuple[float, float], ...] = ()

    @property
    def pocketed_ids(self) -> tuple[str, ...]:
        return tuple(b for b, _, _ in self.pocketed)

    def touched_cushion(self, ball_id: str) -> bool:
        return any(b == ball_id for b, _ in self.cushions)


_RVW0 = np.zeros((3, 3))  # a ball at rest on the cloth, at (0, 0)
_RVW0[0, 2] = R


def _table() -> pt.Table:
    """The default table with pockets of its own (a simulation fills their ``contains``,
    the only part of a table it mutates)."""
    return attrs.evolve(TABLE, pockets={k: p.copy() for k, p in TABLE.pockets.items()})


def _ball(bid: str, rvw: np.ndarray) -> pt.Ball:
    return pt.Ball(id=bid, state=BallState(rvw, 0, 0.0), params=BALL_PARAMS, initial_orientation=_ORIENTATION)


class _Scratch(threading.local):
    """A table and a ``Ball`` per id of this thread, reused by every shot whose
    ``System`` is not kept (each shot resets the pockets' contents and the balls' states;
    the simulation itself resets the balls' histories)."""

    def __init__(self) -> None:
        self.table = _table()
        self.balls = {bid: _ball(bid, _RVW0.copy()) for bid in BALL_IDS}


_SCRATCH = _Scratch()


def build_system(state: TableState, action: Action | None = None, *, reuse: bool = False) -> pt.System:
    """A fresh pooltool ``System`` holding the balls on the table (pocketed ones left
    out), the default table with its own pockets, and the cue set to ``action``.

    ``reuse``: the table and balls are this thread's scratch ones, valid until the next
    ``reuse`` call (the shot path's, when the System is not kept)."""
    if reuse:
        table, pool = _SCRATCH.table, _SCRATCH.balls
        for p in table.pockets.values():
            if p.contains:
                p.contains.clear()
    else:
        table, pool = _table(), None
    balls = {}
    xy = state.xy.tolist()
    for i, off in enumerate(state.pocketed.tolist()):
        if off:
            continue
        bid = BALL_IDS[i]
        rvw = _RVW0.copy()
        rvw[0, 0], rvw[0, 1] = xy[i]
        if pool is None:
            balls[bid] = _ball(bid, rvw)
        else:  # its history: every simulation resets it (stock) or leaves it empty (ours)
            ball = balls[bid] = pool[bid]
            ball.state = BallState(rvw, 0, 0.0)
    cue = pt.Cue(cue_ball_id=CUE)
    if action is not None:
        cue.set_state(V0=action.V0, phi=action.phi, theta=action.theta, a=action.a, b=action.b)
    return pt.System(cue=cue, table=table, balls=balls)


_NULL, _CONTACT, _CUSHION, _POCKET, _OTHER = range(5)
_KIND = {EventType.NONE: _NULL, EventType.BALL_BALL: _CONTACT, EventType.BALL_LINEAR_CUSHION: _CUSHION,
         EventType.BALL_CIRCULAR_CUSHION: _CUSHION, EventType.BALL_POCKET: _POCKET}
"""What :func:`read_events` reads of each event type (the rest: counted only)."""


def read_events(state: TableState, played: Action, system: pt.System | ShotLog, max_events: int, *,
                requested: Action | None = None) -> ShotEvents:
    """Read a simulated ``system`` (``played`` from ``state``), or the compiled loop's
    event log of it, into a :class:`ShotEvents`."""
    if isinstance(system, ShotLog):
        return _read_log(state, played, system, max_events, requested)
    first, t_first = None, None
    cushions, pocketed, path = [], [], []
    n = 0  # events, the null markers not counted
    for e in system.events:
        kind = _KIND.get(e.event_type, _OTHER)
        if kind == _NULL:
            continue
        n += 1
        if first is None:
            for a in e.agents:
                if a.id == CUE and a.initial is not None:
                    path.append(tuple(a.initial.state.rvw[0, :2].tolist()))
        if kind == _CONTACT:
            if first is None:
                x, y = e.agents[0].id, e.agents[1].id
                if x == CUE or y == CUE:
                    first, t_first = (y if x == CUE else x), float(e.time)
        elif kind == _CUSHION:
            cushions.append((e.agents[0].id, float(e.time)))
        elif kind == _POCKET:
            pocketed.append((e.agents[0].id, e.agents[1].id, float(e.time)))
    xy = state.xy.tolist()
    pk = state.pocketed.tolist()
    sunk = {b for b, _, _ in pocketed}  # a capped shot stops every ball, pocketed ones too
    for bid, ball in system.balls.items():
        i = BALL_INDEX[bid]
        st = ball.state
        if st.s == _POCKETED or bid in sunk:
            pk[i] = True
            xy[i] = [0.0, 0.0]
        else:
            xy[i] = st.rvw[0, :2].tolist()
    # pooltool stops a shot once its (max_events + 2)-th event is resolved; a shot that
    # ends by itself has at most max_events + 1 (the two null markers not counted).
    return ShotEvents(
        action=played,
        first_contact=first,
        cushions=tuple(cushions),
        pocketed=tuple(pocketed),
        final=state.replace(xy=np.array(xy), pocketed=np.array(pk)),
        n_events=n,
        capped=max_events > 0 and n > max_events + 1,
        first_contact_time=t_first,
        requested=requested,
        cue_path=tuple(path),
    )


def _read_log(state: TableState, played: Action, log: ShotLog, max_events: int,
              requested: Action | None) -> ShotEvents:
    """:func:`read_events` of the compiled loop's notes of a shot (no pooltool objects)."""
    first = t_first = None
    cushions, pocketed, path = [], [], []
    ids, objects = log.slot_ids, log.objects
    for (what, slot, pocket), (t, x, y) in zip(*log.notes):
        if what == _NOTE_CUSHION:
            cushions.append((ids[slot], t))
        elif what == _NOTE_PATH:
            path.append((x, y))
        elif what == _NOTE_SUNK:
            pocketed.append((ids[slot], objects[pocket].id, t))
        else:
            first, t_first = ids[slot], t
    n = log.n_events
    return ShotEvents(
        action=played,
        first_contact=first,
        cushions=tuple(cushions),
        pocketed=tuple(pocketed),
        final=state.replace(xy=log.xy, pocketed=log.pocketed),
        n_events=n,
        capped=max_events > 0 and n > max_events + 1,
        first_contact_time=t_first,
        requested=requested,
        cue_path=tuple(path),
    )


_NOTE_CUSHION, _NOTE_PATH, _NOTE_SUNK = loop.CUSHION, loop.PATH, loop.SUNK
_TABLES = compiled.Tables(BALL_IDS, [BALL_PARAMS] * len(BALL_IDS), TABLE, CUE, pt.Cue(cue_ball_id=CUE).specs)
"""The compiled loop's view of every shot's table: :func:`build_system`'s balls, table and cue."""


def compiled_logs(states, played, max_events: int) -> list:
    """The compiled loop's :class:`ShotLog` of every shot (``played[b]`` from
    ``states[b]``), straight from the states' arrays (no pooltool object), in one call
    without the GIL; or, for a shot stock pooltool must run, why (a string). Counts
    nothing and builds no System (:func:`run_pooltool` builds one for a string)."""
    XY = np.array([s.xy for s in states])
    ON = ~np.array([s.pocketed for s in states])
    C = np.array([(a.V0, a.phi, a.theta, a.a, a.b) for a in played], dtype=np.float64).reshape(len(played), 5)
    try:
        return compiled.run_tables(_TABLES, XY, ON, C, max_events)
    except Exception as e:  # noqa: BLE001  stock decides: the same result, or the same error
        return [repr(e)] * len(played)


def run_pooltool(state: TableState, played: Action, max_events: int, *, engine: str = "compiled",
                 keep: bool = False, log: ShotLog | str | None = None) -> ShotLog | pt.System:
    """The one simulation of every shot: ``played`` from ``state`` on ``engine``; what
    :func:`read_events` reads. The compiled engine returns its event log and builds no
    System, unless the shot is ``keep`` (a System simulated with its events and
    histories, equal to stock's) or is handed to stock pooltool (``log``: the compiled
    loop's answer if already asked, a string for stock). Stock pooltool simulates a
    fresh System."""
    if engine == "compiled" and not keep:
        if log is None:
            log = compiled_logs([state], [played], max_events)[0]
        if isinstance(log, ShotLog):
            return log
    system = build_system(state, played, reuse=not keep)
    if engine == "stock":
        pt.simulate(system, inplace=True, max_events=max_events)
    elif keep:
        compiled.simulate(system, inplace=True, max_events=max_events)
    else:
        compiled.stock_in_place(system, max_events, log)
    return system


def _simulated(state: TableState, action: Action, rng: np.random.Generator | None, noise,
               max_events: int, keep: bool, engine: str | None = None) -> tuple[ShotEvents, pt.System | None]:
    """The shot's events and, if ``keep``, its simulated ``System`` with the balls'
    histories. Otherwise no System is built (the compiled loop) or it is freed before
    the collector runs again, so none of its objects is ever walked by a collection."""
    if not isinstance(action, Action):
        raise TypeError(f"simulate: expected an Action, got {type(action).__name__} "
                        "(a ruleset's prepare() turns a player's action into one)")
    engine = engine_name(engine)
    played = noisy(action, rng, noise)
    with compiled.collector_paused():
        return shot_events(state, played, action, max_events, engine, keep)


def shot_events(state: TableState, played: Action, action: Action, max_events: int, engine: str,
                keep: bool = False, log: ShotLog | str | None = None) -> tuple[ShotEvents, pt.System | None]:
    """The events of ``played`` (``action`` after its noise) from ``state`` on
    ``engine``, and the simulated ``System`` if ``keep`` (the part of a shot after the
    noise draw; :mod:`pool_marl.batch` passes the compiled loop's ``log`` it got for the
    shot). A failing simulation must not kill a game: its message goes to
    ``ShotEvents.error`` (the ruleset judges it); only :func:`run_pooltool` is guarded,
    our own event reading is not."""
    jit_cache.notice_once()
    try:
        result = run_pooltool(state, played, max_events, engine=engine, keep=keep, log=log)
    except Exception as e:  # noqa: BLE001 - pooltool's failure, reported in ShotEvents.error
        return ShotEvents(played, None, (), (), state, error=f"{type(e).__name__}: {e}", requested=action), None
    shot = read_events(state, played, result, max_events, requested=action)
    if engine == "compiled" and isinstance(result, ShotLog):
        compiled.STATS["compiled"] += 1
    return shot, result if keep else None


def noisy(action: Action, rng: np.random.Generator | None, noise) -> Action:
    """``action`` with ``noise`` (a :class:`NoiseModel` or a spec) drawn from ``rng``."""
    model = NoiseModel.from_spec(noise)
    if model is None:
        return action
    if rng is None:
        raise ValueError("simulate: noise is on but no rng was given")
    return action.with_strike(model.apply(action.to_array(), rng))


def simulate_system(
    state: TableState,
    action: Action,
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    *,
    max_events: int = MAX_EVENTS,
    engine: str | None = None,
) -> tuple[ShotEvents, pt.System]:
    """:func:`simulate`, also returning the simulated pooltool ``System`` with every
    ball's history (the route for rendering a shot's trajectories)."""
    return _simulated(state, action, rng, noise, max_events, True, engine)


def simulate(
    state: TableState,
    action: Action,
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    *,
    max_events: int = MAX_EVENTS,
    engine: str | None = None,
) -> ShotEvents:
    """Simulate one shot from ``state``.

    Args:
        state: the table before the shot.
        action: the intended strike (not range-checked: a ruleset's ``prepare``
            validates and clips a player's action).
        rng: the generator the noise is drawn from (required when noise is on).
        noise: a :class:`NoiseModel` or a spec for :meth:`NoiseModel.from_spec`
            (default: no noise).
        max_events: pooltool's deterministic event cap (0 = none).
        engine: ``"compiled"`` or ``"stock"`` (see :data:`ENGINES`; default
            :data:`ENGINE`): the same events bit for bit.

    Returns:
        The shot's :class:`ShotEvents`. A pooltool exception does not propagate: it is
        reported in ``ShotEvents.error`` (the state is unchanged).
    """
    return _simulated(state, action, rng, noise, max_events, False, engine)[0]
