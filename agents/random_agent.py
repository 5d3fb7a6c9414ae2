"""RandomAgent: uniform over the classroom action box."""

from __future__ import annotations

import numpy as np

from agents.core import BasePolicy
from pool_marl.action import HIGH, LOW


class RandomAgent(BasePolicy):
    """Draws every field uniformly from its bounds (phi from [0, 360))."""

    name = "random"

    def act(self, observation: np.ndarray) -> np.ndarray:
        return self.rng.uniform(LOW, HIGH)
