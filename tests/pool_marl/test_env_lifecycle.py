"""Environment copies carry the game; misuse before reset / after the end is a clear error."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from pool_marl import eight_ball_v0
from pool_marl.rules import Classroom
from pool_marl.table_state import TABLE

Y = TABLE.l / 2
SMALL = {"cue": (0.7, Y), "1": (0.3, 1.2), "9": (0.5, 1.6), "8": (0.2, 0.5)}
LOW, HIGH = [0.5, 0, 0, -0.5, -0.5], [8, 360, 90, 0.5, 0.5]


def _snapshot(env):
    raw = env.unwrapped
    return (raw.agent_selection, list(raw.agents), dict(raw.rewards), dict(raw._cumulative_rewards),
            dict(raw.terminations), dict(raw.truncations), repr(raw.infos), raw.table_state,
            raw.np_random.bit_generator.state)


def _play_on(env, actions_seed, n):
    """Steps ``env`` with seeded actions; the trace of everything it shows."""
    rng = np.random.default_rng(actions_seed)
    trace = []
    for agent in env.agent_iter(max_iter=n):
        obs, rew, term, trunc, info = env.last()
        trace.append((agent, obs.tobytes(), rew, term, trunc, repr(info)))
        env.step(None if term or trunc else rng.uniform(LOW, HIGH))
    return trace + [_snapshot(env)]


def _pickled(env):
    return pickle.loads(pickle.dumps(env))


@pytest.mark.parametrize("make", [eight_ball_v0.raw_env, eight_ball_v0.env], ids=["raw_env", "env"])
@pytest.mark.parametrize("clone", [copy.deepcopy, _pickled], ids=["deepcopy", "pickle"])
def test_copies_mid_game_continue_identically(make, clone):
    env = make(noise=True, clip_actions=True, reward="shaped")
    env.reset(seed=5, options={"layout": SMALL})
    _play_on(env, 0, 3)  # mid-game: a few shots played, rewards and infos set
    twin = clone(env)
    assert type(twin) is type(env) and _snapshot(twin) == _snapshot(env)
    assert _play_on(twin, 1, 40) == _play_on(env, 1, 40)


def test_copy_is_independent_of_the_original():
    env = eight_ball_v0.raw_env(noise=True)
    env.reset(seed=2, options={"layout": SMALL})
    twin = copy.deepcopy(env)
    env.step([3.0, 10.0, 0.0, 0.0, 0.0])
    assert twin.table_state.shot_count == 0 and env.table_state.shot_count == 1
    assert twin.np_random.bit_generator.state != env.np_random.bit_generator.state


def test_copies_of_an_rgb_array_env_keep_the_last_shot():
    env = eight_ball_v0.raw_env(noise=False, render_mode="rgb_array")
    env.reset(seed=2, options={"layout": SMALL})
    env.step([3.0, 10.0, 0.0, 0.0, 0.0])
    assert np.array_equal(copy.deepcopy(env).render(), env.render())
    assert np.array_equal(_pickled(env).render(), env.render())


@pytest.mark.parametrize("make", [eight_ball_v0.raw_env, eight_ball_v0.env], ids=["raw_env", "env"])
@pytest.mark.parametrize("call", [lambda e: e.step([2.0, 90.0, 0.0, 0.0, 0.0]), lambda e: e.observe("player_0"),
                                  lambda e: e.last()], ids=["step", "observe", "last"])
def test_before_reset_is_a_clear_error(make, call):
    with pytest.raises(RuntimeError, match=r"before reset\(\)"):
        call(make())


@pytest.mark.parametrize("make", [eight_ball_v0.raw_env, eight_ball_v0.env], ids=["raw_env", "env"])
def test_stepping_after_the_game_is_over_is_a_clear_error(make):
    env = make(noise=False, rules=Classroom(max_shots=1))  # one shot: the game is over
    env.reset(seed=0, options={"layout": SMALL})
    env.step([2.0, 90.0, 0.0, 0.0, 0.0])
    for _ in env.agent_iter():
        _, _, term, trunc, _ = env.last()
        assert term or trunc  # game over: each agent steps None once
        env.step(None)
    assert env.agents == []
    for call in (lambda: env.step(None), lambda: env.step([2.0, 90.0, 0.0, 0.0, 0.0]), env.last):
        with pytest.raises(RuntimeError, match=r"game is over.*reset\(\)"):
            call()


def test_table_state_copies_keep_every_field_and_stay_read_only():
    env = eight_ball_v0.raw_env(rules="standard")
    env.reset(seed=3)
    state = env.table_state  # the break: ball in hand in the kitchen
    assert state.ball_in_hand is not None and state.break_shot
    back = pickle.loads(pickle.dumps(state))
    assert back == state and (back.ball_in_hand, back.break_shot) == (state.ball_in_hand, state.break_shot)
    assert not back.xy.flags.writeable and not back.pocketed.flags.writeable
    assert copy.deepcopy(state) is state  # immutable: a copy is the state itself
