import numpy as np
import pytest

import agents
from agents import Policy
from agents.basic import BasicAgent
from agents.basic_pro import BasicAgentPro
from agents.new_agent import NewAgent
from agents.random_agent import RandomAgent
from pool_marl import eight_ball_v0, get_ruleset
from tests.agents.conftest import MID_GAME, in_bounds


@pytest.mark.parametrize("name, cls", [("basic", BasicAgent), ("basic_pro", BasicAgentPro),
                                       ("new", NewAgent), ("random", RandomAgent)])
def test_make_by_name(name, cls):
    p = agents.make(name, seed=1)
    assert isinstance(p, cls) and isinstance(p, Policy) and p.name == name


def test_make_by_path_and_params():
    p = agents.make("agents.new_agent:NewAgent", seed=0, n_local=3)
    assert isinstance(p, NewAgent) and p.n_local == 3


@pytest.mark.parametrize("name, params", [("new", {}), ("basic_pro", {}), ("random", {}),
                                          ("basic", {"init_points": 4, "n_iter": 1})])
def test_plays_in_the_env_loop(name, params):
    env = eight_ball_v0.env(noise=True)
    env.reset(seed=1, options={"layout": MID_GAME})
    player = agents.make(name, seed=1, **params)
    for k, agent in enumerate(env.agent_iter(max_iter=3)):
        obs, _, term, trunc, _ = env.last()
        if term or trunc:
            env.step(None)
            continue
        before = obs.copy()
        action = player.act(obs)
        np.testing.assert_array_equal(obs, before)
        assert in_bounds(action)
        env.step(action)


class _NoRules:
    name = "no_rules"

    def __init__(self, seed=None):
        self.seed = seed

    def act(self, observation):
        return np.array([1.0, 0.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("name", ["basic", "basic_pro", "new", "random"])
def test_make_hands_the_ruleset_to_the_player(name):
    ruleset = get_ruleset("classroom")
    p = agents.make(name, seed=0, rules=ruleset)
    assert p.rules is ruleset
    assert agents.make(name, seed=0).rules.name == "classroom"  # the default


def test_make_skips_rules_for_a_player_without_the_argument():
    agents.register("no_rules_test", _NoRules)
    try:
        p = agents.make("no_rules_test", seed=3, rules="classroom")
        assert isinstance(p, _NoRules) and p.seed == 3
    finally:
        agents.REGISTRY.pop("no_rules_test")
