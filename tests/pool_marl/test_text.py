"""Text descriptions ask the ruleset; seat names are defined once."""

from __future__ import annotations

import ast
from pathlib import Path

import attrs

from pool_marl import TableState, get_ruleset, simulate_and_judge
from pool_marl.text import describe_shot, describe_table

ROOT = Path(__file__).resolve().parents[2]
LAYOUT = {"cue": (0.5, 0.6), "1": (0.25, 1.5), "9": (0.75, 1.5), "8": (0.5, 1.75)}


@attrs.frozen
class OnlyNine:
    """The classroom rules, except that the 9 is the only legal target."""

    base: object = attrs.field(factory=lambda: get_ruleset("classroom"))

    def __getattr__(self, name):
        return getattr(self.base, name)

    def legal_targets(self, state):
        return ("9",)


def test_describe_table_asks_the_ruleset_for_targets():
    state = TableState.from_layout(LAYOUT)
    text = describe_table(state)
    assert "player_0 (solid): 1 left, targets 1" in text and "player_1 (stripe): 1 left, targets 9" in text
    assert "player_0 (solid): 1 left, targets 9" in describe_table(state, rules=OnlyNine())
    cleared = TableState.from_layout({k: v for k, v in LAYOUT.items() if k != "1"})
    assert "player_0 (solid): 0 left, targets 8" in describe_table(cleared)


def test_seat_names_are_defined_once():
    """Only ``pool_marl.table_state.SEATS`` spells out the two seat names in code."""
    found = []
    for path in sorted(ROOT.glob("*/**/*.py")):
        if path.relative_to(ROOT).parts[0] not in ("pool_marl", "agents", "evaluation", "training"):
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.Tuple, ast.List)) and [getattr(e, "value", None) for e in node.elts] == [
                    "player_0", "player_1"]:
                found.append(str(path.relative_to(ROOT)))
    assert found == ["pool_marl/table_state.py"]


def test_describe_shot_names_the_placement_the_ruleset_reports():
    rules = get_ruleset("standard")
    s = rules.initial_state(None, {"layout": LAYOUT, "ball_in_hand": "anywhere"})
    o = simulate_and_judge(s, {"shot": [0.3, 0.0, 0.0, 0.0, 0.0], "cue": (0.4, 0.5)}, rules=rules)
    assert "cue placed (0.400,0.500)" in describe_shot(o)
    classroom = get_ruleset("classroom")
    o = simulate_and_judge(classroom.initial_state(None, {"layout": LAYOUT}), [0.3, 0.0, 0.0, 0.0, 0.0], rules=classroom)
    assert "placed" not in describe_shot(o)
