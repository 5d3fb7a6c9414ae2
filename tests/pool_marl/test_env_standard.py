"""The environment under ``rules="standard"``: the Dict action, placement (raise or move),
bad input, the observation's extra values, truncation, and classroom left as it was."""

from __future__ import annotations

import attrs
import numpy as np
import pytest

from pool_marl import decode_observation, eight_ball_v0, get_ruleset
from pool_marl.table_state import HEAD_STRING, TABLE, BallInHand, R

Y = TABLE.l / 2
SHOT = [2.0, 180.0, 0.0, 0.0, 0.0]
POT = {"cue": (0.7, Y), "1": (0.3, Y), "9": (0.5, 1.6), "8": (0.2, 0.5)}


def standard(make=eight_ball_v0.env, **kw):
    env = make(rules="standard", noise=False, **kw)
    env.reset(seed=4)
    return env


def test_spaces():
    env = eight_ball_v0.raw_env(rules="standard")
    space = env.action_space("player_0")
    assert set(space.spaces) == {"shot", "cue", "pocket"} and space["pocket"].n == 6
    assert env.observation_space("player_0").shape == (55,)
    assert eight_ball_v0.raw_env().observation_space("player_0").shape == (52,)  # classroom as before


def test_the_break_from_a_placement_in_the_kitchen():
    env = standard()
    obs = env.observe("player_0")
    assert list(obs[52:]) == [1.0, 1.0, 1.0] and obs[49] == 0  # in hand, kitchen, break; open
    env.step({"shot": [8.0, 90.0, 0, 0, 0], "cue": (TABLE.w / 2, 0.3), "pocket": 0})
    info = env.infos["player_0"]["shot"]
    assert info["break"] and info["placed"] == [TABLE.w / 2, 0.3] and not info["placement_moved"]
    assert info["called"] is None and info["groups"] == [None, None]


def test_raw_env_raises_on_an_illegal_placement_and_the_game_is_unchanged():
    env = standard(eight_ball_v0.raw_env)
    before = env.table_state
    with pytest.raises(ValueError, match=r"action\['cue'\].*outside the kitchen"):
        env.step({"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, 1.0)})
    assert env.table_state == before and env.agent_selection == "player_0"


def test_env_moves_an_illegal_placement_and_says_so():
    env = standard()
    env.step({"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, 1.0)})
    info = env.infos["player_0"]["shot"]
    assert info["placement_moved"] and info["action"]["cue"] == [0.5, 1.0]
    assert info["placed"] == [0.5, HEAD_STRING]


@pytest.mark.parametrize("action, field", [
    ({"shot": SHOT}, r"action\['cue'\]: missing"),
    ({"shot": SHOT, "cue": (np.nan, 0.3)}, r"action\['cue'\].*finite"),
    ({"shot": SHOT, "cue": ["a", "b"]}, r"action\['cue'\]"),
    ({"shot": [np.nan, 90, 0, 0, 0], "cue": (0.5, 0.3)}, r"action\['shot'\]\.V0"),
    ({"shot": SHOT, "cue": (0.5, 0.3), "pocket": "middle"}, r"action\['pocket'\]"),
    ({"cue": (0.5, 0.3)}, r"action\['shot'\]"),
    ([2.0, 90.0, 0, 0, 0], r"action\['cue'\]: missing"),
    (None, "action"),
])
@pytest.mark.parametrize("make", [eight_ball_v0.env, eight_ball_v0.raw_env])
def test_bad_input_raises_naming_the_field_game_unchanged(action, field, make):
    env = standard(make)
    before = env.unwrapped.table_state
    with pytest.raises(ValueError, match=field):
        env.step(action)
    assert env.unwrapped.table_state == before
    env.step({"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, 0.3)})  # play goes on
    assert env.unwrapped.table_state.shot_count == 1


def test_observation_roundtrip_carries_the_standard_facts():
    env = standard()
    for seat, agent in enumerate(env.possible_agents):
        s = decode_observation(env.observe(agent))
        assert s.groups == (None, None) and s.shooter == seat
        assert s.ball_in_hand is BallInHand.KITCHEN and s.break_shot
    raw = env.unwrapped
    raw.state_ = attrs.evolve(raw.state_, groups=(None, None),
                              ball_in_hand=BallInHand.ANYWHERE, break_shot=False)
    s = decode_observation(env.observe("player_0"))
    assert s.ball_in_hand is BallInHand.ANYWHERE and not s.break_shot
    assert get_ruleset("standard").legal_targets(s) == tuple(b for b in s.balls_on_table() if b not in ("cue", "8"))


def test_groups_in_the_observation_after_they_are_decided():
    env = eight_ball_v0.env(rules="standard", noise=False)
    env.reset(seed=0, options={"layout": POT})
    env.step({"shot": SHOT})
    assert env.infos["player_0"]["shot"]["groups"] == ["solid", "stripe"]
    assert env.observe("player_0")[49] == 1 and env.observe("player_1")[49] == 2
    assert env.agent_selection == "player_0"  # potted its own ball


def test_the_shot_limit_truncates_without_a_winner():
    env = eight_ball_v0.env(rules="standard", noise=False)
    env.reset(seed=0, options={"layout": {"cue": (0.6, Y - 0.3), "1": (0.45, Y - 0.3), "9": (0.5, 1.6)}})
    raw = env.unwrapped
    raw.state_ = attrs.evolve(raw.state_, shot_count=raw.rules.max_shots - 1)
    env.step({"shot": SHOT})
    assert all(env.truncations.values()) and not any(env.terminations.values())
    assert env.rewards == {"player_0": 0.0, "player_1": 0.0}


def test_ball_in_hand_after_a_foul_is_in_the_observation():
    env = eight_ball_v0.env(rules="standard", noise=False)
    env.reset(seed=0, options={"layout": {"cue": (0.5, 0.5), "1": (0.5, 1.6), "9": (0.2, 1.6)}})
    env.step({"shot": [1.0, 0.0, 0, 0, 0]})  # no contact
    assert env.agent_selection == "player_1"
    obs = env.observe("player_1")
    assert list(obs[52:]) == [1.0, 0.0, 0.0]
    env.step({"shot": [2.0, 90.0, 0, 0, 0], "cue": (0.5, 1.3)})
    assert env.infos["player_1"]["shot"]["placed"] == [0.5, 1.3]


def test_a_placement_touching_a_ball_is_moved_clear_of_it():
    env = eight_ball_v0.env(rules="standard", noise=False)
    env.reset(seed=0, options={"layout": {"cue": (0.5, 0.5), "1": (0.5, 1.6), "9": (0.2, 1.6)},
                               "ball_in_hand": "anywhere"})
    env.step({"shot": [1.0, 0.0, 0, 0, 0], "cue": (0.5, 1.6)})
    x, y = env.infos["player_0"]["shot"]["placed"]
    assert np.hypot(x - 0.5, y - 1.6) == pytest.approx(2 * R, abs=1e-5)


def test_ansi_render_says_break_ball_in_hand_and_placement():
    env = eight_ball_v0.env(rules="standard", noise=False, render_mode="ansi")
    env.reset(seed=4)
    assert env.render().startswith("shot 0, player_0 to break, cue ball in hand (kitchen)")
    env.step({"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, 0.3)})
    assert "cue placed (0.500,0.300)" in env.render()
