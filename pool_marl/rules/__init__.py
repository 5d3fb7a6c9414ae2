"""Rulesets: one module (or package) a game, behind the :class:`Ruleset` protocol.

>>> from pool_marl.rules import get_ruleset
>>> get_ruleset("classroom").max_shots
60
>>> import numpy as np
>>> rules = get_ruleset("standard")
>>> rules.constraints(rules.initial_state(np.random.default_rng(0), {})).ball_in_hand
<BallInHand.KITCHEN: 'kitchen'>
"""

from __future__ import annotations

from pool_marl.rules.classroom import Classroom
from pool_marl.rules.core import Area, EndReason, Foul, Ruleset, ShotConstraints, ShotDetails, ShotOutcome
from pool_marl.rules.standard import Standard

RULESETS: dict[str, type] = {"classroom": Classroom, "standard": Standard}
PROTOCOL: frozenset[str] = frozenset(
    {n for n in vars(Ruleset) if not n.startswith("_")} | set(Ruleset.__annotations__))
"""The names a ruleset has: the :class:`Ruleset` protocol's attributes and methods."""
_CHECKED: set[type] = set()  # types that passed ``isinstance(x, Ruleset)``


def get_ruleset(rules: str | Ruleset = "classroom", **kwargs) -> Ruleset:
    """A ruleset by name (``"classroom"``, ``"standard"``), or ``rules`` itself if
    already one; ``ValueError`` naming what an object lacks of the protocol."""
    if isinstance(rules, str):  # a name: no protocol check (it costs about a judge)
        try:
            return RULESETS[rules](**kwargs)
        except KeyError:
            raise ValueError(f"unknown ruleset {rules!r}; known: {sorted(RULESETS)}") from None
    kind = type(rules)
    if kind in _CHECKED:  # a runtime protocol check costs about a judge: once a type
        return rules
    if isinstance(rules, Ruleset):
        _CHECKED.add(kind)
        return rules
    missing = sorted(n for n in PROTOCOL if not hasattr(rules, n))
    raise ValueError(f"rules: a {kind.__name__} is not a Ruleset (missing {', '.join(missing)}; "
                     "see pool_marl.rules.core.Ruleset)")


__all__ = ["Classroom", "Standard", "Area", "EndReason", "Foul", "Ruleset", "ShotConstraints", "ShotDetails",
           "ShotOutcome", "RULESETS", "get_ruleset"]
