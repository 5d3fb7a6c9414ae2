"""The seat-canonical observation: the table as the shooter sees it, float32.

Layout (52 values, every one in [-1, 1]):

=========  ==========================================================
index      meaning
=========  ==========================================================
0-2        the cue ball: x, y (normalised to [-1, 1] over the table), pocketed (0/1)
3-23       the observer's group, in ball-id order (7 x: x, y, pocketed)
24-44      the opponent's group, in ball-id order (7 x: x, y, pocketed)
45-47      the 8
48         1 if the observer is on the 8 (its group cleared)
49         1 if the opponent is on the 8
50         1 if the table is open (no groups yet; solids then count as seat 0's)
51         shots played / the ruleset's shot limit
=========  ==========================================================

Rulesets with ball in hand and a break (``extended_observation``: ``standard``) add the
raw observation's three flags (55 values):

=========  ==========================================================
52         1 if the seat to shoot has the cue ball in hand
53         1 if that ball in hand is restricted to the kitchen
54         1 if the next shot is the opening break
=========  ==========================================================

A pocketed ball's x, y are 0 (after a scratch the cue ball's row is pocketed until it
is placed). One network plays both seats and both groups without
relearning which colour is whose.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from pool_marl.observation import XY_HIGH, XY_LOW
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, BallInHand, Group, TableState

SIZE = 52
EXTENDED_SIZE = 55
_MID = (XY_LOW + XY_HIGH) / 2
_HALF = (XY_HIGH - XY_LOW) / 2


def groups_seen(state: TableState, seat: int) -> tuple[Group, Group]:
    """``seat``'s group and its opponent's (an open table: solids for seat 0)."""
    mine = state.groups[seat]
    if mine is None:
        mine = Group.SOLID if seat == 0 else Group.STRIPE
    return mine, mine.other


def ball_order(state: TableState, seat: int) -> list[int]:
    """Ball indices in canonical order: cue, own group, opponent's group, 8."""
    mine, theirs = groups_seen(state, seat)
    return [BALL_INDEX[b] for b in (CUE, *mine.balls, *theirs.balls, EIGHT)]


def observation_space(extended: bool = False) -> spaces.Box:
    """The canonical ``Box``; ``extended``: with the ball-in-hand, kitchen and break flags."""
    return spaces.Box(-1.0, 1.0, (EXTENDED_SIZE if extended else SIZE,), dtype=np.float32)


def encode(state: TableState, seat: int, max_shots: int, extended: bool = False) -> NDArray[np.float32]:
    """The canonical observation of ``state`` from ``seat`` (``extended``: 55 values)."""
    idx = ball_order(state, seat)
    balls = np.zeros((16, 3))
    on = ~state.pocketed[idx]
    balls[on, :2] = np.clip((state.xy[idx][on] - _MID) / _HALF, -1.0, 1.0)
    balls[:, 2] = state.pocketed[idx]
    tail = [float(state.is_cleared(seat)), float(state.is_cleared(1 - seat)),
            float(state.groups[seat] is None), min(1.0, state.shot_count / max(1, max_shots))]
    if extended:
        tail += [float(state.ball_in_hand is not None), float(state.ball_in_hand is BallInHand.KITCHEN),
                 float(state.break_shot)]
    return np.concatenate([balls.ravel(), tail]).astype(np.float32)
