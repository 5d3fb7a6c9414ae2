"""Rulesets: one module a game, behind the :class:`Ruleset` protocol.

>>> from pool_marl.rules import get_ruleset
>>> get_ruleset("classroom").max_shots
60
"""

from __future__ import annotations

from pool_marl.rules.classroom import Classroom
from pool_marl.rules.core import Area, EndReason, Foul, Ruleset, ShotConstraints, ShotDetails, ShotOutcome
from pool_marl.rules.standard import Standard

RULESETS: dict[str, type] = {"classroom": Classroom, "standard": Standard}
_CHECKED: set[type] = set()  # types that passed ``isinstance(x, Ruleset)``


def get_ruleset(rules: str | Ruleset = "classroom", **kwargs) -> Ruleset:
    """A ruleset by name (``"classroom"``, ``"standard"``), or ``rules`` itself if
    already one."""
    kind = type(rules)
    if kind in _CHECKED:  # a runtime protocol check costs about a judge: once a type
        return rules
    if isinstance(rules, Ruleset):
        _CHECKED.add(kind)
        return rules
    try:
        return RULESETS[rules](**kwargs)
    except KeyError:
        raise ValueError(f"unknown ruleset {rules!r}; known: {sorted(RULESETS)}") from None


__all__ = ["Classroom", "Standard", "Area", "EndReason", "Foul", "Ruleset", "ShotConstraints", "ShotDetails",
           "ShotOutcome", "RULESETS", "get_ruleset"]
