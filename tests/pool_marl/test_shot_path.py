"""The one shot path: the environment and the planners' simulate-and-judge play a shot
through ``play_shot``; ``simulate`` takes an ``Action`` and always returns events."""

from __future__ import annotations

import numpy as np
import pytest

import pool_marl.physics as physics
from pool_marl import Action, TableState, decode_observation, eight_ball_v0, play_shot, simulate, simulate_and_judge
from pool_marl.table_state import TABLE

Y = TABLE.l / 2
SMALL = {"cue": (0.7, Y), "1": (0.3, 1.2), "9": (0.5, 1.6), "8": (0.2, 0.5)}


def test_env_step_and_simulate_and_judge_agree_with_noise():
    env = eight_ball_v0.env(noise=True)
    env.reset(seed=4, options={"layout": SMALL})
    state = env.unwrapped.table_state
    rng = np.random.default_rng(0)
    rng.bit_generator.state = env.unwrapped.np_random.bit_generator.state
    action = [3.0, 200.0, 5.0, 0.1, -0.1]
    env.step(action)
    planned = simulate_and_judge(state, action, rng=rng, noise=True)
    assert env.unwrapped.last_outcome == planned
    assert env.unwrapped.np_random.bit_generator.state == rng.bit_generator.state


def test_requested_and_played_actions_are_in_the_info():
    env = eight_ball_v0.env(noise=True)
    env.reset(seed=1, options={"layout": SMALL})
    env.step([9.0, 370.0, 0.0, 0.0, 0.0])  # out of range: env() clips it
    shot = env.unwrapped.infos["player_0"]["shot"]
    assert shot["requested"] == {"V0": 8.0, "phi": 10.0, "theta": 0.0, "a": 0.0, "b": 0.0}
    assert shot["action"] != shot["requested"]  # the noise is on the played action only


def test_simulate_takes_an_action_only():
    state = TableState.from_layout(SMALL)
    with pytest.raises(TypeError, match="expected an Action"):
        simulate(state, (2.0, 90.0, 0.0, 0.0, 0.0))
    shot = simulate(state, Action(2.0, 90.0))
    assert isinstance(shot, physics.ShotEvents) and shot.requested == shot.action == Action(2.0, 90.0)


def test_pooltool_failure_is_a_void_shot_but_our_bugs_propagate(monkeypatch):
    state = TableState.from_layout(SMALL, rules="classroom")

    def boom(*a, **kw):
        raise RuntimeError("pooltool failed")

    monkeypatch.setattr(physics, "run_pooltool", boom)
    outcome, _ = play_shot(state, Action(2.0, 90.0))
    assert outcome.shot.error == "RuntimeError: pooltool failed" and [str(f) for f in outcome.fouls] == ["sim_error"]
    monkeypatch.undo()

    def bug(*a, **kw):
        raise KeyError("our own event reading")

    monkeypatch.setattr(physics, "read_events", bug)
    with pytest.raises(KeyError, match="our own event reading"):
        simulate(state, Action(2.0, 90.0))


def test_play_shot_returns_the_system_for_rendering_only_when_asked():
    state = TableState.from_layout(SMALL, rules="classroom")
    outcome, system = play_shot(state, [2.0, 90.0, 0.0, 0.0, 0.0], keep_system=True)
    assert set(system.balls) == set(SMALL) and len(system.events) > 0
    assert all(len(b.history) == len(system.events) for b in system.balls.values())
    assert outcome == simulate_and_judge(state, [2.0, 90.0, 0.0, 0.0, 0.0])
    assert play_shot(state, [2.0, 90.0, 0.0, 0.0, 0.0]) == (outcome, None)


def test_a_state_is_judged_by_its_own_games_rules():
    """A standard-rules table planned without ``rules=`` is judged by the standard
    rules (never silently by the classroom's); a state that does not say, or a ruleset
    other than the state's, is refused."""
    env = eight_ball_v0.env(rules="standard")
    env.reset(seed=3)
    state = decode_observation(env.observe("player_0"))
    assert state.rules == "standard" and env.unwrapped.table_state.rules == "standard"
    break_ = {"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, 0.4)}
    assert simulate_and_judge(state, break_).details.was_break
    assert simulate_and_judge(state, break_).next_state.rules == "standard"
    with pytest.raises(ValueError, match="is a 'standard' game, not 'classroom'"):
        simulate_and_judge(state, break_, rules="classroom")
    with pytest.raises(ValueError, match="does not say which rules"):
        simulate_and_judge(TableState.from_layout(SMALL), [2.0, 90.0, 0, 0, 0])
    classroom = eight_ball_v0.env()
    classroom.reset(seed=3)
    assert decode_observation(classroom.observe("player_0")).rules == "classroom"
