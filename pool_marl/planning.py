"""The simulate-and-judge path for planners: one call, the same judge as the game."""

from __future__ import annotations

import numpy as np

from pool_marl.action import Action
from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS, simulate
from pool_marl.rules import Ruleset, ShotOutcome, get_ruleset
from pool_marl.table_state import TableState


def simulate_and_judge(
    state: TableState,
    action: Action | np.ndarray | tuple,
    *,
    rules: str | Ruleset = "classroom",
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    max_events: int = MAX_EVENTS,
) -> ShotOutcome:
    """Simulate ``action`` from ``state`` (optionally with noise) and judge it.

    The action is clipped to the ruleset's bounds first, as the environment's ``env()``
    does. Never mutates ``state``.
    """
    ruleset = get_ruleset(rules)
    state, strike = ruleset.prepare(state, action, clip=True)
    return ruleset.judge(state, simulate(state, strike, rng, noise, max_events=max_events))
