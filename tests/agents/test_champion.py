import numpy as np
import pytest

import agents
from agents.champion import ChampionAgent, is_rack, load_break
from pool_marl.geometry import aim_phi
from agents.position import LeaveValue, pot_probability, race, shot_ideas
from pool_marl import encode_observation, get_ruleset, rack, simulate_and_judge as outcome_from
from pool_marl.rules.classroom import groups_for
from tests.agents.conftest import (
    EARLY_EIGHT, EIGHT_HANGER, MID_GAME, STRAIGHT_IN, assert_repeats_and_leaves_obs, in_bounds, obs_of, outcome,
    state_of, straight_in_pots,
)

SMALL = dict(budget=60.0, n_ideas=4, n_keep=6)
"""A small budget: the pipeline whole, few simulations."""


def test_registered():
    assert isinstance(agents.make("champion", seed=0, **SMALL), ChampionAgent)


def test_pots_a_straight_in_shot():
    assert straight_in_pots(lambda seed: ChampionAgent(seed=seed, **SMALL)) >= 4


@pytest.mark.parametrize("layout", [EARLY_EIGHT, EIGHT_HANGER])
def test_avoids_an_early_eight(layout):
    aim = "1" if layout is EARLY_EIGHT else "8"
    naive = [2.5, aim_phi(layout["cue"], layout[aim]), 0, 0, 0]
    assert outcome(layout, naive).eight_pocketed  # the trap is real
    for seed in range(3):
        assert not outcome(layout, ChampionAgent(seed=seed, **SMALL).act(obs_of(layout))).eight_pocketed


def test_seeded_decisions_repeat_and_obs_untouched():
    assert_repeats_and_leaves_obs(lambda seed: ChampionAgent(seed=seed, **SMALL), obs_of(MID_GAME))


@pytest.mark.parametrize("off", ["veto", "adaptive", "rich", "position", "safety"])
def test_each_ingredient_switches_off(off):
    a = ChampionAgent(seed=0, **SMALL, **{off: False}).act(obs_of(MID_GAME, "stripe"))
    assert in_bounds(a)


def test_the_rack_plays_the_shipped_break_of_its_group():
    book = load_break()
    assert {"solid", "stripe"} <= set(book), "agents/data/champion_break.json is missing a group"
    for group in ("solid", "stripe"):
        obs = encode_observation(rack(np.random.default_rng(1), groups=groups_for(group)), 0)
        a = ChampionAgent(seed=0).act(obs)
        np.testing.assert_array_equal(a, book[group].action)
        s = rack(np.random.default_rng(2), groups=groups_for(group))
        assert outcome_from(s, a, rules="classroom").shot.first_contact in s.remaining(s.groups[0])  # noise-free: legal
    assert is_rack(rack(np.random.default_rng(5)))
    assert not is_rack(state_of(MID_GAME))


def test_budget_is_simulation_cost_not_time():
    agent = ChampionAgent(seed=0, **SMALL)
    agent.act(obs_of(MID_GAME))
    assert 0 < agent.spent <= 1.5 * SMALL["budget"]


def test_pot_estimate_prefers_short_straight_shots_and_sees_blockers():
    s = state_of(STRAIGHT_IN)
    cue, one = s.xy[0], s.xy[1]
    none = np.zeros((0, 2))
    assert pot_probability(cue, one, "rc", none) > 0.9
    assert pot_probability(cue - [0.3, 0.0], one, "rc", none) < pot_probability(cue, one, "rc", none)
    blocker = np.array([(cue + one) / 2])
    assert pot_probability(cue, one, "rc", blocker) == 0.0
    best = shot_ideas(s, ("1",))[0]
    assert (best.kind, best.pocket) == ("direct", "rc")


def test_race_table():
    w = race(0.55)
    assert np.all(w[0, 1:] == 1.0)
    assert np.all(np.diff(w[1:, 4]) < 0)  # needing more pots is worse
    assert np.all(np.diff(w[4, 1:]) > 0)  # the opponent needing more is better
    leave = LeaveValue(get_ruleset("classroom"))
    assert 0.0 < leave(state_of(MID_GAME)) < 1.0
