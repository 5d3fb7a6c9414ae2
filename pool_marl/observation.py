"""The observation vector: the whole table state from one seat's point of view, float64.

Layout (52 values):

=========  ==========================================================
index      meaning
=========  ==========================================================
0-47       for each ball in ``BALL_IDS`` order (cue, 1..15): x, y (m), pocketed (0/1);
           a pocketed ball's x, y are 0; x, y bounds are the table with its pockets
           (a ball can stop in a pocket's jaws, just past the cushion line)
48         the observing seat (0 = player_0, 1 = player_1)
49         the observing seat's group: 0 none (open table), 1 solid, 2 stripe
50         1 if the observing seat's group is cleared (it is on the 8)
51         shots played so far in the game
=========  ==========================================================

:func:`decode` turns an observation back into the :class:`TableState` a planner
simulates from (the observing seat to shoot, which is the case whenever it acts).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from pool_marl.table_state import TABLE, Group, TableState

SIZE = 52
# A ball can come to rest in a pocket's jaws, just outside the cushion line (x < 0 seen
# after random shots): the position bounds are the table's extent, pockets included.
XY_LOW = np.array([min(p.center[k] - p.radius for p in TABLE.pockets.values()) for k in (0, 1)])
XY_HIGH = np.array([max(p.center[k] + p.radius for p in TABLE.pockets.values()) for k in (0, 1)])
_GROUP_CODE = {None: 0, Group.SOLID: 1, Group.STRIPE: 2}
_CODE_GROUP = {v: k for k, v in _GROUP_CODE.items()}


def observation_space(max_shots: int) -> spaces.Box:
    low = np.zeros(SIZE)
    high = np.zeros(SIZE)
    low[0:48:3], low[1:48:3] = XY_LOW
    high[0:48:3], high[1:48:3], high[2:48:3] = *XY_HIGH, 1.0
    high[48:] = (1.0, 2.0, 1.0, float(max_shots))
    return spaces.Box(low, high, dtype=np.float64)


def encode(state: TableState, seat: int) -> NDArray[np.float64]:
    obs = np.empty(SIZE)
    balls = obs[:48].reshape(16, 3)
    balls[:, :2] = state.xy
    balls[:, 2] = state.pocketed
    obs[48] = seat
    obs[49] = _GROUP_CODE[state.groups[seat]]
    obs[50] = float(state.is_cleared(seat))
    obs[51] = state.shot_count
    return obs


def decode(obs: NDArray[np.float64]) -> TableState:
    """The table state an observation shows, with the observing seat to shoot.

    Raises:
        ValueError: ``obs`` is not a 52-vector of this layout.
    """
    obs = np.asarray(obs, dtype=np.float64)
    if obs.shape != (SIZE,):
        raise ValueError(f"observation: expected shape ({SIZE},), got {obs.shape}")
    balls = obs[:48].reshape(16, 3)
    seat = int(obs[48])
    mine = _CODE_GROUP[int(obs[49])]
    theirs = None if mine is None else mine.other
    groups = (mine, theirs) if seat == 0 else (theirs, mine)
    return TableState(balls[:, :2], balls[:, 2] > 0.5, seat, groups, int(obs[51]))
