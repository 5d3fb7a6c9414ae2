"""The table's drawable geometry in table metres, read from pooltool's table.

The cushions are polygons built from pooltool's own cushion segments (each long
cushion with the two jaw segments at its ends), the pockets are circles at their real
centres and radii, so what is drawn is what the physics plays on.
"""

from __future__ import annotations

from functools import cache

import attrs
import numpy as np

from pool_marl.table_state import TABLE

RAIL_WIDTH = 0.15
"""Width (m) of the wooden frame drawn around the playing surface, past the cushions."""


@attrs.frozen
class TableGeometry:
    """Attributes:
    w, l: playing surface (x in [0, w], y in [0, l]).
    cushions: one polygon (list of (x, y)) per long cushion, jaws included.
    pockets: pocket id -> (x, y, radius).
    cloth: (x0, y0, x1, y1) of the cloth rectangle reaching under the cushions.
    extent: (x0, y0, x1, y1) of the whole drawing (rails included).
    diamonds: the rail sights, (x, y) each.
    """

    w: float
    l: float
    cushions: tuple[tuple[tuple[float, float], ...], ...]
    pockets: dict[str, tuple[float, float, float]]
    cloth: tuple[float, float, float, float]
    extent: tuple[float, float, float, float]
    diamonds: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        return {
            "w": self.w,
            "l": self.l,
            "cushions": [[list(p) for p in poly] for poly in self.cushions],
            "pockets": {k: list(v) for k, v in self.pockets.items()},
            "cloth": list(self.cloth),
            "extent": list(self.extent),
            "diamonds": [list(d) for d in self.diamonds],
        }


@cache
def table_geometry() -> TableGeometry:
    """The geometry of the project's table (pooltool's default 7-ft pocket table)."""
    segs = [(np.asarray(s.p1[:2]), np.asarray(s.p2[:2])) for s in TABLE.cushion_segments.linear.values()]
    lengths = [np.hypot(*(b - a)) for a, b in segs]
    longest = max(lengths)
    mains = [s for s, n in zip(segs, lengths) if n > 0.3 * longest]
    jaws = [s for s, n in zip(segs, lengths) if n <= 0.3 * longest]

    def jaw_at(end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(inner, outer) end points of the jaw segment that starts nearest ``end``."""
        best = min(jaws, key=lambda s: min(np.hypot(*(s[0] - end)), np.hypot(*(s[1] - end))))
        a, b = best
        return (a, b) if np.hypot(*(a - end)) < np.hypot(*(b - end)) else (b, a)

    cushions = []
    depth = 0.0
    for p1, p2 in mains:
        i1, o1 = jaw_at(p1)
        i2, o2 = jaw_at(p2)
        poly = (o1, i1, p1, p2, i2, o2)
        cushions.append(tuple((float(x), float(y)) for x, y in poly))
        u = (p2 - p1) / np.hypot(*(p2 - p1))
        d = o1 - p1
        depth = max(depth, abs(float(u[0] * d[1] - u[1] * d[0])))  # the cushion's width
    pockets = {k: (float(p.center[0]), float(p.center[1]), float(p.radius)) for k, p in TABLE.pockets.items()}
    w, l = float(TABLE.w), float(TABLE.l)
    cloth = (-depth, -depth, w + depth, l + depth)
    extent = (-RAIL_WIDTH, -RAIL_WIDTH, w + RAIL_WIDTH, l + RAIL_WIDTH)
    rail_mid = depth + (RAIL_WIDTH - depth) / 2
    diamonds = []
    for k in (1, 2, 3):  # short rails: quarters of the width
        for y in (-rail_mid, l + rail_mid):
            diamonds.append((w * k / 4, y))
    for k in (1, 2, 3, 5, 6, 7):  # long rails: eighths of the length, bar the side pockets
        for x in (-rail_mid, w + rail_mid):
            diamonds.append((x, l * k / 8))
    return TableGeometry(w, l, tuple(cushions), pockets, cloth, extent, tuple(diamonds))
