"""The outside check: our standard rules against pooltool 0.6.0's own 8-ball ruleset on
the same simulated shots (``tests/pool_marl/pooltool_check.py``). Every point where they
agree is asserted; every difference must fall in a category that
``docs/standard-rules.md`` lists with whose reading follows the WPA rules."""

from __future__ import annotations

import pytest

import pooltool as pt
from pooltool.ruleset import get_ruleset as pt_ruleset
from pooltool.ruleset.datatypes import Player
from pooltool.ruleset.utils import is_ball_pocketed

from pool_marl import Action
from pool_marl.physics import build_system
from pool_marl.table_state import TABLE, Group, TableState
from pooltool.ruleset.eight_ball import BallGroup

from tests.pool_marl.pooltool_check import CATEGORIES, Case, add_pocketed, category, cross_check, judge_both

Y = TABLE.l / 2
SOLID_0 = (Group.SOLID, Group.STRIPE)


def check(layout, action, call=None, **state_kw):
    state = TableState.from_layout(layout, **state_kw)
    case = Case(state, action, *(call or (None, None)))
    points = judge_both(case)
    return points, category(case, points)


def test_they_agree_on_the_eight_early():
    points, _ = check({"cue": (0.7, Y), "8": (0.3, Y), "1": (0.5, 1.6)}, Action(2.0, 180), ("1", "lc"),
                      groups=SOLID_0)
    assert points["game_over"] == (True, True) and points["winner"] == (False, False)


def test_they_agree_on_the_called_eight_and_the_wrong_pocket():
    layout = {"cue": (0.7, Y), "8": (0.3, Y), "9": (0.2, 0.3)}
    points, _ = check(layout, Action(2.0, 180, pocket="lc"), ("8", "lc"), groups=SOLID_0)
    assert points["winner"] == (True, True)
    points, _ = check(layout, Action(2.0, 180, pocket="lb"), ("8", "lb"), groups=SOLID_0)
    assert points["winner"] == (False, False)


def test_they_agree_on_ball_in_hand_after_a_scratch():
    points, _ = check({"cue": (0.2, Y), "1": (0.5, 1.6), "9": (0.2, 0.3)}, Action(2.0, 180), ("1", "lt"),
                      groups=SOLID_0)
    assert points["foul"] == (True, True) and points["ball_in_hand"] == (True, True)
    assert points["ball_in_hand_kitchen"] == (False, False)  # anywhere, after the break


def test_they_agree_on_the_group_of_a_called_pot():
    points, _ = check({"cue": (0.7, Y), "12": (0.3, Y), "13": (0.8, 1.7), "1": (0.5, 1.6)}, Action(2.0, 180),
                      ("12", "lc"), groups=(None, None))
    assert points["turn_passes"] == (False, False)
    assert points["groups"][0] == points["groups"][1] == BallGroup.STRIPES


def test_the_eight_on_the_break_differs():
    points, cat = check({"cue": (0.7, Y), "8": (0.3, Y), "1": (0.5, 1.6)}, Action(2.0, 180),
                        groups=(None, None), break_shot=True, ball_in_hand="kitchen")
    assert points["game_over"] == (False, True) and cat == "eight_on_break"


def test_call_shot_differs():
    # the 12 drops in lc but the shooter called the rt pocket
    points, cat = check({"cue": (0.7, Y), "12": (0.3, Y), "1": (0.5, 1.6)}, Action(2.0, 180), ("12", "rt"),
                        groups=(None, None))
    assert points["turn_passes"] == (False, True) and cat == "call_shot"


def test_pooltools_substring_ball_ids():
    # pooltool's is_ball_pocketed matches ids by substring: "1" counts as pocketed when
    # the 11 drops. Its 8-ball rules only ask about "cue" and "8", so they are not hit.
    system = build_system(TableState.from_layout({"cue": (0.7, Y), "11": (0.3, Y), "2": (0.5, 1.6)}),
                          Action(2.0, 180))
    pt.simulate(system, inplace=True)
    assert is_ball_pocketed(system, "11") and is_ball_pocketed(system, "1")


def test_pooltool_crashes_when_a_non_eight_ball_is_called_on_the_eight():
    rules = pt_ruleset(pt.GameType.EIGHTBALL)(players=[Player("a"), Player("b")])
    state = TableState.from_layout({"cue": (0.7, Y), "8": (0.3, Y), "9": (0.2, 0.3)})  # solids cleared
    system = build_system(state, Action(2.0, 180))
    pt.simulate(system, inplace=True)
    add_pocketed(system, state)
    rules.shot_constraints.hittable = ("8",)
    rules.shot_constraints.ball_call, rules.shot_constraints.pocket_call = "9", "rt"
    with pytest.raises(AssertionError):
        rules.get_score(system)


def _assert_cross_check(n):
    agree, differ, unexplained = cross_check(n, seed=0)
    assert unexplained == []
    assert {k.split(":")[1] for k in differ} <= set(CATEGORIES)
    for point in ("foul", "game_over", "ball_in_hand", "turn_passes"):
        assert agree[point] >= 0.85 * n
    return agree, differ


def test_seeded_shots_agree_but_for_the_documented_readings():
    agree, differ = _assert_cross_check(60)
    assert agree["ball_in_hand_kitchen"] > 0 and differ  # both kinds of point occur


@pytest.mark.slow
def test_four_hundred_seeded_shots():
    agree, differ = _assert_cross_check(400)
    assert agree["winner"] > 0 and agree["groups"] > 0
