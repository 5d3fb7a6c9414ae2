"""What a learned value sees of a table at rest, from the view of the seat to shoot.

A table becomes two sets of *pot lines* (one row per object ball and pocket: the
straight pot of that ball into that pocket from where the cue ball lies) and a few
global numbers:

- ``mine``: the lines of the shooter's legal targets (the ruleset's ``legal_targets``);
- ``theirs``: the lines of the balls the other seat would play, from the same cue ball;
- ``globals``: how many pots each seat still needs (one-hot, its group then the 8) and
  whether the table is open.

A line's columns (:data:`LINE_COLUMNS`) are plain geometry, no estimate of a chance:
the cosine of the cut, the two path lengths, the pocket's kind and entry angle, how
close the nearest ball comes to either path, and whether the ball is the 8. What a
line is worth, and how the lines and counts make a chance to win, is what the value
network (:mod:`agents.value_net`) learns. Every quantity is invariant under the
table's two mirror symmetries, so a position and its mirror images look alike.
"""

from __future__ import annotations

import math

import attrs
import numpy as np
from numpy.typing import NDArray

from agents.position import MOUTHS, pots_needed
from pool_marl.engine.jit import kernel
from pool_marl.rules import Ruleset
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, POCKETS, TABLE, R, TableState

POCKET_IDS = tuple(POCKETS)
POCKET_XY = np.array([POCKETS[p] for p in POCKET_IDS], dtype=np.float64)
MOUTH = np.array([MOUTHS[p][1] for p in POCKET_IDS])
"""Unit direction a ball should enter each pocket along."""
SIDE = np.array([MOUTHS[p][0] == "side" for p in POCKET_IDS], dtype=np.float64)
CLEAR = 4.0 * R
BLOCKED = 2.05 * R
"""Clearances are clipped here: farther than this, a ball is not near the path."""
NEEDS = 8
"""A seat needs 1 to 8 pots: its group's balls left, then the 8."""
LINE_COLUMNS = ("cos_cut", "cue_path", "ball_path", "side", "cos_entry", "cue_clear",
                "ball_clear", "cue_blocked", "ball_blocked", "eight")
GLOBAL_COLUMNS = tuple(f"mine_needs_{k}" for k in range(1, NEEDS + 1)) + tuple(
    f"theirs_needs_{k}" for k in range(1, NEEDS + 1)) + ("open_table",)
N_LINE, N_GLOBAL = len(LINE_COLUMNS), len(GLOBAL_COLUMNS)
TABLE_L = TABLE.l
EIGHT_ROW = BALL_INDEX[EIGHT]
assert BALL_INDEX[CUE] == 0


@attrs.frozen
class TableFeatures:
    """One table's input to the value network.

    Attributes:
        mine: ``(k, N_LINE)`` pot lines of the shooter's legal targets.
        theirs: ``(m, N_LINE)`` pot lines of the other seat's targets.
        globals: ``(N_GLOBAL,)`` the pots each seat needs and the open-table flag.
    """

    mine: NDArray[np.float64]
    theirs: NDArray[np.float64]
    globals: NDArray[np.float64]


@kernel
def _clearance(ax, ay, bx, by, xy, on, skip):
    """Least distance of a ball centre of ``xy[on]`` (but ``skip``) whose foot lies on
    the segment ``a -> b``, clipped at :data:`CLEAR`."""
    dx, dy = bx - ax, by - ay
    l2 = max(dx * dx + dy * dy, 1e-18)
    best = CLEAR
    for n in range(1, 16):
        if not on[n] or n == skip:
            continue
        px, py = xy[n, 0] - ax, xy[n, 1] - ay
        t = (px * dx + py * dy) / l2
        if 0.0 < t < 1.0:
            best = min(best, abs(px * dy - py * dx) / math.sqrt(l2))
    return best


@kernel
def _all_lines(xy, on, pockets, mouth, side):
    """``(16, 6, N_LINE)``: the pot lines of every object ball (row 0, the cue, and
    balls off the table stay zero) from the cue ball at ``xy[0]``."""
    out = np.zeros((16, 6, N_LINE))
    cx, cy = xy[0, 0], xy[0, 1]
    for i in range(1, 16):
        if not on[i]:
            continue
        tx, ty = xy[i, 0], xy[i, 1]
        for j in range(6):
            ux, uy = pockets[j, 0] - tx, pockets[j, 1] - ty
            d_ball = max(math.sqrt(ux * ux + uy * uy), 1e-9)
            ux, uy = ux / d_ball, uy / d_ball
            gx, gy = tx - 2 * R * ux, ty - 2 * R * uy
            vx, vy = gx - cx, gy - cy
            d_cue = max(math.sqrt(vx * vx + vy * vy), 1e-9)
            cue_clear = _clearance(cx, cy, gx, gy, xy, on, i)
            ball_clear = _clearance(tx, ty, pockets[j, 0], pockets[j, 1], xy, on, i)
            row = out[i, j]
            row[0] = (vx * ux + vy * uy) / d_cue
            row[1] = d_cue / TABLE_L
            row[2] = d_ball / TABLE_L
            row[3] = side[j]
            row[4] = ux * mouth[j, 0] + uy * mouth[j, 1]
            row[5] = cue_clear / CLEAR
            row[6] = ball_clear / CLEAR
            row[7] = 1.0 if cue_clear < BLOCKED else 0.0
            row[8] = 1.0 if ball_clear < BLOCKED else 0.0
            row[9] = 1.0 if i == EIGHT_ROW else 0.0
    return out


def pot_lines(state: TableState, balls: tuple[str, ...]) -> NDArray[np.float64]:
    """The ``(len(balls) * 6, N_LINE)`` pot lines of ``balls`` (ball-major, pockets in
    :data:`POCKET_IDS` order) from the cue ball of ``state``."""
    return _select(_all_lines(state.xy, ~state.pocketed, POCKET_XY, MOUTH, SIDE), balls)


def _select(lines: NDArray, balls: tuple[str, ...]) -> NDArray:
    return lines[[BALL_INDEX[b] for b in balls]].reshape(len(balls) * 6, N_LINE)


def table_features(state: TableState, rules: Ruleset) -> TableFeatures:
    """The value network's input for ``state`` (cue ball where it lies; a caller
    values ball in hand by placing the cue ball first)."""
    me = state.shooter
    mine = rules.legal_targets(state)
    theirs = rules.legal_targets(state.replace(shooter=1 - me, ball_in_hand=None, break_shot=False))
    g = np.zeros(N_GLOBAL)
    g[pots_needed(state, me) - 1] = 1.0
    g[NEEDS + pots_needed(state, 1 - me) - 1] = 1.0
    g[-1] = float(state.groups[me] is None)
    lines = _all_lines(state.xy, ~state.pocketed, POCKET_XY, MOUTH, SIDE)
    return TableFeatures(_select(lines, mine), _select(lines, theirs), g)

