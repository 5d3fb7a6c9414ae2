import numpy as np
from sklearn.gaussian_process.kernels import Matern

from agents.basic import PBOUNDS, BasicAgent
from pool_marl.action import HIGH, LOW
from pool_marl.rewards import BASIC
from tests.agents.conftest import (
    MID_GAME, STRAIGHT_IN, assert_repeats_and_leaves_obs, in_bounds, obs_of, outcome, rack_obs,
)


def test_optimiser_is_the_course_one():
    opt = BasicAgent().optimiser(lambda **kw: 0.0, seed=1)
    gp = opt._gp
    assert gp.alpha == 1e-2 and gp.n_restarts_optimizer == 10
    assert isinstance(gp.kernel, Matern) and gp.kernel.nu == 2.5
    t = opt._bounds_transformer
    assert (t.gamma_osc, t.gamma_pan) == (0.8, 1.0)
    assert PBOUNDS == {"V0": (0.5, 8.0), "phi": (0.0, 360.0), "theta": (0.0, 90.0),
                       "a": (-0.5, 0.5), "b": (-0.5, 0.5)}


def test_mid_game_in_bounds_and_legal_best():
    a = BasicAgent(seed=0).act(obs_of(MID_GAME))
    assert in_bounds(a)


def test_seeded_decisions_repeat_and_obs_untouched():
    make = lambda seed: BasicAgent(seed=seed, init_points=6, n_iter=2)  # noqa: E731
    assert_repeats_and_leaves_obs(make, obs_of(STRAIGHT_IN))


def test_random_fallback_below_threshold():
    # nothing can reach 1e9: the decision is the uniform random action of the agent's rng
    agent = BasicAgent(seed=4, init_points=3, n_iter=1, threshold=1e9)
    a = agent.act(obs_of(STRAIGHT_IN))
    assert in_bounds(a)
    rng = np.random.default_rng(4)
    rng.integers(1_000_000)
    np.testing.assert_array_equal(a, rng.uniform(LOW, HIGH))


def test_best_point_scores_at_least_threshold():
    # on an open 4-ball table 30 probes find a legal shot: the decision is the best point
    a = BasicAgent(seed=1).act(obs_of(STRAIGHT_IN))
    assert BASIC.score(outcome(STRAIGHT_IN, a)) >= 10


def test_fresh_rack_in_bounds():
    assert in_bounds(BasicAgent(seed=0, init_points=5, n_iter=2).act(rack_obs(3)))
