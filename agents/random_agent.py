"""RandomAgent: uniform over the action box (and, under ball in hand, the table)."""

from __future__ import annotations

import numpy as np

from agents.core import BasePolicy
from pool_marl.action import HIGH, LOW
from pool_marl.observation import decode
from pool_marl.table_state import POCKET_IDS, TABLE


class RandomAgent(BasePolicy):
    """Draws every field uniformly from its bounds (phi from [0, 360)). Under a
    ``Dict`` action (standard rules) also a spot (the legal placement nearest a uniform
    point of the table, under ball in hand) and a pocket to call."""

    name = "random"

    def act(self, observation: np.ndarray) -> np.ndarray:
        strike = self.rng.uniform(LOW, HIGH)
        if not self.dict_action:
            return strike
        state = decode(observation)
        if self.rules.constraints(state).ball_in_hand is not None:
            xy = self.rng.uniform((0.0, 0.0), (TABLE.w, TABLE.l))
            state = self.rules.place_cue(state, xy, clip=True)
        return self.finish(state, strike, POCKET_IDS[int(self.rng.integers(len(POCKET_IDS)))])
