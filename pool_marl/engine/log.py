"""The event log of a compiled shot, read without pooltool objects, and turned into
pooltool's own ``Event`` and ball histories only when asked (drawing, replays, a kept
``System``), then equal to stock ``pooltool.simulate``'s.

Row ``k`` of the log is the ``k``-th event pooltool would resolve (its null markers
left out): its kind (:mod:`pool_marl.engine.search`'s codes), ball ``a``, the other
ball (ball-ball), the transition's kind or the table object's row, its time, and the
state (``rvw``, motion state, clock) of each ball before and after it."""

from __future__ import annotations

import attrs
import numpy as np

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
from pooltool.objects.ball.datatypes import BallHistory, BallState

from pool_marl.engine import loop as L
from pool_marl.engine import transition
from pool_marl.engine.search import BALL_BALL, LINEAR, POCKET, STICK, TRANSITION

_TRANSITION_EVENTS = {
    transition.SPIN_STAT: spinning_stationary_transition,
    transition.ROLL_STAT: rolling_stationary_transition,
    transition.ROLL_SPIN: rolling_spinning_transition,
    transition.SLIDE_ROLL: sliding_rolling_transition,
}


@attrs.define(eq=False)
class ShotLog:
    """What the compiled loop wrote for one shot.

    Attributes:
        ids: the balls' ids, in the System's order (the log's ball numbers).
        LI, LF: the log (``n_events`` rows are valid).
        rvw, s: every ball's final state; ``t``: the shot's clock at the end.
        H, Hs: the balls' states after each event (row ``k`` after event ``k - 1``),
            or None when the histories were not asked for.
        capped: the shot reached ``max_events`` and pooltool stopped every ball.
        objects: the table objects in the log's order (linear cushions, circular ones,
            pockets); ``n_linear``, ``n_circular``: how many of the first two.
        slot_ids, notes, xy, pocketed: what the judge reads, noted by the compiled loop
            for a shot of :func:`pool_marl.engine.shot.run_tables` (else None): the
            table's ball ids by slot; the notes (``(what, slot, pocket), (t, x, y)``
            lists, :data:`pool_marl.engine.loop.FIRST` ... ``PATH``, in event order);
            every slot's x, y and pocketed flag after the shot.
    """

    ids: tuple
    LI: np.ndarray
    LF: np.ndarray
    n_events: int
    rvw: np.ndarray
    s: np.ndarray
    capped: bool
    objects: list
    n_linear: int
    n_circular: int
    H: np.ndarray | None = None
    Hs: np.ndarray | None = None
    kernel_calls: tuple = (0, 0, 0, 0)
    """Collision-time kernels solved: ball-ball, linear cushion, circular cushion, pocket."""
    slot_ids: tuple | None = None
    notes: tuple | None = None
    xy: np.ndarray | None = None
    pocketed: np.ndarray | None = None

    @property
    def t(self):
        """The shot's clock at the end (pooltool's int 0 when nothing happened)."""
        return float(self.LF[self.n_events - 1, L.TIME]) if self.n_events else 0

    def rows(self):
        """Per event: (kind, ball a, other, time) as Python numbers."""
        k = self.n_events
        return zip(self.LI[:k, L.KIND].tolist(), self.LI[:k, L.BALL_A].tolist(), self.LI[:k, L.OTHER].tolist(),
                   self.LF[:k, L.TIME].tolist())

    def object_id(self, row: int) -> str:
        return self.objects[row].id

    def state(self, k: int, which: str) -> BallState:
        """Ball ``a``'s or ``b``'s state before (``a0``, ``b0``) or after (``a1``,
        ``b1``) event ``k``."""
        s_col, t_col, r_col = {"a0": (L.S_A0, L.T_A0, L.RVW_A0), "a1": (L.S_A1, L.T_A1, L.RVW_A1),
                               "b0": (L.S_B0, L.T_B0, L.RVW_B0), "b1": (L.S_B1, L.T_B1, L.RVW_B1)}[which]
        return BallState(self.LF[k, r_col:r_col + 9].reshape(3, 3).copy(), int(self.LI[k, s_col]),
                         float(self.LF[k, t_col]))

    # ---- pooltool objects, on demand ------------------------------------------------

    def write_into(self, shot, balls, start, history: bool) -> None:
        """Put what stock ``pooltool.simulate`` leaves in ``shot`` there: the events
        (agents' states before and after), the pockets' contents, every ball's final
        state, history (if ``history``) and the clock."""
        cue = shot.cue
        events = [null_event(time=0)]
        for k, (kind, a, other, t) in enumerate(self.rows()):
            events.append(self._event(k, kind, a, other, t, cue, balls))
        events.append(null_event(time=self.t))
        times = [0] + self.LF[:self.n_events, L.TIME].tolist()
        if history:
            K = len(times)
            for i, ball in enumerate(balls):
                first = start[i]
                first.t = 0.0
                states = [first] + [BallState(self.H[k, i].copy(), int(self.Hs[k, i]), times[k]) for k in range(1, K)]
                states.append(states[-1])
                ball.history = BallHistory(states)
                ball.history_cts = BallHistory()
                ball.state = states[-1]
        else:
            for i, ball in enumerate(balls):
                if len(times) == 1:  # no event: the state it started in, its clock reset
                    start[i].t = 0.0
                    ball.state = start[i]
                else:
                    ball.state = BallState(self.rvw[i].copy(), int(self.s[i]), times[-1])
                if ball.history.states or ball.history_cts.states:
                    ball.history, ball.history_cts = BallHistory(), BallHistory()
        shot.t = times[-1]
        shot.events = events

    def _event(self, k, kind, a, other, t, cue, balls):
        ball = balls[a]
        if kind == STICK:
            e = stick_ball_collision(stick=cue, ball=ball, time=t)
            e.agents[0].initial = cue.copy()
            self._ball_agent(e.agents[1], ball, k, "a")
            return e
        if kind == TRANSITION:
            e = _TRANSITION_EVENTS[other](ball, t)
            self._ball_agent(e.agents[0], ball, k, "a")
            return e
        if kind == BALL_BALL:
            e = ball_ball_collision(ball, balls[other], t)
            self._ball_agent(e.agents[0], ball, k, "a")
            self._ball_agent(e.agents[1], balls[other], k, "b")
            return e
        obj = self.objects[other]
        if kind == POCKET:
            e = ball_pocket_collision(ball, obj, t)
            e.agents[1].initial = obj.copy()
            obj.add(ball.id)
            e.agents[1].final = obj.copy()
        else:
            make = ball_linear_cushion_collision if kind == LINEAR else ball_circular_cushion_collision
            e = make(ball, obj, t)
            e.agents[1].initial = obj.copy()
        self._ball_agent(e.agents[0], ball, k, "a")
        return e

    def _ball_agent(self, agent, ball, k, which):
        for attr, when in (("initial", "0"), ("final", "1")):
            copy = ball.copy(drop_history=True)
            copy.state = self.state(k, which + when)
            setattr(agent, attr, copy)
