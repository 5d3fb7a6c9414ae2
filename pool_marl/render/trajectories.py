"""Ball trajectories of a simulated shot, sampled at fixed time steps.

pooltool only records ball states at events; :func:`sample_shot` *continuizes* a
simulated ``System`` (pooltool's ``continuize``: the balls evolved by its own motion
equations every ``dt`` seconds) and reads the histories back as arrays, for drawing a
shot's paths or animating it.
"""

from __future__ import annotations

import attrs
import numpy as np
from numpy.typing import NDArray

import pooltool as pt

from pool_marl.action import Action
from pool_marl.physics import MAX_EVENTS, ShotEvents, simulate_system
from pool_marl.table_state import BALL_IDS, TableState

DT = 1 / 30
"""Default sampling step (s) of a trajectory."""


@attrs.frozen
class ShotTrajectory:
    """A shot's ball positions at fixed time steps.

    Attributes:
        dt: the step (s); frame ``k`` is at ``k * dt``, except the last one, at the
            end of the shot (less than ``dt`` after the one before).
        duration: the time of the last frame (s).
        xy: ball id -> ``(n_frames, 2)`` positions (m), every ball that was on the
            table when the shot started.
        pocketed_frame: ball id -> the first frame at which it is in a pocket.
    """

    dt: float
    duration: float
    xy: dict[str, NDArray[np.float64]]
    pocketed_frame: dict[str, int]

    @property
    def n_frames(self) -> int:
        return len(next(iter(self.xy.values())))

    def moved(self, tol: float = 1e-9) -> tuple[str, ...]:
        """The balls that moved, in ``BALL_IDS`` order."""
        return tuple(
            b for b in BALL_IDS if b in self.xy and np.ptp(self.xy[b], axis=0).max() > tol
        )

    def path(self, ball_id: str) -> NDArray[np.float64]:
        """The ball's positions up to (and including) its entering a pocket."""
        k = self.pocketed_frame.get(ball_id)
        xy = self.xy[ball_id]
        return xy if k is None else xy[: k + 1]

    def final(self) -> dict[str, tuple[float, float] | None]:
        """Where each ball ended (None: pocketed)."""
        return {
            b: None if b in self.pocketed_frame else (float(xy[-1, 0]), float(xy[-1, 1]))
            for b, xy in self.xy.items()
        }


def sample_shot(system: pt.System, dt: float = DT) -> ShotTrajectory:
    """Sample a simulated ``system`` every ``dt`` seconds.

    The system is continuized in place (once per ``dt``); a system that was not
    simulated (no events, e.g. a pooltool error) gives one frame per ball, where it
    stands.
    """
    balls = system.balls
    if not system.events or not any(len(b.history) for b in balls.values()):
        xy = {b: np.array([ball.state.rvw[0][:2]], dtype=np.float64) for b, ball in balls.items()}
        return ShotTrajectory(dt, 0.0, xy, {})
    cts = next(iter(balls.values())).history_cts
    if len(cts) < 2 or abs(cts[1].t - dt) > 1e-12:  # not yet continuized at this dt
        pt.continuize(system, dt=dt, inplace=True)
    xy, pocketed = {}, {}
    duration = 0.0
    for b, ball in balls.items():
        rvw, s, ts = ball.history_cts.vectorize()
        xy[b] = np.ascontiguousarray(rvw[:, 0, :2])
        hit = np.flatnonzero(s == pt.constants.pocketed)
        if len(hit):
            pocketed[b] = int(hit[0])
        duration = float(ts[-1])
    return ShotTrajectory(dt, duration, xy, pocketed)


def simulate_trajectory(
    state: TableState,
    action: Action,
    *,
    dt: float = DT,
    max_events: int = MAX_EVENTS,
) -> tuple[ShotEvents, ShotTrajectory]:
    """Simulate ``action`` from ``state`` without noise and sample its trajectory."""
    shot, system = simulate_system(state, action, max_events=max_events)
    return shot, sample_shot(system, dt)
