"""Gymnasium environments whose opponent is a named player (the entry points of
``pool_marl/EightBall-v0`` and ``pool_marl/EightBall3-v0``).

>>> import gymnasium, pool_marl
>>> env = gymnasium.make("pool_marl/EightBall-v0", opponent="basic_pro", opponent_seed=1)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

from agents.registry import make
from pool_marl.curriculum import RandomLayout
from pool_marl.wrappers.single_agent import SingleAgentEnv


def eight_ball_env(opponent: Any = "random", *, opponent_seed: int | None = None, balls: int | None = None,
                   **kwargs: Any) -> SingleAgentEnv:
    """A :class:`pool_marl.wrappers.SingleAgentEnv` against ``opponent``: a registry name
    or ``module:Class`` path (built with ``opponent_seed``), a player object or a
    callable. ``balls=n`` starts every game from a ``RandomLayout(n=n)`` table."""
    if isinstance(opponent, str):
        opponent = make(opponent, seed=opponent_seed, rules=kwargs.get("rules"))
    if balls is not None:
        kwargs.setdefault("layouts", RandomLayout(n=balls))
    return SingleAgentEnv(opponent, **kwargs)
