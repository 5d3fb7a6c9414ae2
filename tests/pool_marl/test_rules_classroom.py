"""One test per numbered classroom rule, each from a layout that makes it happen
deterministically (noise off). ``y`` is the long axis; pocket ``lc`` is the left side
pocket at (-0.07, l/2), so a ball on the line y = l/2 rolled left (phi 180) drops there."""

from __future__ import annotations

import numpy as np
import pytest

from pool_marl import Action, EndReason, Foul, TableState, eight_ball_v0, get_ruleset, simulate
from pool_marl.table_state import TABLE, Group

Y = TABLE.l / 2
FAR = {"2": (0.5, 1.6), "10": (0.2, 0.3)}  # bystanders, out of every path below
RULES = get_ruleset("classroom")


def judge(layout, action, **state_kw):
    state = TableState.from_layout(layout, **state_kw)
    return state, RULES.judge(state, simulate(state, action))


def test_rule1_cue_and_eight_loses():
    state, o = judge({"cue": (0.3, Y), "8": (0.15, Y), **FAR}, Action(3.0, 180, 0, 0, 0.5))
    assert set(o.shot.pocketed_ids) == {"8", "cue"}
    assert o.end is EndReason.CUE_AND_EIGHT and o.winner == 1


def test_rule2_scratch_is_foul_table_restored_turn_passes():
    state, o = judge({"cue": (0.2, Y), **FAR}, Action(2.0, 180))
    assert o.shot.pocketed_ids == ("cue",)
    assert o.foul is Foul.CUE_POCKETED and not o.done
    assert o.next_state.shooter == 1 and o.next_state.shot_count == 1
    assert np.array_equal(o.next_state.xy, state.xy)
    assert np.array_equal(o.next_state.pocketed, state.pocketed)


def test_rule2_scratch_restores_pocketed_own_ball():
    # follow shot: 1 drops, the cue follows it in -> foul, the 1 comes back
    state, o = judge({"cue": (0.3, Y), "1": (0.15, Y), **FAR}, Action(3.0, 180, 0, 0, 0.5))
    assert set(o.shot.pocketed_ids) == {"1", "cue"}
    assert Foul.CUE_POCKETED in o.fouls
    assert o.next_state.on_table("1") and o.next_state.position("1") == state.position("1")
    assert o.next_state.shooter == 1


def test_rule3_eight_early_loses_even_with_contact_foul():
    _, o = judge({"cue": (0.7, Y), "8": (0.3, Y), "1": (0.5, 1.6), "9": (0.2, 0.3)}, Action(2.0, 180))
    assert o.shot.pocketed_ids == ("8",)
    assert o.end is EndReason.EIGHT_EARLY and o.winner == 1
    assert Foul.WRONG_FIRST_CONTACT in o.fouls  # judged, but rule 3 decides first


def test_rule3_eight_after_clearing_wins():
    _, o = judge({"cue": (0.7, Y), "8": (0.3, Y), "9": (0.2, 0.3)}, Action(2.0, 180))
    assert o.was_on_eight and o.end is EndReason.EIGHT_LEGAL and o.winner == 0
    assert o.fouls == ()


def test_rule3_eight_for_seat1_when_stripes_cleared():
    _, o = judge({"cue": (0.7, Y), "8": (0.3, Y), "1": (0.5, 1.6)}, Action(2.0, 180), shooter=1)
    assert o.end is EndReason.EIGHT_LEGAL and o.winner == 1


def test_rule4_no_contact_is_foul():
    state, o = judge({"cue": (0.5, 0.5), "1": (0.5, 1.6)}, Action(1.0, 0))
    assert o.shot.first_contact is None and o.fouls == (Foul.NO_CONTACT,)
    assert o.next_state.shooter == 1 and o.next_state.xy.tobytes() == state.xy.tobytes()


def test_rule5_wrong_first_ball_is_foul_and_restores_pot():
    # cue hits the 9 (opponent's) first, the 9 knocks the 1 in: foul, the 1 comes back
    state, o = judge({"cue": (0.8, Y), "9": (0.5, Y), "1": (0.2, Y), "2": (0.5, 1.6)}, Action(2.5, 180))
    assert o.shot.first_contact == "9" and o.shot.pocketed_ids == ("1",)
    assert o.fouls == (Foul.WRONG_FIRST_CONTACT,)
    assert o.next_state.on_table("1") and o.next_state.shooter == 1
    assert o.next_state == state.__class__(state.xy, state.pocketed, 1, state.groups, 1)


def test_rule5_on_the_eight_anything_but_eight_is_wrong():
    _, o = judge({"cue": (0.6, Y - 0.3), "9": (0.45, Y - 0.3), "8": (0.5, 1.6)}, Action(2.0, 180))
    assert o.was_on_eight and o.fouls == (Foul.WRONG_FIRST_CONTACT,)


def test_rule6_no_pocket_no_rail_is_foul():
    state, o = judge({"cue": (0.5, 0.5), "1": (0.5, 0.65), "9": (0.2, 1.6)}, Action(0.5, 90))
    assert o.shot.first_contact == "1" and not o.shot.cushions
    assert o.fouls == (Foul.NO_RAIL,)
    assert o.shot.final.position("1") != state.position("1")  # it moved ...
    assert o.next_state.position("1") == state.position("1")  # ... and is put back


def test_rule7_legal_miss_balls_stay_turn_passes():
    state, o = judge({"cue": (0.6, Y - 0.3), "1": (0.45, Y - 0.3), "9": (0.5, 1.6)}, Action(2.0, 180))
    assert o.fouls == () and o.shot.pocketed == () and o.shot.touched_cushion("1")
    assert o.next_state.shooter == 1 and not o.done
    assert o.next_state.position("1") == o.shot.final.position("1") != state.position("1")


def test_rule8_own_pot_keeps_the_table():
    _, o = judge({"cue": (0.7, Y), "1": (0.3, Y), "9": (0.5, 1.6)}, Action(2.0, 180))
    assert o.own_pocketed == ("1",) and o.fouls == ()
    assert o.keeps_turn and o.next_state.shooter == 0
    assert not o.next_state.on_table("1")


def test_rule8_opponent_only_pot_passes_and_stays_down():
    # cue -> 1 (own, legal first contact) -> 9 (opponent) into lc, Newton's cradle
    _, o = judge({"cue": (0.8, Y), "1": (0.5, Y), "9": (0.2, Y), "2": (0.5, 1.6)}, Action(2.5, 180))
    assert o.shot.first_contact == "1" and o.opponent_pocketed == ("9",) and o.own_pocketed == ()
    assert o.fouls == () and not o.keeps_turn and o.next_state.shooter == 1
    assert not o.next_state.on_table("9")


@pytest.mark.parametrize(
    "layout, winner",
    [
        ({}, 0),  # seat 0 (solids) has the 2 left, seat 1 (stripes) the 9 and 10
        ({"1": (0.3, 0.4), "3": (0.3, 0.5)}, 1),  # 3 vs 2
        ({"1": (0.3, 0.4)}, None),  # 2 vs 2: draw
    ],
    ids=["win", "loss", "draw"],
)
def test_shot_limit_after_sixtieth_shot(layout, winner):
    # shot 60 is a legal miss by seat 0 with stripes 9 and 10 on the table
    base = {"cue": (0.6, Y - 0.3), "2": (0.45, Y - 0.3), "9": (0.8, 1.6), "10": (0.8, 1.8), "8": (0.1, 1.8)}
    state, o = judge({**base, **layout}, Action(2.0, 180), shot_count=59)
    assert o.fouls == () and o.next_state.shot_count == 60
    assert o.end is EndReason.SHOT_LIMIT and o.winner == winner and o.draw == (winner is None)


def test_shot_limit_counts_fouls_and_is_not_reached_before_sixty():
    _, o = judge({"cue": (0.5, 0.5), "1": (0.5, 1.6), "9": (0.2, 1.6)}, Action(1.0, 0), shot_count=58)
    assert o.fouls == (Foul.NO_CONTACT,) and o.next_state.shot_count == 59 and not o.done
    _, o = judge({"cue": (0.5, 0.5), "1": (0.5, 1.6), "9": (0.2, 1.6)}, Action(1.0, 0), shot_count=59)
    assert o.end is EndReason.SHOT_LIMIT and o.draw


def test_sim_error_is_a_void_shot():
    state = TableState.from_layout({"cue": (0.5, 0.5), "1": (0.5, 1.0)})
    from pool_marl.physics import ShotEvents

    shot = ShotEvents(Action(1.0, 90), None, (), (), state, error="RuntimeError: boom")
    o = RULES.judge(state, shot)
    assert o.fouls == (Foul.SIM_ERROR,) and o.next_state.shooter == 1 and not o.done


def test_legal_targets():
    s = TableState.from_layout({"cue": (0.5, 0.5), "1": (0.5, 1.0), "9": (0.3, 1.0), "8": (0.7, 1.0)})
    assert RULES.legal_targets(s) == ("1",)
    assert RULES.legal_targets(TableState.from_layout(s.to_layout(), shooter=1)) == ("9",)
    s2 = TableState.from_layout({"cue": (0.5, 0.5), "9": (0.3, 1.0), "8": (0.7, 1.0)})
    assert RULES.legal_targets(s2) == ("8",)
    s3 = TableState.from_layout(s2.to_layout(), groups=(Group.STRIPE, Group.SOLID))
    assert RULES.legal_targets(s3) == ("9",)


# --- the same rules through the environment: turns, rewards, infos -------------------


def play(layout, action, group="solid"):
    env = eight_ball_v0.env(noise=False)
    env.reset(seed=0, options={"group": group, "layout": layout})
    env.step(action)
    return env


def test_env_own_pot_same_agent_again():
    env = play({"cue": (0.7, Y), "1": (0.3, Y), "9": (0.5, 1.6)}, Action(2.0, 180))
    assert env.agent_selection == "player_0"
    info = env.infos["player_1"]["shot"]
    assert info["pocketed"] == [["1", "lc"]] and info["keeps_turn"] and info["fouls"] == []


def test_env_foul_passes_turn_and_reports():
    env = play({"cue": (0.2, Y), **FAR}, Action(2.0, 180))
    assert env.agent_selection == "player_1"
    assert env.infos["player_1"]["shot"]["fouls"] == ["cue_pocketed", "no_contact"]


def test_env_terminal_rewards_and_group_option():
    # player_0 owns stripes here; solids absent -> player_1 (solids) would be on the 8,
    # but player_0 still has the 9: potting the 8 loses.
    env = play({"cue": (0.7, Y), "8": (0.3, Y), "9": (0.5, 1.6)}, Action(2.0, 180), group="stripe")
    assert all(env.terminations.values())
    assert env.rewards == {"player_0": -1.0, "player_1": 1.0}
    assert env.infos["player_0"]["shot"]["end"] == "eight_early"
