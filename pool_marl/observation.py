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

Rulesets with ball in hand and a break (``standard``) add three values (55 in all):

=========  ==========================================================
52         1 if the seat to shoot has the cue ball in hand
53         1 if that ball in hand is restricted to the kitchen
54         1 if the next shot is the opening break
=========  ==========================================================

:func:`decode` turns an observation back into the :class:`TableState` a planner
simulates from (the observing seat to shoot, which is the case whenever it acts).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from pool_marl.table_state import TABLE, BallInHand, Group, TableState

SIZE = 52
EXTENDED_SIZE = 55
# A ball can come to rest in a pocket's jaws, just outside the cushion line (x < 0 seen
# after random shots): the position bounds are the table's extent, pockets included.
XY_LOW = np.array([min(p.center[k] - p.radius for p in TABLE.pockets.values()) for k in (0, 1)])
XY_HIGH = np.array([max(p.center[k] + p.radius for p in TABLE.pockets.values()) for k in (0, 1)])
_GROUP_CODE = {None: 0, Group.SOLID: 1, Group.STRIPE: 2}
_CODE_GROUP = {v: k for k, v in _GROUP_CODE.items()}


def observation_space(max_shots: int, extended: bool = False) -> spaces.Box:
    """The observation's ``Box``; ``extended``: with the standard rules' three values."""
    n = EXTENDED_SIZE if extended else SIZE
    low = np.zeros(n)
    high = np.zeros(n)
    low[0:48:3], low[1:48:3] = XY_LOW
    high[0:48:3], high[1:48:3], high[2:48:3] = *XY_HIGH, 1.0
    high[48:52] = (1.0, 2.0, 1.0, float(max_shots))
    high[52:] = 1.0
    return spaces.Box(low, high, dtype=np.float64)


def encode(state: TableState, seat: int, extended: bool = False) -> NDArray[np.float64]:
    obs = np.empty(EXTENDED_SIZE if extended else SIZE)
    balls = obs[:48].reshape(16, 3)
    balls[:, :2] = state.xy
    balls[:, 2] = state.pocketed
    obs[48] = seat
    obs[49] = _GROUP_CODE[state.groups[seat]]
    obs[50] = float(state.is_cleared(seat))
    obs[51] = state.shot_count
    if extended:
        obs[52] = float(state.ball_in_hand is not None)
        obs[53] = float(state.ball_in_hand is BallInHand.KITCHEN)
        obs[54] = float(state.break_shot)
    return obs


def decode(obs: NDArray[np.float64]) -> TableState:
    """The table state an observation shows, with the observing seat to shoot.

    Raises:
        ValueError: ``obs`` is not a 52- or 55-vector of this layout.
    """
    obs = np.asarray(obs, dtype=np.float64)
    if obs.shape not in ((SIZE,), (EXTENDED_SIZE,)):
        raise ValueError(f"observation: expected shape ({SIZE},) or ({EXTENDED_SIZE},), got {obs.shape}")
    balls = obs[:48].reshape(16, 3)
    seat = int(obs[48])
    mine = _CODE_GROUP[int(obs[49])]
    theirs = None if mine is None else mine.other
    groups = (mine, theirs) if seat == 0 else (theirs, mine)
    in_hand, break_shot = None, False
    if len(obs) == EXTENDED_SIZE:
        in_hand = None if obs[52] < 0.5 else BallInHand.KITCHEN if obs[53] > 0.5 else BallInHand.ANYWHERE
        break_shot = bool(obs[54] > 0.5)
    return TableState(balls[:, :2], balls[:, 2] > 0.5, seat, groups, int(obs[51]), in_hand, break_shot,
                      "standard" if len(obs) == EXTENDED_SIZE else "classroom")
