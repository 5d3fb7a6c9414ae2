"""The environment as PettingZoo sees it: API and seed tests, determinism, bad input."""

from __future__ import annotations

import functools
import random

import numpy as np
import pytest
from pettingzoo.test import api_test, seed_test

from pool_marl import Action, decode_observation, eight_ball_v0
from pool_marl.table_state import TABLE

Y = TABLE.l / 2
SMALL = {"cue": (0.7, Y), "1": (0.3, 1.2), "9": (0.5, 1.6), "8": (0.2, 0.5)}


@pytest.mark.parametrize("rules", ["classroom", "standard"])
def test_api_test(rules):
    api_test(eight_ball_v0.env(rules=rules), num_cycles=15)


@pytest.mark.parametrize("rules", ["classroom", "standard"])
def test_seed_test(rules):
    seed_test(functools.partial(eight_ball_v0.env, rules=rules), num_cycles=15)


def test_metadata_and_spaces():
    env = eight_ball_v0.raw_env()
    assert env.metadata["name"] == "eight_ball_v0"
    assert env.possible_agents == ["player_0", "player_1"]
    box = env.action_space("player_0")
    assert box.dtype == np.float64 and box.shape == (5,)
    assert list(box.low) == [0.5, 0, 0, -0.5, -0.5] and list(box.high) == [8, 360, 90, 0.5, 0.5]
    assert env.observation_space("player_1").dtype == np.float64


def test_registered_in_pettingzoo_registry():
    pz = pytest.importorskip("pettingzoo")
    if not hasattr(pz, "make"):
        pytest.skip("this PettingZoo has no registry")
    env = pz.make("aec", "pool_marl/eight_ball-v0", noise=False)
    env.reset(seed=1)
    assert env.unwrapped.metadata["name"] == "eight_ball_v0"


def _play(seed, actions_seed, n):
    env = eight_ball_v0.env()
    env.reset(seed=seed)
    rng = np.random.default_rng(actions_seed)
    trace = []
    for agent in env.agent_iter(max_iter=n):
        obs, rew, term, trunc, info = env.last()
        trace.append((agent, obs.copy(), rew, term, trunc, info))
        env.step(None if term or trunc else rng.uniform([0.5, 0, 0, -0.5, -0.5], [8, 360, 90, 0.5, 0.5]))
    return trace


def test_same_seed_same_game_and_caller_rng_untouched():
    random.seed(123)
    np.random.seed(123)
    py_before, np_before = random.getstate(), np.random.get_state()
    a, b = _play(5, 9, 12), _play(5, 9, 12)
    assert random.getstate() == py_before
    assert all(np.array_equal(x, y) for x, y in zip(np.random.get_state(), np_before) if isinstance(x, np.ndarray))
    assert len(a) == len(b) == 12
    for (ag1, o1, r1, t1, tr1, i1), (ag2, o2, r2, t2, tr2, i2) in zip(a, b):
        assert ag1 == ag2 and np.array_equal(o1, o2) and r1 == r2 and t1 == t2 and i1 == i2


def test_different_seeds_different_racks():
    env = eight_ball_v0.env()
    racks = []
    for seed in range(4):
        env.reset(seed=seed)
        racks.append(env.observe("player_0"))
    assert all(not np.array_equal(racks[0], r) for r in racks[1:])


def test_noise_is_applied_and_reported():
    env = eight_ball_v0.env()
    env.reset(seed=3, options={"layout": SMALL})
    env.step(Action(2.0, 180.0))
    played = env.infos["player_0"]["shot"]["action"]
    assert played != Action(2.0, 180.0).to_dict()
    assert abs(played["V0"] - 2.0) < 0.6 and abs(played["phi"] - 180.0) < 0.6
    quiet = eight_ball_v0.env(noise=False)
    quiet.reset(seed=3, options={"layout": SMALL})
    quiet.step(Action(2.0, 180.0))
    assert quiet.infos["player_0"]["shot"]["action"] == Action(2.0, 180.0).to_dict()


def test_noise_scale_and_fields():
    env = eight_ball_v0.env(noise={"phi": 5.0, "V0": 0.0})
    env.reset(seed=3, options={"layout": SMALL})
    env.step(Action(2.0, 180.0))
    played = env.infos["player_0"]["shot"]["action"]
    assert played["V0"] == 2.0 and abs(played["phi"] - 180.0) > 1e-3
    with pytest.raises(ValueError, match="unknown fields"):
        eight_ball_v0.env(noise={"speed": 1.0})


def test_observation_roundtrip():
    env = eight_ball_v0.env(noise=False)
    env.reset(seed=0, options={"group": "stripe"})
    state = env.unwrapped.table_state
    for seat, agent in enumerate(env.possible_agents):
        decoded = decode_observation(env.observe(agent))
        assert np.array_equal(decoded.xy, state.xy) and decoded.groups == state.groups
        assert decoded.shooter == seat


@pytest.mark.parametrize(
    "action, field",
    [
        ([np.nan, 90, 0, 0, 0], "V0"),
        ([2, np.inf, 0, 0, 0], "phi"),
        ([2, 90, 0, 0, -np.inf], "b"),
        ([2, 90, 0], "shape"),
        (np.zeros((5, 1)), "shape"),
        ("shoot", "expected 5 numbers"),
        ({"V0": 2, "phi": 90}, "missing"),
        (None, "expected 5 numbers"),
        ([2, 90, 0, 0, "x"], "real numbers"),
    ],
)
def test_bad_actions_raise_clearly_and_leave_state(action, field):
    for make in (eight_ball_v0.env, eight_ball_v0.raw_env):
        env = make(noise=False)
        env.reset(seed=1, options={"layout": SMALL})
        before = env.unwrapped.table_state
        with pytest.raises(ValueError, match=field):
            env.step(action)
        assert env.unwrapped.table_state == before and env.agent_selection == "player_0"
        env.step(Action(2.0, 180.0))  # play goes on
        assert env.unwrapped.table_state.shot_count == 1


def test_out_of_range_raw_raises_wrapped_clips():
    raw = eight_ball_v0.raw_env(noise=False)
    raw.reset(seed=1, options={"layout": SMALL})
    with pytest.raises(ValueError, match=r"action.V0=9.0 is outside"):
        raw.step([9.0, 180, 0, 0, 0])
    env = eight_ball_v0.env(noise=False)
    env.reset(seed=1, options={"layout": SMALL})
    env.step([9.0, 540.0, -5.0, 0.7, -0.7])
    assert env.infos["player_0"]["shot"]["action"] == {"V0": 8.0, "phi": 180.0, "theta": 0.0, "a": 0.5, "b": -0.5}


@pytest.mark.parametrize(
    "layout, msg",
    [
        ({"cue": (0.5, 0.5), "1": (0.51, 0.5)}, "overlap"),
        ({"cue": (0.5, 0.5), "1": (1.5, 0.5)}, "off the playing surface"),
        ({"cue": (0.5, 0.5), "16": (0.2, 0.5)}, "unknown ball"),
        ({"1": (0.2, 0.5)}, "cue ball"),
        ({"cue": (np.nan, 0.5)}, "not finite"),
    ],
)
def test_bad_layouts(layout, msg):
    env = eight_ball_v0.env()
    with pytest.raises(ValueError, match=msg):
        env.reset(seed=0, options={"layout": layout})


def test_bad_group():
    with pytest.raises(ValueError, match="solid"):
        eight_ball_v0.env().reset(options={"group": "spots"})


def test_shaped_reward_is_opt_in():
    layout = {"cue": (0.7, Y), "1": (0.3, Y), "9": (0.5, 1.6)}
    for reward, expected in (("terminal", 0.0), ("shaped", 0.5)):
        env = eight_ball_v0.env(noise=False, reward=reward)
        env.reset(seed=0, options={"layout": layout})
        env.step(Action(2.0, 180.0))
        assert env.rewards["player_0"] == pytest.approx(expected)


def test_ansi_render():
    env = eight_ball_v0.env(render_mode="ansi", noise=False)
    env.reset(seed=0, options={"layout": SMALL})
    env.step(Action(2.0, 180.0))
    text = env.render()
    assert "player_1 to shoot" in text and "last:" in text


def test_observation_space_holds_a_ball_resting_in_the_jaws():
    # seen after random shots: a ball stopped at x = -0.00046, inside the lb pocket's mouth
    from pool_marl import TableState, encode_observation

    layout = {"cue": (0.5, 0.5), "3": (-0.00046, 0.0334)}
    with pytest.raises(ValueError, match="validate=False"):
        TableState.from_layout(layout)
    state = TableState.from_layout(layout, validate=False)
    obs = encode_observation(state, 0)
    assert eight_ball_v0.env().observation_space("player_0").contains(obs)
