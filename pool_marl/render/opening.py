"""The table of a seeded game after its break (and random shots), as the environment's
``rgb_array`` frame: the picture ``pool-arena render`` saves."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pool_marl import eight_ball_v0
from pool_marl.table_state import TableState

STRAIGHT_BREAK = (8.0, 90.0, 0.0, 0.0, 0.0)
"""8 m/s straight up the table."""


def table_after(seed: int, *, strike: Sequence[float] = STRAIGHT_BREAK, group: str = "stripe",
                shots: int = 1) -> tuple[np.ndarray, TableState]:
    """The frame after ``shots`` shots of the game seeded ``seed`` (the break
    ``strike``, then uniform random actions from the same seed), and the table then."""
    env = eight_ball_v0.env(render_mode="rgb_array")
    env.reset(seed=seed, options={"group": group})
    rng = np.random.default_rng(seed)
    space = env.action_space("player_0")
    for k in range(shots):
        if any(env.terminations.values()):
            break
        action = strike if k == 0 else rng.uniform(space.low, space.high)
        env.step(np.asarray(action, dtype=np.float64))
    return env.render(), env.unwrapped.table_state
