"""Judge the same simulated shots with our standard rules and pooltool 0.6.0's own 8-ball
ruleset (``pooltool.ruleset.eight_ball``), point by point.

Shots are seeded: breaks from racks (a kitchen placement, a hard stroke at the rack)
and shots from random layouts (open table, a group, or on the 8; a ghost-ball aim at a
legal ball into a pocket, or a uniform random stroke), noise off. pooltool's rules are
call-shot: every shot after the break calls the aimed ball and pocket. Every point
where the two differ is put in a named category (:data:`CATEGORIES`, listed with whose
reading follows the WPA rules in ``docs/standard-rules.md``); an unexplained
difference is reported as such.

    uv run python -m tests.pool_marl.pooltool_check 400    # the table in docs/
"""

from __future__ import annotations

import sys
from collections import Counter

import attrs
import numpy as np

import pooltool as pt
from pooltool.ruleset import eight_ball as ptr
from pooltool.ruleset.datatypes import Player, ShotConstraints, ShotInfo

from pool_marl.geometry import aim_phi, ghost_ball
from pool_marl import Action, get_ruleset
from pool_marl.physics import build_system, read_events
from pool_marl.rewards import EIGHT_LOSSES
from pool_marl.table_state import BALL_IDS, BALL_INDEX, CUE, EIGHT, HEAD_STRING, POCKETS, TABLE, Group, R, TableState

RULES = get_ruleset("standard")
POINTS = ("foul", "game_over", "winner", "ball_in_hand", "ball_in_hand_kitchen", "turn_passes", "groups")
CATEGORIES = {
    "eight_on_break": "the 8 pocketed on the break: pooltool ends the game (breaker wins); we spot it",
    "break_foul_kitchen": "a foul on the break: pooltool gives ball in hand anywhere (no re-rack); we give "
                          "the kitchen (a re-rack after an illegal break)",
    "call_shot": "a legal pot that is not the called ball in the called pocket: pooltool ends the turn; we "
                 "keep the table for any own ball (open table: any ball)",
    "called_ball_decides_group": "both groups drop on the deciding shot: pooltool gives the called ball's "
                                 "group; we give the group of the ball that dropped first",
}
_PT_GROUP = {Group.SOLID: ptr.BallGroup.SOLIDS, Group.STRIPE: ptr.BallGroup.STRIPES, None: ptr.BallGroup.UNDECIDED}


@attrs.frozen
class Case:
    """One shot to judge both ways: the state, the stroke, the called ball and pocket."""

    state: TableState
    action: Action
    ball_call: str | None
    pocket_call: str | None


def _random_layout(rng: np.random.Generator) -> TableState:
    groups = [(None, None), (Group.SOLID, Group.STRIPE), (Group.STRIPE, Group.SOLID)][int(rng.integers(3))]
    ids = [b for b in BALL_IDS[1:] if rng.random() < 0.4]
    if groups[0] is not None and rng.random() < 0.3:  # the shooter on the 8
        ids = [b for b in ids if b not in groups[0].balls]
    if EIGHT not in ids and rng.random() < 0.7:
        ids.append(EIGHT)
    ids = [CUE] + (ids or ["1"])
    layout: dict[str, tuple[float, float]] = {}
    while len(layout) < len(ids):
        p = rng.uniform((R + 0.01, R + 0.01), (TABLE.w - R - 0.01, TABLE.l - R - 0.01))
        if all(np.hypot(*(p - q)) > 2.2 * R for q in layout.values()):
            layout[ids[len(layout)]] = (float(p[0]), float(p[1]))
    return TableState.from_layout(layout, groups=groups)


def cases(n: int, seed: int = 0) -> list[Case]:
    """``n`` seeded shots: one in five a break, the others from random layouts."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        if k % 5 == 0:
            s = RULES.initial_state(rng, {})
            s = RULES.place_cue(s, (float(rng.uniform(0.1, TABLE.w - 0.1)), float(rng.uniform(0.1, HEAD_STRING))),
                                clip=True)
            cue = s.xy[BALL_INDEX[CUE]]
            apex = min(s.balls_on_table()[1:], key=lambda b: np.hypot(*(s.xy[BALL_INDEX[b]] - cue)))
            phi = aim_phi(cue, s.xy[BALL_INDEX[apex]]) + rng.uniform(-3, 3)
            out.append(Case(s, Action(float(rng.uniform(2.0, 8.0)), phi % 360), None, None))
            continue
        s = _random_layout(rng)
        target = str(rng.choice(RULES.legal_targets(s)))
        pocket = str(rng.choice(list(POCKETS)))
        if rng.random() < 0.6:  # a ghost-ball aim at the called ball and pocket
            ghost = ghost_ball(s.xy[BALL_INDEX[target]], np.asarray(POCKETS[pocket]))
            a = Action(float(rng.uniform(1.0, 5.0)), aim_phi(s.xy[BALL_INDEX[CUE]], ghost))
        else:
            a = Action(*(float(v) for v in rng.uniform([0.5, 0, 0, -0.5, -0.5], [8, 360, 60, 0.5, 0.5])))
        out.append(Case(s, attrs.evolve(a, pocket=pocket if RULES.constraints(s).call_required else None), target, pocket))
    return out


def _hittable(state: TableState) -> tuple[str, ...]:
    if state.break_shot or state.groups[state.shooter] is None:
        return ptr.BallGroup.UNDECIDED.balls
    return ptr.BallGroup.EIGHT.balls if RULES.constraints(state).call_required else state.groups[state.shooter].balls


def _ours_group(state: TableState, seat: int) -> ptr.BallGroup:
    return ptr.BallGroup.EIGHT if state.is_cleared(seat) else _PT_GROUP[state.groups[seat]]


def add_pocketed(system: pt.System, state: TableState) -> None:
    """Put ``state``'s pocketed balls into ``system`` as pocketed balls (our Systems leave
    them out; pooltool counts a group's pocketed balls from the System)."""
    for i in np.flatnonzero(state.pocketed):
        ball = pt.Ball.create(BALL_IDS[i], xy=(0.0, 0.0))
        ball.state.s = pt.constants.pocketed
        system.balls[BALL_IDS[i]] = ball


def judge_both(case: Case) -> dict[str, tuple]:
    """Point -> (ours, pooltool's) for one shot (a point that does not apply is left out)."""
    s = case.state
    system = build_system(s, case.action)
    pt.simulate(system, inplace=True)
    ours = RULES.judge(s, read_events(s, case.action, system, 0))
    add_pocketed(system, s)
    brk = s.break_shot
    c = ShotConstraints(ball_in_hand=ptr.BallInHandOptions.NONE, movable=[], cueable=["cue"],
                        hittable=_hittable(s), call_shot=not brk, ball_call=case.ball_call,
                        pocket_call=case.pocket_call)
    legal, reason = ptr.is_legal(system, c, brk)
    turn_over = ptr.is_turn_over(system, c, legal)
    over = ptr.is_game_over(system)
    me, other = Player("me"), Player("other")
    winner = ptr.decide_winner(over, legal, me, other)
    out: dict[str, tuple] = {
        "foul": (bool(ours.fouls) or ours.end in EIGHT_LOSSES, not legal),
        "game_over": (ours.done, over),
    }
    if ours.done and over:
        out["winner"] = (ours.winner == s.shooter, winner is me)
    if not ours.done and not over:
        nxt = ours.next_state
        out["ball_in_hand"] = (nxt.ball_in_hand is not None, not legal)
        if nxt.ball_in_hand is not None and not legal:
            out["ball_in_hand_kitchen"] = (str(nxt.ball_in_hand) == "kitchen", False)
        out["turn_passes"] = (not ours.keeps_turn, turn_over)
        if not turn_over and ours.keeps_turn:
            info = ShotInfo(me, legal, reason, turn_over, over, winner, Counter())
            theirs = ptr.BallGroup.get(ptr.get_next_hittable_balls(system, c, info))
            out["groups"] = (_ours_group(nxt, s.shooter), theirs)
    return out


def category(case: Case, points: dict[str, tuple]) -> str | None:
    """The documented reason two judges differ on ``case``, or None."""
    s = case.state
    pooltool_ended_it = points["game_over"] == (False, True)
    if s.break_shot and pooltool_ended_it:
        return "eight_on_break"
    if s.break_shot and points["foul"][0]:
        return "break_foul_kitchen"
    if "turn_passes" in points and points["turn_passes"] == (False, True) and not points["foul"][0]:
        return "call_shot"
    if "groups" in points and points["groups"][0] != points["groups"][1] and s.groups[s.shooter] is None:
        return "called_ball_decides_group"
    return None


def cross_check(n: int, seed: int = 0) -> tuple[Counter, Counter, list[tuple[int, str, tuple]]]:
    """``(agree, differ, unexplained)``: per point, shots where the judges agree / differ
    (differences by ``point:category``), and the differences no category explains."""
    agree, differ, unexplained = Counter(), Counter(), []
    for k, case in enumerate(cases(n, seed)):
        points = judge_both(case)
        for point, (a, b) in points.items():
            if a == b:
                agree[point] += 1
                continue
            cat = category(case, points)
            differ[f"{point}:{cat}"] += 1
            if cat is None:
                unexplained.append((k, point, (a, b)))
    return agree, differ, unexplained


def markdown(n: int, seed: int = 0) -> str:
    agree, differ, unexplained = cross_check(n, seed)
    lines = [f"{n} shots (seed {seed}): per point, shots judged alike / differently.", "",
             "| point | agree | differ (category: shots) |", "|---|---|---|"]
    for p in POINTS:
        d = ", ".join(f"{k.split(':')[1]}: {v}" for k, v in sorted(differ.items()) if k.startswith(p + ":"))
        lines.append(f"| {p} | {agree[p]} | {d or '-'} |")
    lines += ["", f"unexplained differences: {len(unexplained)}"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(int(sys.argv[1]) if len(sys.argv) > 1 else 400))
