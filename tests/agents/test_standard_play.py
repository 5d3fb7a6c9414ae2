"""Every player plays standard 8-ball: the break from the kitchen, a searched placement
under ball in hand, a group chosen by play on an open table, the 8 called (noise off)."""

from __future__ import annotations

import numpy as np
import pytest

import agents
from agents.placement import choose_spot
from pool_marl import Action, EndReason, TableState, eight_ball_v0, encode_observation, get_ruleset, simulate_and_judge
from pool_marl.config import GameConfig
from pool_marl.table_state import HEAD_STRING, TABLE, BallInHand, Group
from tests.agents.conftest import EIGHT_HANGER, MID_GAME

RULES = get_ruleset("standard")
FAST = {"basic": {"init_points": 4, "n_iter": 1}, "basic_pro": {"n_sims": 8, "n_candidates": 8},
        "new": {"n_candidates": 8, "n_robust": 2, "n_local": 1}, "random": {},
        "champion": {"budget": 60.0, "n_ideas": 4, "n_keep": 6}}
NAMES = sorted(FAST)


def player(name, seed=0):
    return agents.make(name, seed=seed, rules="standard", **FAST[name])


def obs(state: TableState) -> np.ndarray:
    return encode_observation(state, state.shooter, extended=True)


def legal(state: TableState, action) -> tuple[TableState, Action]:
    """The action as the raw environment takes it (nothing clipped or moved)."""
    return RULES.prepare(state, action, clip=False)


@pytest.mark.parametrize("name", NAMES)
def test_breaks_from_a_legal_kitchen_spot(name):
    state = RULES.initial_state(np.random.default_rng(1), {})
    placed, strike = legal(state, player(name).act(obs(state)))
    assert placed.position("cue")[1] <= HEAD_STRING and strike.cue == placed.position("cue")


@pytest.mark.parametrize("name", NAMES)
def test_places_legally_under_ball_in_hand_after_a_scratch(name):
    s = TableState.from_layout(MID_GAME, groups=(Group.SOLID, Group.STRIPE), ball_in_hand="anywhere")
    s = s.with_balls(np.where(np.arange(16)[:, None] == 0, 0.0, s.xy), s.pocketed | (np.arange(16) == 0))  # cue down
    placed, _ = legal(s, player(name).act(obs(s)))
    assert placed.on_table("cue") and RULES.placement_problem(s, placed.position("cue")) is None


@pytest.mark.parametrize("name", ["basic", "basic_pro", "new", "champion"])
def test_calls_the_pocket_its_planned_eight_drops_in(name):
    s = TableState.from_layout({k: v for k, v in EIGHT_HANGER.items() if k != "1"},
                               groups=(Group.SOLID, Group.STRIPE))
    assert RULES.constraints(s).call_required
    wins = 0
    for seed in range(3):
        action = player(name, seed).act(obs(s))
        o = simulate_and_judge(s, action, rules=RULES)
        assert action.pocket is not None
        if o.eight_pocketed:  # its plan, played noise-free: the 8 drops where it called
            assert o.end is EndReason.EIGHT_LEGAL
        wins += o.end is EndReason.EIGHT_LEGAL and action.pocket == "lb"
    assert wins >= (0 if name == "basic" else 2)  # basic: a tiny search budget here


def test_the_placement_search_follows_the_look_ahead():
    s = TableState.from_layout(MID_GAME, groups=(Group.SOLID, Group.STRIPE), ball_in_hand="anywhere")
    for corner in ((0.0, 0.0), (TABLE.w, TABLE.l)):
        placed = choose_spot(s, RULES, lambda p: -np.hypot(*(np.array(p.position("cue")) - corner)), n_look=45)
        spots = RULES.placement_grid(s)
        nearest = min(spots, key=lambda q: np.hypot(*(np.array(q) - corner)))
        assert placed.position("cue") == nearest


def test_new_agent_places_where_its_look_ahead_pots():
    # ball in hand with one solid near a pocket: the chosen spot has a pot the judge accepts
    s = TableState.from_layout({"cue": (0.5, 1.0), "2": (0.12, 1.75), "11": (0.8, 0.4), "8": (0.5, 0.3)},
                               groups=(Group.SOLID, Group.STRIPE), ball_in_hand="anywhere")
    action = agents.make("new", seed=0, rules="standard").act(obs(s))
    o = simulate_and_judge(s, action, rules=RULES)
    assert o.own_pocketed == ("2",) and o.details.placed == action.cue


@pytest.mark.parametrize("name", ["basic_pro", "new", "champion"])
def test_open_table_group_chosen_by_play(name):
    s = TableState.from_layout(MID_GAME, groups=(None, None))
    action = player(name).act(obs(s))
    o = simulate_and_judge(s, action, rules=RULES)
    assert o.fouls == ()
    if o.own_pocketed:
        assert o.next_state.groups[0] in (Group.SOLID, Group.STRIPE)


def test_classroom_players_still_return_five_numbers():
    a = agents.make("new", seed=0, n_local=1).act(encode_observation(
        TableState.from_layout(MID_GAME), 0))
    assert isinstance(a, np.ndarray) and a.shape == (5,)


@pytest.mark.parametrize("name", NAMES)
def test_plays_standard_games_in_the_raw_env(name):
    env = eight_ball_v0.raw_env(rules="standard", noise=True)  # raw: nothing moved for them
    env.reset(seed=2)
    p = player(name)
    for agent in env.agent_iter(max_iter=4):
        o, _, term, trunc, _ = env.last()
        if term or trunc:
            env.step(None)
            continue
        before = o.copy()
        env.step(p.act(o))
        np.testing.assert_array_equal(o, before)
        assert not env.infos[agent]["shot"]["placement_moved"]


THREE_BALLS = {"cue": (0.5, 0.5), "3": (0.25, 1.5), "12": (0.75, 1.2), "8": (0.5, 1.6)}


def _champion_game(layout, seed):
    from evaluation.game import play_game
    from evaluation.settings import GameSettings

    settings = GameSettings(GameConfig(rules="standard", layout=layout), decision_timeout=60.0)
    pair = (agents.make("champion", rules="standard"), agents.make("basic_pro", rules="standard"))
    record = play_game(pair, seed=seed, settings=settings, group="solid")
    assert record.forfeit is None and record.end is not None
    assert all(s.decision_time < 60.0 for s in record.shots)
    return record


def test_champion_plays_a_three_ball_standard_game():
    _champion_game(THREE_BALLS, seed=3)


@pytest.mark.slow
def test_champion_plays_a_standard_game_from_the_rack():
    record = _champion_game(None, seed=3)
    book = agents.make("champion", rules="standard").breaks["standard"]
    first = record.shots[0]
    assert tuple(first.action.cue) == book.cue  # the shipped break from its spot
    np.testing.assert_array_equal(first.requested.to_array(), book.action)


def test_champion_ball_in_hand_at_full_budget_places_legally_and_pots():
    s = TableState.from_layout({"cue": (0.5, 1.0), "2": (0.12, 1.75), "11": (0.8, 0.4), "8": (0.5, 0.3)},
                               groups=(Group.SOLID, Group.STRIPE), ball_in_hand="anywhere")
    action = agents.make("champion", seed=0, rules="standard").act(obs(s))
    placed, _ = legal(s, action)
    assert RULES.placement_problem(s, action.cue) is None
    o = simulate_and_judge(s, action, rules=RULES)
    assert o.details.placed == action.cue and o.own_pocketed == ("2",)
