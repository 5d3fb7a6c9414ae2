"""The ruleset contract: every registered ruleset answers what the next shot allows
(``constraints``), where the cue ball may be placed (``placement_problem``,
``nearest_placement``, ``place_cue``, ``placement_grid``) and adds its own shot info,
the same checks for each; and no module outside ``pool_marl/rules`` reaches past the
protocol into one ruleset's own functions."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import attrs
import numpy as np
import pytest

from pool_marl import simulate_and_judge
from pool_marl.rules import PROTOCOL, RULESETS, Ruleset, ShotConstraints, ShotOutcome, get_ruleset
from pool_marl.rules import classroom
from pool_marl.rules.standard import action as std_action
from pool_marl.rules.standard import judge as std_judge
from pool_marl.rules.standard import placement as std_placement
from pool_marl.table_state import CUE, HEAD_STRING, POCKET_IDS, BallInHand, Group, TableState

ROOT = Path(__file__).resolve().parents[2]
LAYOUT = {"cue": (0.5, 0.3), "1": (0.3, 1.5), "9": (0.7, 1.5), "8": (0.5, 1.8)}
SHARED_KEYS = ["shooter", "action", "requested", "first_contact", "pocketed", "own_pocketed", "opponent_pocketed",
               "cushion_balls", "fouls", "keeps_turn", "end", "winner", "shot_count", "n_events", "capped", "error"]
STANDARD_KEYS = ["placed", "placement_moved", "called", "break", "groups", "ball_in_hand", "truncated"]


def states(rules: Ruleset) -> list[TableState]:
    """The rack (two seeds), a position, and the position after a foul (a no-contact
    shot to the side cushion): the states every ruleset starts or goes on from."""
    racks = [rules.initial_state(np.random.default_rng(k), {}) for k in (0, 1)]
    position = rules.initial_state(np.random.default_rng(0), {"layout": LAYOUT})
    foul = simulate_and_judge(position, [0.3, 0.0, 0.0, 0.0, 0.0], rules=rules)
    assert foul.fouls, "the shot meant to foul did not"
    return [*racks, position, foul.next_state]


def check_placement(rules: Ruleset, s: TableState, c: ShotConstraints) -> None:
    grid = rules.placement_grid(s)
    if c.ball_in_hand is None:
        assert grid == [] and rules.placement_problem(s, (0.5, 0.5)) is not None
        for call in (lambda: rules.place_cue(s, (0.5, 0.5), clip=True),
                     lambda: rules.nearest_placement(s, (0.5, 0.5))):
            with pytest.raises(ValueError, match=r"action\['cue'\]"):
                call()
        return
    assert len(grid) > 10
    for xy in grid:
        assert rules.placement_problem(s, xy) is None and c.area.contains(xy)
        assert rules.nearest_placement(s, xy) == xy
        assert rules.place_cue(s, xy, clip=False).position(CUE) == xy
    ball = next(b for b in s.balls_on_table() if b != CUE and c.area.contains(s.position(b))) \
        if any(c.area.contains(s.position(b)) for b in s.balls_on_table() if b != CUE) else None
    outside = [(c.area.x1 + 0.05, c.area.y1 + 0.05), (-1.0, -1.0)] + ([s.position(ball)] if ball else [])
    for xy in outside:  # off the area, or on a ball: refused, or moved to a legal point
        assert rules.placement_problem(s, xy) is not None
        with pytest.raises(ValueError, match=r"action\['cue'\]"):
            rules.place_cue(s, xy, clip=False)
        q = rules.place_cue(s, xy, clip=True).position(CUE)
        assert q == rules.nearest_placement(s, xy) and rules.placement_problem(s, q) is None and c.area.contains(q)


@pytest.mark.parametrize("name", sorted(RULESETS))
def test_every_ruleset_keeps_the_contract(name):
    rules = get_ruleset(name)
    assert isinstance(rules, Ruleset) and isinstance(rules.extended_observation, bool)
    own = {n for n, _ in inspect.getmembers(type(rules)) if not n.startswith("_")}
    assert own <= PROTOCOL, f"{name} has methods no other ruleset has: {sorted(own - PROTOCOL)}"
    for s in states(rules):
        c = rules.constraints(s)
        assert isinstance(c, ShotConstraints)
        assert c.targets == rules.legal_targets(s) and c.is_break == s.break_shot
        assert c.ball_in_hand == s.ball_in_hand and (c.area is None) == (c.ball_in_hand is None)
        assert c.call_required == bool(c.pockets) and set(c.pockets) <= set(POCKET_IDS)
        check_placement(rules, s, c)


@pytest.mark.parametrize("name", sorted(RULESETS))
def test_a_shots_info_is_the_shared_keys_then_the_rulesets(name):
    rules = get_ruleset(name)
    o = simulate_and_judge(rules.initial_state(np.random.default_rng(0), {"layout": LAYOUT}),
                           [0.3, 0.0, 0.0, 0.0, 0.0], rules=rules)
    info = o.to_info()
    assert list(info)[:len(SHARED_KEYS)] == SHARED_KEYS
    extra = list(info)[len(SHARED_KEYS):]
    assert extra == ([] if o.details is None else list(o.details.info(o)))


def test_classroom_constraints_own_group_or_the_eight_no_hand_no_call():
    rules = get_ruleset("classroom")
    s = rules.initial_state(np.random.default_rng(0), {"group": "stripe"})
    assert rules.constraints(s) == ShotConstraints(None, None, Group.STRIPE.balls)
    cleared = rules.initial_state(np.random.default_rng(0), {"layout": {"cue": (0.5, 0.3), "8": (0.5, 1.8),
                                                                         "9": (0.3, 1.0)}})
    assert rules.constraints(cleared) == ShotConstraints(None, None, ("8",))
    o = simulate_and_judge(cleared, [0.3, 0.0, 0.0, 0.0, 0.0], rules=rules)
    assert o.details is None and not set(STANDARD_KEYS) & set(o.to_info())


def test_standard_constraints_break_foul_and_eight():
    rules = get_ruleset("standard")
    s = rules.initial_state(np.random.default_rng(0), {})
    c = rules.constraints(s)
    assert c.is_break and c.ball_in_hand is BallInHand.KITCHEN and c.area.y1 == HEAD_STRING
    assert set(c.targets) == {b for b in s.balls_on_table() if b != CUE} and not c.call_required
    foul = simulate_and_judge(rules.initial_state(np.random.default_rng(0), {"layout": LAYOUT}),
                              [0.3, 0.0, 0.0, 0.0, 0.0], rules=rules)
    c = rules.constraints(foul.next_state)
    assert c.ball_in_hand is BallInHand.ANYWHERE and not c.is_break
    assert c.area.y1 == std_placement.SURFACE[1][1] and c.targets == ("1", "9")
    info = foul.to_info()
    assert list(info)[len(SHARED_KEYS):] == STANDARD_KEYS and info["break"] is False and info["placed"] is None
    assert info["ball_in_hand"] == "anywhere" and info["groups"] == [None, None]
    eight = TableState.from_layout({"cue": (0.5, 0.3), "8": (0.5, 1.8), "9": (0.3, 1.0)},
                                   groups=(Group.SOLID, Group.STRIPE), rules="standard")
    c = rules.constraints(eight)
    assert c.targets == ("8",) and c.call_required and c.pockets == POCKET_IDS
    with pytest.raises(ValueError, match=r"action\['pocket'\]: missing"):
        rules.prepare(eight, [1.0, 90.0, 0, 0, 0], clip=False)


def test_standard_placement_needs_ball_in_hand():
    rules = get_ruleset("standard")
    s = TableState.from_layout(LAYOUT, groups=(None, None), rules="standard")
    assert rules.constraints(s).area is None and rules.placement_grid(s) == []
    assert "ball in hand" in rules.placement_problem(s, (0.5, 0.5))
    with pytest.raises(ValueError, match="ball in hand"):
        rules.nearest_placement(s, (0.5, 0.5))


# -- no one outside the rules calls a ruleset's own functions -------------------------
RULE_MODULES = (classroom, std_action, std_placement, std_judge)
RULESET_ONLY = {n for m in RULE_MODULES for n, v in vars(m).items()
                if not n.startswith("_") and getattr(v, "__module__", None) == m.__name__} - PROTOCOL
"""Public functions and classes of the rulesets' modules the protocol does not have
(``on_eight``, ``spot_point``, ``StandardShot``, ``groups_for``...)."""
RULESET_MODULES = ("pool_marl.rules.standard", "pool_marl.rules.classroom")


def ruleset_only_uses(source: str) -> list[str]:
    """What ``source`` reaches past the protocol for: an attribute named as one of
    :data:`RULESET_ONLY`, or an import from one ruleset's modules (``Classroom`` /
    ``Standard`` themselves come from ``pool_marl.rules``)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Attribute) and node.attr in RULESET_ONLY:
            out.append(f"line {node.lineno}: .{node.attr}")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(RULESET_MODULES):
            out.append(f"line {node.lineno}: from {node.module}")
        elif isinstance(node, ast.Import) and any(a.name.startswith(RULESET_MODULES) for a in node.names):
            out.append(f"line {node.lineno}: import {node.names[0].name}")
    return out


def test_the_check_sees_a_ruleset_only_call():
    assert RULESET_ONLY >= {"on_eight", "spot_point", "StandardShot", "ball_in_hand_area", "groups_for"}
    assert ruleset_only_uses("rules.on_eight(state)") and ruleset_only_uses("o.details.spot_point(s, '8')")
    assert ruleset_only_uses("from pool_marl.rules.standard.placement import ball_in_hand_area")
    assert ruleset_only_uses("from pool_marl.rules.standard import Standard")
    assert ruleset_only_uses("import pool_marl.rules.classroom")
    assert not ruleset_only_uses("from pool_marl.rules import Standard\nrules.place_cue(s, xy, clip=True)")


def test_no_module_outside_the_rules_calls_a_ruleset_only_name():
    found = {}
    for package in ("agents", "pool_marl", "training", "evaluation", "benchmarks"):
        for path in sorted((ROOT / package).rglob("*.py")):
            if (ROOT / "pool_marl" / "rules") in path.parents:
                continue
            uses = ruleset_only_uses(path.read_text())
            if uses:
                found[str(path.relative_to(ROOT))] = uses
    assert not found, f"calls past the Ruleset protocol: {found}"


def test_an_object_short_of_the_protocol_is_refused_by_name():
    @attrs.frozen
    class OldRules:  # a ruleset written before constraints and placement were in the protocol
        name: str = "old"
        max_shots: int = 10

    with pytest.raises(ValueError, match=r"OldRules is not a Ruleset \(missing action_space, constraints"):
        get_ruleset(OldRules())


def test_the_shared_outcome_holds_no_rulesets_keys():
    """Only the shot limit's ``truncated`` is shared (the environment reads it)."""
    assert set(attrs.fields_dict(ShotOutcome)) & {*STANDARD_KEYS, "was_break", "extended"} == {"truncated"}
