"""Ball in hand under the standard rules: where the cue ball may be placed (anywhere on
the playing surface, or in the kitchen after a foul on the break, never touching a
ball), the legal placement nearest a point, and a grid of legal spots for planners."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pool_marl.action import parse_point
from pool_marl.rules.core import Area
from pool_marl.table_state import BALL_IDS, BALL_INDEX, CUE, CUSHION_GAP, HEAD_STRING, TABLE, BallInHand, R, TableState

SURFACE = ((R + CUSHION_GAP, TABLE.w - R - CUSHION_GAP), (R + CUSHION_GAP, TABLE.l - R - CUSHION_GAP))
"""Where a cue ball's centre may be placed: (x range, y range)."""
_GAP = 1e-6
"""The nearest legal placement keeps this much (m) between the cue and a ball."""
NO_BALL_IN_HAND = "the shooter does not have ball in hand"
_OBJECT_BALL = np.arange(16) != BALL_INDEX[CUE]


def ball_in_hand_area(state: TableState) -> Area | None:
    """The rectangle ``state``'s ball in hand allows (the kitchen ends at the head
    string), or None without ball in hand."""
    if state.ball_in_hand is None:
        return None
    (x0, x1), (y0, y1) = SURFACE
    return Area(x0, x1, y0, HEAD_STRING if state.ball_in_hand is BallInHand.KITCHEN else y1)


def placement_problem(state: TableState, xy: tuple[float, float]) -> str | None:
    """Why the cue ball may not be placed at ``xy`` under ``state``'s ball in hand,
    or None if it may."""
    box = ball_in_hand_area(state)
    if box is None:
        return NO_BALL_IN_HAND
    x, y = xy
    if not (SURFACE[0][0] <= x <= SURFACE[0][1] and SURFACE[1][0] <= y <= SURFACE[1][1]):
        return (f"off the playing surface (x in [{box.x0:.4f}, {box.x1:.4f}], "
                f"y in [{SURFACE[1][0]:.4f}, {SURFACE[1][1]:.4f}]: the centre at least R + 1 mm "
                "from every cushion)")
    if state.ball_in_hand is BallInHand.KITCHEN and y > box.y1:
        return f"outside the kitchen (y <= {box.y1:.4f}, the head string)"
    reach = 2 * R * (1 + 1e-9)  # only a ball this close on both axes can touch
    pocketed = state.pocketed.tolist()
    if not any(abs(bx - x) <= reach and abs(by - y) <= reach
               for (bx, by), off in zip(state.xy.tolist()[1:], pocketed[1:]) if not off):  # row 0: the cue
        return None
    idx, centres = _obstacles(state)
    d = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
    if len(d) and d.min() <= 2 * R:
        ball = BALL_IDS[idx[int(np.argmin(d))]]
        return f"touches ball {ball!r} (centres {d.min():.4f} m apart, <= 2R)"
    return None


def nearest_placement(state: TableState, xy: tuple[float, float]) -> tuple[float, float]:
    """The legal placement nearest ``xy`` (``xy`` itself if legal): the nearest of the
    candidate points where the area's edges and the balls' keep-out circles meet."""
    box = ball_in_hand_area(state)
    if box is None:
        raise ValueError(f"action['cue']: {NO_BALL_IN_HAND}")
    p = np.asarray(xy, dtype=np.float64)
    if placement_problem(state, (float(p[0]), float(p[1]))) is None:
        return float(p[0]), float(p[1])
    x0, x1, y0, y1 = box.x0, box.x1, box.y0, box.y1
    cands = [np.clip(p, (x0, y0), (x1, y1))]
    if placement_problem(state, (float(cands[0][0]), float(cands[0][1]))) is None:
        return float(cands[0][0]), float(cands[0][1])  # the area's point nearest p is free
    centres = _obstacles(state)[1]
    rho = 2 * R + _GAP
    cands += [np.array(c) for c in itertools.product((x0, x1), (y0, y1))]
    cands += [np.array([x0, np.clip(p[1], y0, y1)]), np.array([x1, np.clip(p[1], y0, y1)]),
              np.array([np.clip(p[0], x0, x1), y0]), np.array([np.clip(p[0], x0, x1), y1])]
    # Each ball's point nearest p (its disc's edge on the line to p), all at once.
    u = p - centres
    n = np.array([math.hypot(*v) for v in u])
    unit = np.where((n > 0)[:, None], u / np.where(n > 0, n, 1.0)[:, None], np.array([1.0, 0.0]))
    rim = centres + rho * unit
    reach = rho * (1 + 1e-9)  # a cheap test first: only balls this close to an edge meet it
    for c, r in zip(centres, rim):
        cands.append(r)
        for x in (x0, x1):  # circle meets a vertical edge
            if abs(x - c[0]) <= reach:
                h = rho**2 - (x - c[0]) ** 2
                if h >= 0:
                    cands += [np.array([x, c[1] + s * math.sqrt(h)]) for s in (-1, 1)]
        for y in (y0, y1):  # ... a horizontal edge
            if abs(y - c[1]) <= reach:
                h = rho**2 - (y - c[1]) ** 2
                if h >= 0:
                    cands += [np.array([c[0] + s * math.sqrt(h), y]) for s in (-1, 1)]
    gap2 = ((centres[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2)
    for i, j in zip(*np.nonzero(np.triu(gap2 <= (2 * reach) ** 2, 1))):  # two circles meet
        a, b = centres[i], centres[j]
        d = math.hypot(*(b - a))
        if 0 < d <= 2 * rho:
            mid, h = (a + b) / 2, math.sqrt(max(rho**2 - (d / 2) ** 2, 0.0))
            perp = np.array([a[1] - b[1], b[0] - a[0]]) / d
            cands += [mid + h * perp, mid - h * perp]
    pts = np.array(cands)
    ok = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    if len(centres):
        dist = np.hypot(pts[:, None, 0] - centres[None, :, 0], pts[:, None, 1] - centres[None, :, 1])
        ok &= (dist > 2 * R).all(axis=1)
    if not ok.any():
        raise ValueError("action['cue']: no legal placement exists on this table")
    pts = pts[ok]
    best = pts[int(np.argmin(np.hypot(*(pts - p).T)))]
    return float(best[0]), float(best[1])


def place_cue(state: TableState, xy: Any, *, clip: bool) -> TableState:
    """``state`` with the cue ball placed at ``xy`` (moved to the nearest legal point
    if ``clip``, else ``ValueError`` naming ``action['cue']``)."""
    if state.ball_in_hand is None:
        raise ValueError(f"action['cue']: {NO_BALL_IN_HAND}")
    return place(state, parse_point(xy, "action['cue']"), clip)


def place(state: TableState, xy: tuple[float, float], clip: bool) -> TableState:
    """:func:`place_cue` of a parsed point under ball in hand."""
    problem = placement_problem(state, xy)
    if problem is not None:
        if not clip:
            raise ValueError(f"action['cue']={xy}: {problem}")
        xy = nearest_placement(state, xy)
    i = BALL_INDEX[CUE]
    pos, pk = state.xy.copy(), state.pocketed.copy()
    pos[i], pk[i] = xy, False
    return state.replace(xy=pos, pocketed=pk)


def placement_grid(state: TableState, nx: int = 5, ny: int = 9) -> list[tuple[float, float]]:
    """Legal placements on an ``nx`` x ``ny`` grid over the area ball in hand allows
    (points touching a ball moved to the nearest legal one, duplicates dropped); empty
    without ball in hand."""
    box = ball_in_hand_area(state)
    if box is None:
        return []
    out: list[tuple[float, float]] = []
    for x in np.linspace(box.x0, box.x1, nx):
        for y in np.linspace(box.y0, box.y1, ny):
            q = nearest_placement(state, (float(x), float(y)))
            if all(math.hypot(q[0] - a, q[1] - b) > R for a, b in out):
                out.append(q)
    return out


def _obstacles(state: TableState) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """The object balls on the table (what a placed cue ball must not touch): their
    indices into :data:`BALL_IDS` and their centres."""
    idx = np.flatnonzero(~state.pocketed & _OBJECT_BALL)
    return idx, state.xy[idx]
