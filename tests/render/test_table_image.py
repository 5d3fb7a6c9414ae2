"""The top-down image shows what is on the table: real pixels, not just a shape."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import render_test

from pool_marl import eight_ball_v0
from pool_marl.render import DEFAULT, sample_shot, table_image
from pool_marl.render import style
from pool_marl.table_state import POCKETS, R, TableState

LAYOUT = {"cue": (0.5, 0.5), "3": (0.5, 1.2), "10": (0.3, 1.5), "8": (0.7, 1.5), "5": (0.25, 0.9)}


def _pixel(img, x, y, dx=0.0, dy=0.0):
    """The pixel at table point (x, y), offset by (dx, dy) pixels (column, row)."""
    c, r = DEFAULT.to_pixel(x, y)
    return img[int(r + dy), int(c + dx)].astype(int)


def _close(px, rgb, tol=6):
    return np.abs(px - np.array(rgb)).max() <= tol


def test_balls_in_their_colours_at_their_positions():
    img = table_image(TableState.from_layout(LAYOUT))
    assert img.dtype == np.uint8 and img.shape == (*DEFAULT.size[::-1], 3)
    off = 0.8 * R * DEFAULT.scale  # inside the ball, outside its number disc
    # a solid: its colour all round the disc
    for dx, dy in ((off, 0), (-off, 0), (0, off), (0, -off)):
        assert _close(_pixel(img, *LAYOUT["3"], dx, dy), style.SOLID_COLOURS[3])
    # a stripe: the colour on the band, white above and below it
    assert _close(_pixel(img, *LAYOUT["10"], off, 0), style.SOLID_COLOURS[2])
    assert _close(_pixel(img, *LAYOUT["10"], -off, 0), style.SOLID_COLOURS[2])
    assert _close(_pixel(img, *LAYOUT["10"], 0, off), style.WHITE)
    assert _close(_pixel(img, *LAYOUT["10"], 0, -off), style.WHITE)
    # the 8: black with a white number disc; the cue ball white all over
    assert _close(_pixel(img, *LAYOUT["8"], off, 0), style.SOLID_COLOURS[8])
    assert np.abs(_pixel(img, *LAYOUT["8"], 0, -0.45 * R * DEFAULT.scale)
                  - np.array(style.WHITE)).max() < 40
    assert _close(_pixel(img, *LAYOUT["cue"]), style.WHITE)
    # cloth between the balls, pockets at their real centres
    assert _close(_pixel(img, 0.5, 0.9), style.CLOTH)
    for x, y in POCKETS.values():
        assert _close(_pixel(img, x, y), style.POCKET)


def test_a_pocketed_ball_is_not_drawn():
    orange = np.array(style.SOLID_COLOURS[5])

    def n_orange(img):
        return int((np.abs(img.astype(int) - orange).max(axis=2) <= 6).sum())

    with_5 = table_image(TableState.from_layout(LAYOUT))
    without = {b: p for b, p in LAYOUT.items() if b != "5"}
    without_5 = table_image(TableState.from_layout(without))
    assert n_orange(with_5) > 200  # a ball is ~ pi * 14^2 px
    assert n_orange(without_5) == 0
    assert _close(_pixel(without_5, *LAYOUT["5"]), style.CLOTH)


def test_env_rgb_array_draws_the_cue_ball_path():
    env = eight_ball_v0.env(render_mode="rgb_array", noise=False)
    layout = {"cue": (0.3, 0.4), "1": (0.8, 1.6)}
    env.reset(seed=1, options={"layout": layout})
    before = env.render()
    env.step(np.array([1.5, 90.0, 0.0, 0.0, 0.0]))  # straight up the table along x = 0.3
    img = env.render()
    raw = env.unwrapped
    path = sample_shot(raw.last_system).path("cue")
    assert len(path) > 10
    # a point half-way along the path, away from both balls
    x, y = path[len(path) // 2]
    assert np.hypot(x - 0.3, y - 0.4) > 4 * R and np.hypot(*(raw.table_state.position("cue")
                                                           - np.array([x, y]))) > 4 * R

    def patch(im):
        c, r = DEFAULT.to_pixel(x, y)
        return im[int(r) - 1 : int(r) + 2, int(c) - 1 : int(c) + 2].reshape(-1, 3).astype(int)

    assert (patch(img).min(axis=1) > 180).any()  # the white path line
    assert np.abs(patch(before) - np.array(style.CLOTH)).max() <= 6  # cloth before the shot
    # the cue ball is drawn where it stopped
    assert _close(_pixel(img, *raw.table_state.position("cue")), style.WHITE)


def test_pettingzoo_render_test_both_modes():
    assert eight_ball_v0.raw_env.metadata["render_modes"] == ["ansi", "rgb_array"]

    # render_test first builds an env with render_mode="human" to read the metadata:
    # "human" is accepted with a warning and renders nothing (no window, headless).
    with pytest.warns(UserWarning, match="human"):
        render_test(eight_ball_v0.env)
    with pytest.raises(ValueError, match="render_mode"):
        eight_ball_v0.env(render_mode="rgb-array")


def test_header_says_whose_turn_or_the_result():
    from pool_marl.render import header_lines

    st = TableState.from_layout(LAYOUT, shooter=1, shot_count=5)
    first, groups = header_lines(st)
    assert first == "shot 5  ·  player_1 to shoot"
    assert groups == "player_0 solid: 2 left   |   player_1 stripe: 1 left"
    assert header_lines(st, "last: x", result="game over: draw (shot_limit)") == [
        "shot 5  ·  game over: draw (shot_limit)", groups, "last: x"]


def test_rgb_array_mode_plays_the_same_game():
    """Keeping the System for drawing changes nothing in the game itself."""

    def shots(render_mode):
        env = eight_ball_v0.env(render_mode=render_mode)
        env.reset(seed=4, options={"layout": LAYOUT})
        rng = np.random.default_rng(0)
        out = []
        for _ in range(3):
            env.step(rng.uniform([0.5, 0, 0, -0.5, -0.5], [8, 360, 90, 0.5, 0.5]))
            out.append(env.infos[env.possible_agents[0]]["shot"])
            if render_mode:
                assert env.render().shape == (*DEFAULT.size[::-1], 3)
        return out

    assert shots("rgb_array") == shots(None)
