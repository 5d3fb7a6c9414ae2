import numpy as np

from agents.basic_pro import BasicAgentPro, ghost_candidates, normalise
from pool_marl.noise import NoiseModel
from tests.agents.conftest import (
    MID_GAME, assert_repeats_and_leaves_obs, in_bounds, obs_of, rack_obs, state_of, straight_in_pots,
)


def test_candidates_four_per_pair():
    cands = ghost_candidates(state_of(MID_GAME), ("2", "5"))
    assert len(cands) == 2 * 6 * 4
    v, phi = cands[0][0], cands[0][1]
    assert 1.0 <= v <= 6.0
    np.testing.assert_allclose(cands[1][:2], [min(v + 1.5, 7.5), phi])
    np.testing.assert_allclose(cands[2][1], (phi + 0.5) % 360)
    np.testing.assert_allclose(cands[3][1], (phi - 0.5) % 360)
    assert all(c[2] == c[3] == c[4] == 0 for c in cands)


def test_normalise():
    assert normalise(-500) == 0 and normalise(150) == 1 and normalise(-1000) == 0 and normalise(500) == 1
    assert normalise(50) == 550 / 650


def test_pots_a_straight_in_shot_noise_off():
    assert straight_in_pots(lambda seed: BasicAgentPro(seed=seed)) >= 4


def test_mid_game_and_fresh_rack_in_bounds():
    assert in_bounds(BasicAgentPro(seed=0).act(obs_of(MID_GAME, "stripe")))
    assert in_bounds(BasicAgentPro(seed=0, n_sims=8, n_candidates=8).act(rack_obs(2)))


def test_seeded_decisions_repeat_and_obs_untouched():
    assert_repeats_and_leaves_obs(lambda seed: BasicAgentPro(seed=seed), obs_of(MID_GAME))


def test_own_noise_model():
    assert BasicAgentPro().noise == NoiseModel(sigma=(0.1, 0.15, 0.1, 0.005, 0.005))
