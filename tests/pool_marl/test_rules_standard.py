"""One test per standard 8-ball rule (``pool_marl.rules.standard``; noise off).

Physical shots come from layouts that make a rule happen (``y`` is the long axis; a ball
on the line y = l/2 rolled left, phi 180, drops in the side pocket ``lc``). Rules about
what pooltool cannot be steered into exactly (how many balls a break drives to a
cushion, a ball off the table, the order two balls drop in) are judged from
hand-written shot events: the judge is pure, it only reads them.
"""

from __future__ import annotations

import attrs
import numpy as np
import pytest

from pool_marl import Action, EndReason, Foul, ShotEvents, TableState, get_ruleset, simulate
from pool_marl.rules.standard import MAX_SHOTS
from pool_marl.rules.standard.judge import spot_point
from pool_marl.table_state import CUSHION_GAP, FOOT_SPOT, HEAD_STRING, TABLE, BallInHand, Group, R, rack

Y = TABLE.l / 2
RULES = get_ruleset("standard")
OPEN = (None, None)
SOLID_0 = (Group.SOLID, Group.STRIPE)
FAR = {"2": (0.5, 1.6), "10": (0.2, 0.3)}  # bystanders, out of every path below


def state_of(layout, groups=SOLID_0, **kw) -> TableState:
    return TableState.from_layout(layout, groups=groups, **kw)


def play(state, action) -> tuple[TableState, object]:
    """Prepare (raw: nothing clipped or moved), simulate and judge."""
    shot_state, strike = RULES.prepare(state, action, clip=False)
    return shot_state, RULES.judge(shot_state, simulate(shot_state, strike))


def events(state, *, first=None, t_first=0.5, cushions=(), pocketed=(), moved=None, pocket=None):
    """Hand-written events: ``pocketed`` (ball, pocket) drop in that order at t = 1, 2, ...;
    ``moved`` {ball: (x, y)} says where balls stopped."""
    xy, pk = state.xy.copy(), state.pocketed.copy()
    for b, pos in (moved or {}).items():
        xy[int(b) if b != "cue" else 0] = pos
    for b, _ in pocketed:
        i = 0 if b == "cue" else int(b)
        xy[i], pk[i] = 0.0, True
    return ShotEvents(
        action=Action(2.0, 90.0, pocket=pocket),
        first_contact=first,
        cushions=tuple((b, t) for b, t in cushions),
        pocketed=tuple((b, p, 1.0 + k) for k, (b, p) in enumerate(pocketed)),
        final=state.with_balls(xy, pk),
        first_contact_time=None if first is None else t_first,
    )


def break_state() -> TableState:
    return RULES.initial_state(np.random.default_rng(3), {})


# -- the break --------------------------------------------------------------------------
def test_game_starts_with_the_break_open_table_and_cue_in_hand_in_the_kitchen():
    s = break_state()
    assert s.break_shot and s.groups == OPEN and s.ball_in_hand is BallInHand.KITCHEN
    assert s.shooter == 0 and set(RULES.legal_targets(s)) == {str(i) for i in range(1, 16)}


def test_legal_break_by_a_pot_keeps_the_table_open():
    s = break_state()
    o = RULES.judge(s, events(s, first="1", pocketed=[("3", "rt")], cushions=[("3", 0.7)]))
    assert o.fouls == () and o.keeps_turn and o.details.was_break
    n = o.next_state
    assert n.groups == OPEN and n.ball_in_hand is None and not n.break_shot and not n.on_table("3")
    assert o.own_pocketed == ("3",) and o.opponent_pocketed == ()


def test_legal_break_by_four_balls_to_a_cushion_passes_the_turn():
    s = break_state()
    rails = [("1", 0.7), ("9", 0.8), ("4", 0.9), ("12", 1.0), ("cue", 1.1)]
    o = RULES.judge(s, events(s, first="1", cushions=rails))
    assert o.fouls == () and not o.keeps_turn
    assert o.next_state.shooter == 1 and o.next_state.ball_in_hand is None and not o.next_state.break_shot


def test_illegal_break_rerack_and_the_opponent_breaks():
    s = break_state()
    rails = [("1", 0.7), ("9", 0.8), ("4", 0.9), ("cue", 1.0), ("4", 1.2)]  # three object balls
    o = RULES.judge(s, events(s, first="1", cushions=rails, moved={"1": (0.3, 1.7)}))
    assert o.fouls == (Foul.ILLEGAL_BREAK,) and not o.done
    n = o.next_state
    assert n.shooter == 1 and n.break_shot and n.ball_in_hand is BallInHand.KITCHEN and n.groups == OPEN
    assert np.array_equal(n.xy, s.xy) and n.shot_count == 1  # the same rack again


def test_a_real_soft_break_is_illegal():
    s, o = play(break_state(), {"shot": [0.5, 90.0, 0, 0, 0], "cue": (TABLE.w / 2, 0.3)})
    assert o.shot.pocketed == () and o.fouls == (Foul.ILLEGAL_BREAK,)
    assert o.next_state.break_shot and o.next_state.shooter == 1


def test_scratch_on_a_legal_break_ball_in_hand_in_the_kitchen_balls_stay_down():
    s = break_state()
    o = RULES.judge(s, events(s, first="1", pocketed=[("5", "lt"), ("cue", "rb")]))
    assert o.fouls == (Foul.CUE_POCKETED,) and not o.done
    n = o.next_state
    assert n.shooter == 1 and n.ball_in_hand is BallInHand.KITCHEN and n.groups == OPEN
    assert not n.on_table("5") and not n.on_table("cue") and not n.break_shot


def test_eight_on_the_break_is_spotted_and_the_breaker_keeps_the_table():
    s = break_state()
    o = RULES.judge(s, events(s, first="1", pocketed=[("8", "rt")], moved={"1": (0.2, 1.2)}))
    assert not o.done and o.fouls == () and o.keeps_turn
    n = o.next_state
    assert n.on_table("8") and n.position("8")[0] == FOOT_SPOT[0]
    assert n.position("8") == spot_point(n, "8")


def test_eight_on_the_break_with_a_scratch_spotted_opponent_in_the_kitchen():
    s = break_state()
    o = RULES.judge(s, events(s, first="1", pocketed=[("8", "rt"), ("cue", "lb")]))
    assert not o.done and o.fouls == (Foul.CUE_POCKETED,)
    assert o.next_state.on_table("8") and o.next_state.shooter == 1
    assert o.next_state.ball_in_hand is BallInHand.KITCHEN


def test_spotting_goes_behind_the_foot_spot_when_it_is_taken():
    s = state_of({"cue": (0.5, 0.3), "1": FOOT_SPOT})
    x, y = spot_point(s, "8")
    assert x == FOOT_SPOT[0] and 2 * R < y - FOOT_SPOT[1] < 2 * R + 1e-3


# -- open table and groups --------------------------------------------------------------
def test_open_table_eight_first_is_a_foul():
    s = state_of({"cue": (0.6, Y - 0.3), "8": (0.45, Y - 0.3), **FAR}, groups=OPEN)
    _, o = play(s, Action(2.0, 180))
    assert o.shot.first_contact == "8" and Foul.WRONG_FIRST_CONTACT in o.fouls
    assert o.next_state.ball_in_hand is BallInHand.ANYWHERE and o.next_state.groups == OPEN


@pytest.mark.parametrize("ball", ["3", "12"])
def test_open_table_any_solid_or_stripe_first_is_legal(ball):
    s = state_of({"cue": (0.6, Y - 0.3), ball: (0.45, Y - 0.3), "8": (0.5, 1.6)}, groups=OPEN)
    _, o = play(s, Action(2.0, 180))
    assert o.shot.first_contact == ball and o.fouls == () and o.next_state.groups == OPEN
    assert o.next_state.shooter == 1 and o.next_state.ball_in_hand is None


@pytest.mark.parametrize("shooter", [0, 1])
def test_first_legal_pot_decides_the_groups(shooter):
    s = state_of({"cue": (0.7, Y), "12": (0.3, Y), "1": (0.5, 1.6)}, groups=OPEN, shooter=shooter)
    _, o = play(s, Action(2.0, 180))
    assert o.shot.pocketed_ids == ("12",) and o.fouls == ()
    mine, theirs = o.next_state.groups[shooter], o.next_state.groups[1 - shooter]
    assert (mine, theirs) == (Group.STRIPE, Group.SOLID)
    assert o.keeps_turn and o.own_pocketed == ("12",)


def test_both_groups_drop_the_first_ball_decides():
    s = state_of({"cue": (0.5, 0.5), "3": (0.2, 1.0), "11": (0.8, 1.0), **FAR}, groups=OPEN)
    o = RULES.judge(s, events(s, first="3", pocketed=[("11", "rc"), ("3", "lc")]))
    assert o.next_state.groups == (Group.STRIPE, Group.SOLID)
    assert o.own_pocketed == ("11",) and o.opponent_pocketed == ("3",) and o.keeps_turn


def test_a_foul_on_an_open_table_decides_nothing_and_the_ball_stays_down():
    s = state_of({"cue": (0.5, 0.5), "3": (0.2, 1.0), "8": (0.8, 1.0), **FAR}, groups=OPEN)
    o = RULES.judge(s, events(s, first="3", pocketed=[("3", "lc"), ("cue", "rb")]))
    assert o.fouls == (Foul.CUE_POCKETED,) and o.next_state.groups == OPEN
    assert not o.next_state.on_table("3") and o.next_state.ball_in_hand is BallInHand.ANYWHERE


def test_the_break_decides_no_group():
    s = break_state()
    o = RULES.judge(s, events(s, first="1", pocketed=[("3", "rt")]))
    assert o.next_state.groups == OPEN


# -- each shot after the break ----------------------------------------------------------
def test_wrong_first_ball_foul_ball_in_hand_anywhere_pot_stays_down():
    # cue hits the 9 (opponent's) first, the 9 knocks the 1 in: the 1 stays down
    s = state_of({"cue": (0.8, Y), "9": (0.5, Y), "1": (0.2, Y), "2": (0.5, 1.6)})
    _, o = play(s, Action(2.5, 180))
    assert o.shot.first_contact == "9" and o.shot.pocketed_ids == ("1",)
    assert o.fouls == (Foul.WRONG_FIRST_CONTACT,)
    n = o.next_state
    assert not n.on_table("1") and n.shooter == 1 and n.ball_in_hand is BallInHand.ANYWHERE
    assert n.position("9") == o.shot.final.position("9")  # nothing restored


def test_no_contact_is_a_foul():
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 1.6), "9": (0.2, 1.6)})
    _, o = play(s, Action(1.0, 0))
    assert o.fouls == (Foul.NO_CONTACT,) and o.next_state.ball_in_hand is BallInHand.ANYWHERE


def test_no_pocket_and_no_cushion_after_contact_is_a_foul():
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 0.65), "9": (0.2, 1.6)})
    _, o = play(s, Action(0.5, 90))
    assert o.shot.first_contact == "1" and not o.shot.cushions
    assert o.fouls == (Foul.NO_RAIL,) and o.next_state.ball_in_hand is BallInHand.ANYWHERE
    assert o.next_state.position("1") == o.shot.final.position("1")


def test_a_cushion_before_the_contact_does_not_count():
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 0.65), "9": (0.2, 1.6)})
    before = RULES.judge(s, events(s, first="1", t_first=0.5, cushions=[("cue", 0.2)]))
    after = RULES.judge(s, events(s, first="1", t_first=0.5, cushions=[("cue", 0.6)]))
    assert before.fouls == (Foul.NO_RAIL,) and after.fouls == ()


def test_legal_miss_passes_the_turn_without_ball_in_hand():
    s = state_of({"cue": (0.6, Y - 0.3), "1": (0.45, Y - 0.3), "9": (0.5, 1.6)})
    _, o = play(s, Action(2.0, 180))
    assert o.fouls == () and o.next_state.shooter == 1 and o.next_state.ball_in_hand is None


def test_own_pot_keeps_the_table_opponent_pot_alone_passes():
    s = state_of({"cue": (0.7, Y), "1": (0.3, Y), "9": (0.5, 1.6)})
    _, o = play(s, Action(2.0, 180))
    assert o.own_pocketed == ("1",) and o.keeps_turn
    s = state_of({"cue": (0.8, Y), "1": (0.5, Y), "9": (0.2, Y), "2": (0.5, 1.6)})
    _, o = play(s, Action(2.5, 180))
    assert o.opponent_pocketed == ("9",) and o.fouls == () and not o.keeps_turn


def test_object_ball_off_the_table_is_a_foul_and_stays_off():
    """WPA: a jumped object ball is not spotted; it counts as gone from its group."""
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 0.8), "2": (0.3, 1.2), "9": (0.2, 1.6)})
    o = RULES.judge(s, events(s, first="1", cushions=[("1", 0.8)], moved={"1": (0.5, -0.5)}))
    assert o.fouls == (Foul.BALL_OFF_TABLE,) and o.next_state.ball_in_hand is BallInHand.ANYWHERE
    assert not o.next_state.on_table("1") and o.next_state.remaining(Group.SOLID) == ("2",)
    assert o.end is None and o.next_state.shooter == 1


def test_eight_off_the_table_on_the_break_is_spotted():
    s = break_state()
    o = RULES.judge(s, events(s, first="1", cushions=[("1", 0.6), ("2", 0.7), ("3", 0.8), ("4", 0.9)],
                             moved={"8": (-0.2, 1.0)}))
    assert Foul.BALL_OFF_TABLE in o.fouls and o.end is None
    assert o.next_state.position("8") == spot_point(o.next_state, "8")


@pytest.mark.parametrize("xy, off", [
    ((-0.04, Y / 2), True),          # on the left rail, far from a pocket (inside the pockets' bounding box)
    ((0.5, TABLE.l + 0.05), True),   # on the foot rail between the corner pockets
    ((-0.01, 0.06), False),          # in the left-bottom pocket's jaws
    ((-0.02, Y), False),             # in the left side pocket's mouth
    ((0.5, Y), False),               # on the cloth
    ((float("nan"), Y), True),
])
def test_a_ball_resting_on_a_rail_is_off_the_table(xy, off):
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 0.8), "9": (0.2, 1.6)})
    o = RULES.judge(s, events(s, first="1", cushions=[("1", 0.8)], moved={"1": xy}))
    assert (Foul.BALL_OFF_TABLE in o.fouls) is off


def test_cue_ball_off_the_table_is_a_foul_ball_in_hand():
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 0.8), "9": (0.2, 1.6)})
    o = RULES.judge(s, events(s, first="1", cushions=[("1", 0.8)], moved={"cue": (2.0, 0.5)}))
    assert o.fouls == (Foul.BALL_OFF_TABLE,) and not o.next_state.on_table("cue")
    assert o.next_state.ball_in_hand is BallInHand.ANYWHERE


def test_a_void_shot_restores_the_table_and_gives_ball_in_hand():
    s = state_of({"cue": (0.5, 0.5), "1": (0.5, 0.8), "9": (0.2, 1.6)})
    shot = ShotEvents(Action(2.0, 90.0), None, (), (), s, error="RuntimeError: boom")
    o = RULES.judge(s, shot)
    assert o.fouls == (Foul.SIM_ERROR,) and o.next_state.shooter == 1
    assert o.next_state.ball_in_hand is BallInHand.ANYWHERE and np.array_equal(o.next_state.xy, s.xy)


# -- ball in hand -----------------------------------------------------------------------
def test_ball_in_hand_places_the_cue_anywhere_even_after_a_scratch():
    s = state_of({"cue": (0.2, 0.2), "1": (0.3, Y), "9": (0.5, 1.6)}, ball_in_hand="anywhere")
    s = s.with_balls(np.where(np.arange(16)[:, None] == 0, 0.0, s.xy), s.pocketed | (np.arange(16) == 0))  # cue down
    placed, o = play(s, {"shot": [2.0, 180.0, 0, 0, 0], "cue": (0.7, Y)})
    assert placed.position("cue") == (0.7, Y) and o.details.placed == (0.7, Y)
    assert o.own_pocketed == ("1",) and o.keeps_turn and o.next_state.ball_in_hand is None


@pytest.mark.parametrize("xy, why", [
    ((0.01, 0.5), "off the playing surface"),
    ((0.3, Y + 0.01), "touches ball '1'"),
    ((float("nan"), 0.5), "must be finite"),
])
def test_an_illegal_placement_raises_naming_the_field(xy, why):
    s = state_of({"cue": (0.2, 0.2), "1": (0.3, Y), "9": (0.5, 1.6)}, ball_in_hand="anywhere")
    with pytest.raises(ValueError, match=r"action\['cue'\].*" + why):
        RULES.prepare(s, {"shot": [2.0, 180.0, 0, 0, 0], "cue": xy}, clip=False)


def test_the_kitchen_applies_after_a_break_foul():
    s = break_state()
    with pytest.raises(ValueError, match="outside the kitchen"):
        RULES.prepare(s, {"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, HEAD_STRING + 0.01)}, clip=False)
    placed, _ = RULES.prepare(s, {"shot": [8.0, 90.0, 0, 0, 0], "cue": (0.5, HEAD_STRING + 0.01)}, clip=True)
    assert placed.position("cue") == (0.5, HEAD_STRING)


def test_the_nearest_legal_placement():
    s = state_of({"cue": (0.2, 0.2), "1": (0.3, Y), "9": (0.5, 1.6)}, ball_in_hand="anywhere")
    x, y = RULES.nearest_placement(s, (0.3, Y + 0.01))  # pushed straight out from the 1
    assert x == pytest.approx(0.3) and y == pytest.approx(Y + 2 * R, abs=1e-5)
    assert RULES.placement_problem(s, (x, y)) is None
    x, y = RULES.nearest_placement(s, (-1.0, Y))  # off the table: next to the rail
    assert (x, y) == (R + CUSHION_GAP, Y)
    # wedged between two balls and the rail: a vertex of the legal area
    s = state_of({"cue": (0.2, 0.2), "1": (R + 0.01, 1.0), "3": (R + 0.01, 1.0 + 2.2 * R)},
                 ball_in_hand="anywhere")
    q = RULES.nearest_placement(s, (R, 1.0 + 1.1 * R))
    assert q[0] > R + CUSHION_GAP  # pushed off the rail by the two balls
    assert RULES.placement_problem(s, q) is None
    for _ in range(200):  # no legal point nearer than the one found
        p = np.array(q) + np.random.default_rng(_).normal(0, 0.003, 2)
        if RULES.placement_problem(s, tuple(p)) is None:
            assert np.hypot(*(p - (R, 1.0 + 1.1 * R))) >= np.hypot(*(np.array(q) - (R, 1.0 + 1.1 * R))) - 1e-9


def test_a_ball_placed_touching_a_cushion_passes_through_it():
    # pooltool 0.6: why a placement keeps CUSHION_GAP from the cushions
    for x, escapes in ((R, True), (R + CUSHION_GAP, False)):
        s = state_of({"cue": (x, 1.2), "1": (0.5, 1.6)}, validate=False)
        cue_x = simulate(s, Action(2.0, 180.0)).final.position("cue")[0]
        assert (cue_x < 0) is escapes
    with pytest.raises(ValueError, match="touches a cushion"):
        state_of({"cue": (x, 1.2), "1": (0.5, 1.6)} | {"1": (0.5, TABLE.l - R)})
    with pytest.raises(ValueError, match="from every cushion"):
        RULES.prepare(state_of({"cue": (0.5, 0.5), "1": (0.5, 1.6)}, ball_in_hand="anywhere"),
                      {"shot": [2.0, 180.0, 0, 0, 0], "cue": (R, 1.2)}, clip=False)


def test_a_masse_can_drive_the_cue_ball_through_a_cushion():
    # pooltool 0.6 (stock and ours alike): a near-vertical masse pins the cue ball
    # against the top cushion, and after it kisses the 14 beside it, it passes through.
    # Found by the 1,000 random games (game 146); the judge makes it a foul, not a hole.
    s = state_of({"cue": (0.2982874560066232, 1.9516250000000002), "14": (0.3550040968237581, 1.9445922583283541),
                  "8": (0.5, 0.5)}, groups=(Group.STRIPE, Group.SOLID))
    strike = Action(5.157392201020894, 144.7332196303356, 89.5964440812716, -0.2712454250209766, 0.1450222230106522)
    shot = simulate(s, strike)
    assert shot.final.position("cue")[1] > TABLE.l  # beyond the top cushion
    o = RULES.judge(s, shot)
    assert o.fouls == (Foul.BALL_OFF_TABLE,) and not o.next_state.on_table("cue")
    assert o.next_state.ball_in_hand is BallInHand.ANYWHERE and o.next_state.shooter == 1


def test_placement_grid_spots_are_all_legal():
    s = break_state()
    spots = RULES.placement_grid(s)
    assert len(spots) > 10 and all(RULES.placement_problem(s, p) is None for p in spots)
    assert all(p[1] <= HEAD_STRING for p in spots)


# -- the 8 ------------------------------------------------------------------------------
EIGHT_SHOT = {"cue": (0.7, Y), "8": (0.3, Y), "9": (0.2, 0.3)}  # solids cleared: seat 0 on the 8


def test_the_called_eight_wins():
    s = state_of(EIGHT_SHOT)
    assert RULES.constraints(s).call_required and RULES.legal_targets(s) == ("8",)
    _, o = play(s, {"shot": [2.0, 180.0, 0, 0, 0], "pocket": "lc"})
    assert o.end is EndReason.EIGHT_LEGAL and o.winner == 0 and o.to_info()["called"] == "lc"


def test_the_eight_in_another_pocket_loses():
    _, o = play(state_of(EIGHT_SHOT), {"shot": [2.0, 180.0, 0, 0, 0], "pocket": 0})  # lb called
    assert o.shot.pocketed[0][1] == "lc" and o.end is EndReason.EIGHT_WRONG_POCKET and o.winner == 1


def test_the_eight_early_loses():
    s = state_of({**EIGHT_SHOT, "1": (0.5, 1.6)})
    _, o = play(s, {"shot": [2.0, 180.0, 0, 0, 0], "pocket": "lc"})
    assert not o.was_on_eight and o.end is EndReason.EIGHT_EARLY and o.winner == 1


def test_the_eight_with_the_last_group_ball_loses():
    s = state_of({"cue": (0.8, Y), "1": (0.5, Y), "8": (0.2, Y), "9": (0.5, 1.6)})
    o = RULES.judge(s, events(s, first="1", pocketed=[("1", "lc"), ("8", "lc")], pocket="lc"))
    assert o.end is EndReason.EIGHT_EARLY and o.winner == 1


def test_the_eight_on_an_open_table_loses():
    s = state_of({"cue": (0.7, Y), "8": (0.3, Y), "9": (0.2, 0.3), "1": (0.5, 1.6)}, groups=OPEN)
    _, o = play(s, Action(2.0, 180))
    assert o.end is EndReason.EIGHT_EARLY and o.winner == 1


def test_the_eight_with_a_scratch_loses():
    s = state_of({"cue": (0.3, Y), "8": (0.15, Y), "9": (0.2, 0.3)})
    _, o = play(s, {"shot": [3.0, 180.0, 0, 0, 0.5], "pocket": "lc"})
    assert set(o.shot.pocketed_ids) == {"8", "cue"}
    assert o.end is EndReason.CUE_AND_EIGHT and o.winner == 1


def test_the_eight_with_another_foul_loses():
    s = state_of({"cue": (0.8, Y), "9": (0.5, Y), "8": (0.2, Y), "2": (0.5, 1.6)})  # seat 0 solids: 2 left
    o = RULES.judge(s, events(s, first="9", pocketed=[("8", "lc")], pocket="lc"))
    assert o.end is EndReason.EIGHT_EARLY  # not on the 8 yet
    s = state_of({"cue": (0.8, Y), "9": (0.5, Y), "8": (0.2, Y)})  # on the 8, hits the 9 first
    o = RULES.judge(s, events(s, first="9", pocketed=[("8", "lc")], pocket="lc"))
    assert o.fouls == (Foul.WRONG_FIRST_CONTACT,) and o.end is EndReason.EIGHT_FOUL and o.winner == 1


def test_the_eight_off_the_table_loses():
    s = state_of(EIGHT_SHOT)
    o = RULES.judge(s, events(s, first="8", cushions=[("8", 0.6)], moved={"8": (-1.0, Y)}, pocket="lc"))
    assert o.end is EndReason.EIGHT_OFF_TABLE and o.winner == 1


def test_shooting_the_eight_requires_a_call():
    with pytest.raises(ValueError, match=r"action\['pocket'\]: missing"):
        RULES.prepare(state_of(EIGHT_SHOT), {"shot": [2.0, 180.0, 0, 0, 0]}, clip=True)


def test_the_call_is_read_only_on_the_eight():
    s = state_of({**EIGHT_SHOT, "1": (0.5, 1.6)})
    _, strike = RULES.prepare(s, {"shot": [2.0, 180.0, 0, 0, 0], "pocket": "rt"}, clip=False)
    assert strike.pocket is None


# -- the shot limit ---------------------------------------------------------------------
def test_the_shot_limit_is_a_truncation_without_a_winner():
    s = state_of({"cue": (0.6, Y - 0.3), "1": (0.45, Y - 0.3), "9": (0.5, 1.6)}, shot_count=MAX_SHOTS - 1)
    _, o = play(s, Action(2.0, 180))
    assert o.end is EndReason.SHOT_LIMIT and o.truncated and o.winner is None and not o.draw
    assert o.to_info()["truncated"] is True


# -- bad input --------------------------------------------------------------------------
@pytest.mark.parametrize("action, field", [
    ({"shot": [2.0, 180.0, 0, 0]}, r"action\['shot'\]"),
    ({"shot": [float("nan"), 180.0, 0, 0, 0]}, r"action\['shot'\]\.V0"),
    ({"cue": (0.5, 0.5)}, r"action\['shot'\]: missing"),
    ({"shot": [2.0, 180.0, 0, 0, 0], "cue": "here"}, r"action\['cue'\]"),
    ({"shot": [2.0, 180.0, 0, 0, 0], "cue": (0.5,)}, r"action\['cue'\]"),
    ({"shot": [2.0, 180.0, 0, 0, 0], "pocket": "zz"}, r"action\['pocket'\]: unknown pocket"),
    ({"shot": [2.0, 180.0, 0, 0, 0], "pocket": 6}, r"action\['pocket'\]"),
    ({"shot": [2.0, 180.0, 0, 0, 0], "pocket": True}, r"action\['pocket'\]"),
    ({"shot": [2.0, 180.0, 0, 0, 0], "spin": 1}, r"unknown keys \['spin'\]"),
    ("shoot", r"action"),
])
def test_bad_input_names_the_field(action, field):
    s = state_of({"cue": (0.6, Y - 0.3), "1": (0.45, Y - 0.3), "9": (0.5, 1.6)})
    with pytest.raises(ValueError, match=field):
        RULES.prepare(s, action, clip=True)


def test_missing_placement_under_ball_in_hand_raises():
    with pytest.raises(ValueError, match=r"action\['cue'\]: missing"):
        RULES.prepare(break_state(), {"shot": [8.0, 90.0, 0, 0, 0]}, clip=True)


def test_five_numbers_are_accepted_when_nothing_else_is_needed():
    s = state_of({"cue": (0.6, Y - 0.3), "1": (0.45, Y - 0.3), "9": (0.5, 1.6)})
    _, strike = RULES.prepare(s, [2.0, 180.0, 0, 0, 0], clip=False)
    assert strike == Action(2.0, 180.0)


def test_the_rack_is_the_classroom_rack_with_an_open_table():
    a = RULES.initial_state(np.random.default_rng(5), {"group": "stripe"})
    b = rack(np.random.default_rng(5))
    assert np.array_equal(a.xy, b.xy) and a.groups == OPEN


# -- the kitchen ------------------------------------------------------------------------
def kitchen_state(layout):
    s = state_of({"cue": (0.9, 0.05), **layout}, ball_in_hand="kitchen")
    return s


def test_a_ball_in_the_kitchen_hit_first_from_the_kitchen_is_a_foul():
    """WPA: with ball in hand in the kitchen the cue ball must cross the head string
    before it touches a ball behind it."""
    s = kitchen_state({"1": (0.5, 0.45), "9": (0.2, 1.6)})
    _, o = play(s, {"shot": [2.0, 90.0, 0, 0, 0], "cue": (0.5, 0.2)})
    assert o.shot.first_contact == "1" and Foul.KITCHEN_CONTACT in o.fouls
    assert o.next_state.shooter == 1 and o.next_state.ball_in_hand is BallInHand.ANYWHERE


def test_a_ball_in_the_kitchen_hit_after_crossing_the_head_string_is_legal():
    s = kitchen_state({"1": (0.3, 0.15), "9": (0.7, 1.6)})
    _, o = play(s, {"shot": [4.0, 90.0, 0, 0, 0], "cue": (0.3, 0.45)})  # up to the foot rail and back
    assert o.shot.first_contact == "1" and any(y > HEAD_STRING for _, y in o.shot.cue_path)
    assert Foul.KITCHEN_CONTACT not in o.fouls


def test_a_ball_past_the_head_string_may_be_hit_from_the_kitchen():
    s = kitchen_state({"1": (0.5, HEAD_STRING + 0.05), "9": (0.2, 1.6)})
    _, o = play(s, {"shot": [2.0, 90.0, 0, 0, 0], "cue": (0.5, 0.2)})
    assert o.shot.first_contact == "1" and Foul.KITCHEN_CONTACT not in o.fouls


def test_the_kitchen_rule_reads_the_cue_balls_path():
    s = kitchen_state({"1": (0.5, 0.45), "9": (0.2, 1.6)})
    s = RULES.place_cue(s, (0.5, 0.2), clip=False)
    straight = attrs.evolve(events(s, first="1", cushions=[("1", 0.8)]), cue_path=((0.5, 0.2), (0.5, 0.39)))
    around = attrs.evolve(straight, cue_path=((0.5, 0.2), (0.5, TABLE.l - R), (0.5, 0.51)))
    assert Foul.KITCHEN_CONTACT in RULES.judge(s, straight).fouls
    assert Foul.KITCHEN_CONTACT not in RULES.judge(s, around).fouls
