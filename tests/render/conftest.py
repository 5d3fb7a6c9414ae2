"""Short recorded games for the replay tests (a few balls, a few shots)."""

from __future__ import annotations

import pytest

import agents
from agents.core import BasePolicy
from evaluation.game import play_game
from evaluation.settings import GameSettings
from pool_marl.config import GameConfig

SMALL = {"cue": (0.5, 0.6), "1": (0.25, 1.5), "9": (0.75, 1.5), "8": (0.5, 1.75)}
POT = {"cue": (0.3, 0.3), "1": (0.15, 0.15), "9": (0.75, 1.5), "8": (0.5, 1.75)}


class Scripted(BasePolicy):
    """Plays its list of actions in turn (then the last one again)."""

    name = "scripted"

    def __init__(self, actions):
        self.actions = list(actions)
        self.k = 0
        super().__init__()

    def reset(self, seed=None):
        super().reset(seed)
        self.k = 0

    def act(self, observation):
        a = self.actions[min(self.k, len(self.actions) - 1)]
        self.k += 1
        return a


@pytest.fixture(scope="session")
def random_record() -> dict:
    """Random vs random with noise on, from a 4-ball layout (8 shots for seed 0)."""
    return play_game((agents.make("random"), agents.make("random")), 0, GameSettings(GameConfig(layout=SMALL))).to_dict()


@pytest.fixture(scope="session")
def pot_record() -> dict:
    """Shot 1 pots the 1 into the bottom-left pocket (noise off); then two more shots."""
    p0 = Scripted([(2.0, 225.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0, 0.0)])
    p1 = Scripted([(1.2, 90.0, 0.0, 0.0, 0.0)])
    rec = play_game((p0, p1), 3, GameSettings(GameConfig(layout=POT, noise=False)))
    return rec.to_dict()
