"""The physics bridge: simulate one shot of a :class:`TableState` with pooltool.

Physics is pooltool's. This module builds a ``System`` straight from the state's arrays
(no deep copy of a table per call), runs it with a deterministic ``max_events`` cap
through :data:`run_pooltool` (our compiled re-implementation of pooltool's event loop,
bit-identical to ``pooltool.simulate``), and reads the events back as a
:class:`ShotEvents`.
"""

from __future__ import annotations

import os

import attrs
import numpy as np

import pooltool as pt
from pooltool.events import EventType
from pooltool.objects.ball.datatypes import BallOrientation, BallState

from pool_marl import fast_simulate
from pool_marl.action import Action
from pool_marl.noise import NoiseModel
from pool_marl.table_state import BALL_IDS, BALL_INDEX, BALL_PARAMS, CUE, R, TABLE, TableState

MAX_EVENTS: int = 5000
"""Default event cap of one shot: pooltool stops every ball where it stands once a shot
has more events. Deterministic, unlike a wall clock. Measured on 150 random shots into a
full rack: median 146 events, p99 about 1300, max 3769 (2.9 s); so the cap almost never
binds and bounds a runaway shot to a few seconds."""

STOCK_POOLTOOL: bool = os.environ.get("POOL_MARL_STOCK_POOLTOOL") == "1"
"""Set ``POOL_MARL_STOCK_POOLTOOL=1`` to simulate with stock ``pooltool.simulate``."""
run_pooltool = pt.simulate if STOCK_POOLTOOL else fast_simulate.simulate
"""The one pooltool call of every shot: :func:`pool_marl.fast_simulate.simulate` (the
same events bit for bit, several times faster) or, with the switch, stock pooltool."""

_ORIENTATION = BallOrientation(pos=(1.0, 1.0, 1.0, 1.0), sphere=(1.0, 0.0, 0.0, 0.0))
_CUSHION_EVENTS = (EventType.BALL_LINEAR_CUSHION, EventType.BALL_CIRCULAR_CUSHION)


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

    @property
    def pocketed_ids(self) -> tuple[str, ...]:
        return tuple(b for b, _, _ in self.pocketed)

    def touched_cushion(self, ball_id: str) -> bool:
        return any(b == ball_id for b, _ in self.cushions)


def build_system(state: TableState, action: Action | None = None) -> pt.System:
    """A fresh pooltool ``System`` holding the balls on the table (pocketed ones left
    out), the default table with its own pockets, and the cue set to ``action``."""
    balls = {}
    for i in np.flatnonzero(~state.pocketed):
        rvw = np.zeros((3, 3))
        rvw[0, :2] = state.xy[i]
        rvw[0, 2] = R
        bid = BALL_IDS[i]
        balls[bid] = pt.Ball(
            id=bid,
            state=BallState(rvw, 0, 0.0),
            params=BALL_PARAMS,
            initial_orientation=_ORIENTATION,
        )
    # Pockets are the only part of a table a simulation mutates (their ``contains``).
    table = attrs.evolve(TABLE, pockets={k: p.copy() for k, p in TABLE.pockets.items()})
    cue = pt.Cue(cue_ball_id=CUE)
    if action is not None:
        cue.set_state(V0=action.V0, phi=action.phi, theta=action.theta, a=action.a, b=action.b)
    return pt.System(cue=cue, table=table, balls=balls)


def read_events(state: TableState, played: Action, system: pt.System, max_events: int, *,
                requested: Action | None = None) -> ShotEvents:
    """Read a simulated ``system`` (``played`` from ``state``) into a :class:`ShotEvents`."""
    first, t_first = None, None
    cushions, pocketed = [], []
    for e in system.events:
        et = e.event_type
        if et == EventType.BALL_BALL:
            if first is None and CUE in e.ids:
                first = e.ids[1] if e.ids[0] == CUE else e.ids[0]
                t_first = float(e.time)
        elif et in _CUSHION_EVENTS:
            cushions.append((e.ids[0], float(e.time)))
        elif et == EventType.BALL_POCKET:
            pocketed.append((e.ids[0], e.ids[1], float(e.time)))
    xy = state.xy.copy()
    pk = state.pocketed.copy()
    sunk = {b for b, _, _ in pocketed}  # a capped shot stops every ball, pocketed ones too
    for bid, ball in system.balls.items():
        i = BALL_INDEX[bid]
        if ball.state.s == pt.constants.pocketed or bid in sunk:
            pk[i] = True
            xy[i] = 0.0
        else:
            xy[i] = ball.state.rvw[0][:2]
    # pooltool stops a shot once its (max_events + 2)-th event is resolved; a shot that
    # ends by itself has at most max_events + 1 (the two null markers not counted).
    n = sum(e.event_type != EventType.NONE for e in system.events)
    return ShotEvents(
        action=played,
        first_contact=first,
        cushions=tuple(cushions),
        pocketed=tuple(pocketed),
        final=state.with_balls(xy, pk),
        n_events=n,
        capped=max_events > 0 and n > max_events + 1,
        first_contact_time=t_first,
        requested=requested,
    )


def _event_loop(system: pt.System, max_events: int) -> str | None:
    """Simulate ``system`` in place with :data:`run_pooltool`. Returns None, or the
    message if it raised (a failing simulation must not kill a game; the ruleset judges
    it). Only this call is guarded: our own event reading is not."""
    try:
        run_pooltool(system, inplace=True, max_events=max_events)
    except Exception as e:  # noqa: BLE001 - pooltool's failure, reported in ShotEvents.error
        return f"{type(e).__name__}: {e}"
    return None


def simulate_system(
    state: TableState,
    action: Action,
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    *,
    max_events: int = MAX_EVENTS,
) -> tuple[ShotEvents, pt.System]:
    """:func:`simulate`, also returning the simulated pooltool ``System`` (the route
    for rendering a shot's trajectories)."""
    if not isinstance(action, Action):
        raise TypeError(f"simulate: expected an Action, got {type(action).__name__} "
                        "(a ruleset's prepare() turns a player's action into one)")
    model = NoiseModel.from_spec(noise)
    played = action
    if model is not None:
        if rng is None:
            raise ValueError("simulate: noise is on but no rng was given")
        played = action.with_strike(model.apply(action.to_array(), rng))
    system = build_system(state, played)
    error = _event_loop(system, max_events)
    if error is not None:
        shot = ShotEvents(played, None, (), (), state, error=error, requested=action)
    else:
        shot = read_events(state, played, system, max_events, requested=action)
    return shot, system


def simulate(
    state: TableState,
    action: Action,
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    *,
    max_events: int = MAX_EVENTS,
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

    Returns:
        The shot's :class:`ShotEvents`. A pooltool exception does not propagate: it is
        reported in ``ShotEvents.error`` (the state is unchanged).
    """
    return simulate_system(state, action, rng, noise, max_events=max_events)[0]
