"""Standard 8-ball (WPA World Standardized Rules, as a simulator can play them).

The rules are ``shared/docs/standard-rules.md``; where that page is silent these modules
follow the WPA rules, and ``docs/standard-rules.md`` writes each reading down.

- ``action``: the ``Dict`` action (the five numbers, the cue ball's placement, the
  called pocket) and its parsing.
- ``placement``: ball in hand: the legal area, a placement's problem, the nearest legal
  placement, the grid of spots planners search.
- ``judge``: the legal targets, the judge (its docstring lists the rules in order),
  off-table balls and spotting; ``StandardShot``, the shot's own info keys.
- ``ruleset``: :class:`Standard`, the ruleset built from them.
"""

from pool_marl.rules.standard.ruleset import MAX_SHOTS, Standard

__all__ = ["MAX_SHOTS", "Standard"]
