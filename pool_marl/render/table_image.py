"""A top-down picture of the table as an RGB array (``render_mode="rgb_array"``).

The table is drawn landscape: the long axis ``y`` runs left to right, ``x`` top to
bottom (pooltool's frame turned a quarter clockwise, so nothing is mirrored). Cloth,
cushions and pockets come from pooltool's own table (:mod:`pool_marl.render.geometry`),
each ball in its standard colour (stripes as a coloured band on white, a numbered
disc), the last shot's paths as lines (dashed for stripes), and a header saying whose
turn it is, the groups and the shot count.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cache

import attrs
import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from pool_marl.render import style
from pool_marl.render.geometry import TableGeometry, table_geometry
from pool_marl.table_state import BALL_IDS, CUE, EIGHT, SEATS, R, TableState

SUPERSAMPLE = 3
"""The picture is drawn this many times larger, then downsampled (antialiasing)."""


@attrs.frozen
class Projection:
    """Table metres to image pixels.

    Attributes:
        scale: pixels per metre.
        header: height (px) of the text band above the table.
    """

    scale: float = 500.0
    header: int = 72

    @property
    def geometry(self) -> TableGeometry:
        return table_geometry()

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the image in pixels."""
        x0, y0, x1, y1 = self.geometry.extent
        return int(round((y1 - y0) * self.scale)), int(round((x1 - x0) * self.scale)) + self.header

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """(column, row) of the table point ``(x, y)``; pixel centres are at .5."""
        x0, y0, _, _ = self.geometry.extent
        return (y - y0) * self.scale, (x - x0) * self.scale + self.header


DEFAULT = Projection()


@cache
def _font(size: int) -> ImageFont.FreeTypeFont:
    return ImageFont.load_default(size=size)


class _Painter:
    """Draws in a supersampled image with table coordinates."""

    def __init__(self, proj: Projection, ss: int):
        self.proj, self.ss = proj, ss
        w, h = proj.size
        self.img = Image.new("RGB", (w * ss, h * ss), style.HEADER_BG)
        self.draw = ImageDraw.Draw(self.img)

    def px(self, x: float, y: float) -> tuple[float, float]:
        c, r = self.proj.to_pixel(x, y)
        return c * self.ss, r * self.ss

    def polygon(self, pts: Sequence[tuple[float, float]], fill) -> None:
        self.draw.polygon([self.px(x, y) for x, y in pts], fill=fill)

    def rect(self, x0: float, y0: float, x1: float, y1: float, fill) -> None:
        self.polygon([(x0, y0), (x0, y1), (x1, y1), (x1, y0)], fill)

    def circle(self, x: float, y: float, r: float, fill, outline=None, width: int = 0) -> None:
        c, rr = self.px(x, y)
        rad = r * self.proj.scale * self.ss
        self.draw.ellipse([c - rad, rr - rad, c + rad, rr + rad], fill=fill, outline=outline,
                          width=width)

    # -- the table -----------------------------------------------------------------------
    def table(self) -> None:
        g = self.proj.geometry
        self.rect(*g.extent, fill=style.RAIL_EDGE)
        e = 0.008
        x0, y0, x1, y1 = g.extent
        self.rect(x0 + e, y0 + e, x1 - e, y1 - e, fill=style.RAIL)
        self.rect(*g.cloth, fill=style.CLOTH)
        for poly in g.cushions:
            self.polygon(poly, fill=style.CUSHION)
        for x, y, r in g.pockets.values():
            self.circle(x, y, r, fill=style.POCKET)
        for x, y in g.diamonds:
            self.circle(x, y, 0.006, fill=style.DIAMOND)

    # -- paths and balls ---------------------------------------------------------------
    def path(self, ball_id: str, xy: NDArray[np.float64]) -> None:
        if len(xy) < 2:
            return
        pts = [self.px(x, y) for x, y in xy]
        width = max(1, round(0.1 * R * self.proj.scale * self.ss))
        colour = style.path_colour(ball_id)
        if not style.is_stripe(ball_id):
            self.draw.line(pts, fill=colour, width=width, joint="curve")
            return
        dash = 0.03 * self.proj.scale * self.ss  # 3 cm dashes, 3 cm gaps
        for a, b in _dashes(np.asarray(pts), dash):
            self.draw.line([tuple(p) for p in (a, b)], fill=colour, width=width)

    def ball(self, ball_id: str, x: float, y: float) -> None:
        ss = self.ss
        rad = R * self.proj.scale * ss
        c, r = self.px(x, y)
        box = [c - rad, r - rad, c + rad, r + rad]
        edge = max(1, round(0.07 * rad))
        colour = style.ball_colour(ball_id)
        if style.is_stripe(ball_id):
            self.draw.ellipse(box, fill=colour)
            # white caps above and below a band of half-height 0.55 R
            half = np.degrees(np.arcsin(0.55))
            self.draw.chord(box, 180 + half, 360 - half, fill=style.WHITE)
            self.draw.chord(box, half, 180 - half, fill=style.WHITE)
        else:
            self.draw.ellipse(box, fill=colour)
        self.draw.ellipse(box, outline=style.BALL_EDGE, width=edge)
        if ball_id == CUE:
            return
        disc = 0.58 * rad
        self.draw.ellipse([c - disc, r - disc, c + disc, r + disc], fill=style.WHITE)
        font = _font(max(6, round(0.95 * rad)))
        self.draw.text((c, r), ball_id, fill=style.NUMBER_INK, font=font, anchor="mm")

    # -- header --------------------------------------------------------------------------
    def header(self, lines: Sequence[str]) -> None:
        h = self.proj.header * self.ss
        if h <= 0:
            return
        size = max(8, int(0.26 * h))  # three lines fit
        font = _font(size)
        for i, text in enumerate(lines[:3]):
            self.draw.text((0.5 * size, size * (1.15 * i + 0.75)), text, fill=style.HEADER_FG,
                           font=font, anchor="lm")

    def finish(self) -> NDArray[np.uint8]:
        out = self.img.resize(self.proj.size, Image.Resampling.BOX) if self.ss > 1 else self.img
        return np.asarray(out, dtype=np.uint8).copy()


def _dashes(pts: NDArray[np.float64], dash: float):
    """(start, end) pixel pairs of a polyline cut into dashes of ``dash`` px, gaps alike."""
    seg = np.diff(pts, axis=0)
    lens = np.hypot(seg[:, 0], seg[:, 1])
    s = np.concatenate([[0.0], np.cumsum(lens)])
    if s[-1] <= 0:
        return
    for start in np.arange(0.0, s[-1], 2 * dash):
        ts = np.linspace(start, min(start + dash, s[-1]), 8)
        xs = np.interp(ts, s, pts[:, 0])
        ys = np.interp(ts, s, pts[:, 1])
        for i in range(len(ts) - 1):
            yield (xs[i], ys[i]), (xs[i + 1], ys[i + 1])


def header_lines(state: TableState, last_line: str | None = None,
                 players: Sequence[str] = SEATS, result: str | None = None) -> list[str]:
    """The header text: the turn (or ``result`` once the game is over) and shot count,
    each seat's group and balls left, and ``last_line``."""
    seats = []
    for seat in (0, 1):
        g = state.groups[seat]
        on = "on the 8" if state.is_cleared(seat) else f"{len(state.remaining(g))} left"
        seats.append(f"{players[seat]} {g or 'open'}: {on}")
    turn = result or f"{players[state.shooter]} to shoot"
    lines = [f"shot {state.shot_count}  ·  {turn}", "   |   ".join(seats)]
    return lines + ([last_line] if last_line else [])


def table_image(
    state: TableState,
    *,
    paths: Mapping[str, NDArray[np.float64]] | None = None,
    header: Sequence[str] | None = None,
    projection: Projection = DEFAULT,
    supersample: int = SUPERSAMPLE,
) -> NDArray[np.uint8]:
    """Draw ``state`` top down.

    Args:
        state: the table (pocketed balls are not drawn).
        paths: ball id -> ``(n, 2)`` positions (m) to draw as the ball's path.
        header: the text lines above the table (default :func:`header_lines`).
        projection: size and placement (see :class:`Projection`).
        supersample: antialiasing factor (1 = none).

    Returns:
        ``(H, W, 3)`` uint8 RGB.
    """
    p = _Painter(projection, max(1, int(supersample)))
    p.table()
    for b in BALL_IDS:
        if paths and b in paths and b != CUE:
            p.path(b, np.asarray(paths[b], dtype=np.float64))
    if paths and CUE in paths:  # the cue ball's path on top of the others
        p.path(CUE, np.asarray(paths[CUE], dtype=np.float64))
    order = [b for b in BALL_IDS if b != EIGHT] + [EIGHT]
    for b in order:
        if state.on_table(b):
            p.ball(b, *state.position(b))
    p.header(header_lines(state) if header is None else header)
    return p.finish()
