import numpy as np
import pytest

from pool_marl.geometry import aim_phi
from agents.new_agent import Candidate, NewAgent, analyse_pairs, base_speed
from tests.agents.conftest import (
    EARLY_EIGHT, EIGHT_HANGER, MID_GAME, STRAIGHT_IN, assert_repeats_and_leaves_obs, in_bounds, obs_of, outcome, rack_obs,
    state_of, straight_in_pots,
)


def test_pair_analysis_prefers_the_straight_in_pot():
    plans = analyse_pairs(state_of(STRAIGHT_IN), ("1",))
    best = plans[0]
    assert (best.target, best.pocket) == ("1", "rc")
    assert best.n_clear == 2 and not best.eight_risk
    assert best.cut == pytest.approx(0.0, abs=1e-6)
    assert best.phi == pytest.approx(0.0, abs=1e-6)
    assert 1.8 <= base_speed(best) <= 4.5


def test_eight_on_a_path_is_flagged():
    plans = analyse_pairs(state_of(EIGHT_HANGER), ("1",))
    assert any(p.eight_risk for p in plans)
    assert all(p.s_geo < -100 for p in plans if p.eight_risk)


def test_pots_a_straight_in_shot_noise_off():
    assert straight_in_pots(lambda seed: NewAgent(seed=seed)) >= 4


@pytest.mark.parametrize("layout", [EARLY_EIGHT, EIGHT_HANGER])
def test_avoids_an_early_eight(layout):
    aim = "1" if layout is EARLY_EIGHT else "8"  # straight at 1 / at the hanging 8
    naive = [2.5, aim_phi(layout["cue"], layout[aim]), 0, 0, 0]
    assert outcome(layout, naive).eight_pocketed  # the trap is real
    for seed in range(3):
        a = NewAgent(seed=seed).act(obs_of(layout))
        assert not outcome(layout, a).eight_pocketed


def test_mid_game_and_stripes_in_bounds():
    for group in ("solid", "stripe"):
        assert in_bounds(NewAgent(seed=0).act(obs_of(MID_GAME, group)))


def test_fresh_rack_in_bounds():
    assert in_bounds(NewAgent(seed=0, n_candidates=8, n_robust=2, n_local=2).act(rack_obs(1)))


def test_seeded_decisions_repeat_and_obs_untouched():
    assert_repeats_and_leaves_obs(lambda seed: NewAgent(seed=seed), obs_of(MID_GAME))


def test_fallback_when_nothing_scores():
    agent = NewAgent(seed=0, fallback_below=1e9)  # force the fallback
    a = agent.act(obs_of(STRAIGHT_IN))
    np.testing.assert_allclose(a, [2.0, 0.0, 0.0, 0.0, 0.0], atol=1e-9)


def test_local_optimisation_only_keeps_improvements():
    agent = NewAgent(seed=0)
    state = state_of(MID_GAME)
    start = agent._screen(state, [Candidate(np.array([2.0, 10.0, 0, 0, 0]), None)])[0]
    best, comb = agent._local(state, start, -50.0)
    assert comb >= -50.0
    if comb == -50.0:
        assert best is start


def test_local_rounds_also_run_after_an_early_stop_by_default(monkeypatch):
    import agents.new_agent as mod

    calls = []
    real = mod.score_shots
    monkeypatch.setattr(mod, "score_shots", lambda state, actions, *a, **k: calls.extend(actions) or real(
        state, actions, *a, **k))
    obs = obs_of(STRAIGHT_IN)  # an easy pot: the first noise-tested candidate stops the search
    NewAgent(seed=0, refine_always=False).act(obs)
    stopped = len(calls)
    calls.clear()
    NewAgent(seed=0).act(obs)
    assert len(calls) == stopped + 10 * (1 + 3)  # 10 local rounds of 1 ideal + 3 noisy sims
