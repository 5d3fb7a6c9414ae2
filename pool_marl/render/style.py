"""Colours of the table and of the balls, shared by the image and the replay page."""

from __future__ import annotations

from pool_marl.table_state import BALL_IDS, CUE, EIGHT, STRIPES

RGB = tuple[int, int, int]

CLOTH: RGB = (38, 122, 78)
CUSHION: RGB = (24, 92, 56)
RAIL: RGB = (104, 60, 30)
RAIL_EDGE: RGB = (70, 38, 18)
POCKET: RGB = (12, 12, 12)
DIAMOND: RGB = (236, 228, 200)
HEADER_BG: RGB = (28, 30, 36)
HEADER_FG: RGB = (240, 240, 240)
BALL_EDGE: RGB = (20, 20, 20)
WHITE: RGB = (250, 250, 244)
NUMBER_INK: RGB = (12, 12, 12)

SOLID_COLOURS: dict[int, RGB] = {
    1: (247, 198, 0),  # yellow
    2: (21, 70, 176),  # blue
    3: (211, 32, 42),  # red
    4: (91, 42, 134),  # purple
    5: (242, 107, 29),  # orange
    6: (11, 110, 52),  # green
    7: (122, 30, 30),  # maroon
    8: (16, 16, 16),  # black
}


def ball_colour(ball_id: str) -> RGB:
    """The ball's main colour (a stripe's stripe colour; the cue ball's white)."""
    if ball_id == CUE:
        return WHITE
    n = int(ball_id)
    return SOLID_COLOURS[n - 8 if n > 8 else n]


def is_stripe(ball_id: str) -> bool:
    return ball_id in STRIPES


def path_colour(ball_id: str) -> RGB:
    """The colour a ball's path is drawn in (the 8's in dark grey, to show on the cloth)."""
    return (40, 40, 40) if ball_id == EIGHT else ball_colour(ball_id)


def hex_colour(rgb: RGB) -> str:
    return "#%02x%02x%02x" % rgb


def palette() -> dict[str, dict[str, object]]:
    """Every ball's colour, stripe flag and path colour as hex strings (for the page)."""
    return {
        b: {
            "colour": hex_colour(ball_colour(b)),
            "stripe": is_stripe(b),
            "path": hex_colour(path_colour(b)),
        }
        for b in BALL_IDS
    }
