"""The one shot path: prepare -> simulate -> judge.

The environment's ``step`` and every planner's look-ahead (:func:`simulate_and_judge`)
play a shot through :func:`play_shot`, so a shot means the same everywhere.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pooltool as pt

from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS, simulate, simulate_system
from pool_marl.rules import Ruleset, ShotOutcome, get_ruleset
from pool_marl.table_state import TableState


def play_shot(
    state: TableState,
    action: Any,
    *,
    rules: str | Ruleset | None = None,
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    max_events: int = MAX_EVENTS,
    clip: bool = True,
    keep_system: bool = False,
    engine: str | None = None,
) -> tuple[ShotOutcome, pt.System | None]:
    """Play ``action`` from ``state``: the ruleset validates it (``prepare``; out-of-range
    values raise ``ValueError`` unless ``clip``), physics simulates it with noise drawn
    from ``rng``, the ruleset judges it. Never mutates ``state``.

    ``rules`` (a name or a :class:`Ruleset`) judges the shot; without it, the ruleset
    the state names (``state.rules``: a ruleset's ``initial_state`` and
    ``decode_observation`` set it). ``engine``: the physics engine
    (``physics.ENGINES``; default ``physics.ENGINE``), the same result on each. A state of one game is never judged by another's
    rules: naming neither, or a ruleset other than the state's, raises ``ValueError``.

    Returns:
        The judged outcome and, with ``keep_system``, the simulated pooltool ``System``
        with the balls' histories (for drawing the shot; else None, which is cheaper).
    """
    ruleset = rules_for(state, rules)
    state, strike = ruleset.prepare(state, action, clip=clip)
    if keep_system:
        shot, system = simulate_system(state, strike, rng, noise, max_events=max_events, engine=engine)
    else:
        shot, system = simulate(state, strike, rng, noise, max_events=max_events, engine=engine), None
    return ruleset.judge(state, shot), system


def rules_for(state: TableState, rules: str | Ruleset | None) -> Ruleset:
    """The ruleset that judges a shot from ``state`` (see :func:`play_shot`)."""
    if rules is None:
        if state.rules is None:
            raise ValueError("rules: this state does not say which rules it is played under (it was not made by a "
                             "ruleset or decode_observation); pass rules='classroom' or rules='standard'")
        return get_ruleset(state.rules)
    ruleset = get_ruleset(rules)
    if state.rules is not None and ruleset.name != state.rules:
        raise ValueError(f"rules: this state is a {state.rules!r} game, not {ruleset.name!r}")
    return ruleset


def simulate_and_judge(
    state: TableState,
    action: Any,
    *,
    rules: str | Ruleset | None = None,
    rng: np.random.Generator | None = None,
    noise: NoiseModel | bool | float | dict | None = None,
    max_events: int = MAX_EVENTS,
    engine: str | None = None,
) -> ShotOutcome:
    """Simulate ``action`` from ``state`` (optionally with noise) and judge it: the
    planners' call, :func:`play_shot` with the action clipped as ``env()`` does (the
    rules: ``rules``, else the state's own)."""
    return play_shot(state, action, rules=rules, rng=rng, noise=noise, max_events=max_events, engine=engine)[0]
