"""The learned-value player: the champion's search, with the table it leaves valued by a
network learned from self-play (``training.expert``).

Hand-written: the candidate shots, the simulator and the rules (the champion's
pipeline, :mod:`agents.champion`). Learned: what a table at rest is worth to the seat to
shoot (:mod:`agents.value_net` on :mod:`agents.table_features`), which decides among
the candidates: a simulated shot is worth 1 or 0 if it ends the game, the value of the
table when the shooter keeps it, one minus the opponent's when the turn passes.

A checkpoint is a player directory: ``player.json`` names the kind ``value`` (declared
in ``pyproject.toml``) with the champion's parameters, ``weights.npz`` the network.
Playing needs numpy only:

>>> import agents
>>> player = agents.make("training/checkpoints/value", seed=0)  # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from agents.champion import ChampionAgent
from agents.position import SPOT_GRID
from agents.table_features import table_features
from agents.value_net import Params, forward, load, logit_one, sigmoid, stack
from pool_marl.rules import Ruleset, get_ruleset
from pool_marl.table_state import TableState

WEIGHTS = "weights.npz"
KIND = "value"
"""The checkpoint kind ``player.json`` names (an entry point of ``pool_marl.checkpoints``)."""


class LearnedValue:
    """A table's worth to its shooter from the value network; with ball in hand, the
    best over the ruleset's coarse grid of legal spots (:data:`agents.position.SPOT_GRID`)."""

    def __init__(self, rules: str | Ruleset, params: Params):
        self.rules = get_ruleset(rules) if isinstance(rules, str) else rules
        self.params = params

    def chances(self, states: list[TableState]) -> np.ndarray:
        """The shooter's chance to win in each of ``states`` (cue balls where they lie)."""
        logit, _ = forward(self.params, stack([table_features(s, self.rules) for s in states]))
        return sigmoid(logit)

    def __call__(self, state: TableState) -> float:
        if self.rules.constraints(state).ball_in_hand is None:
            return float(sigmoid(logit_one(self.params, table_features(state, self.rules))))
        placed = [self.rules.place_cue(state, xy, clip=False) for xy in self.rules.placement_grid(state, *SPOT_GRID)]
        return float(self.chances(placed).max()) if placed else float(self.chances([state])[0])


class ValuePlayer(ChampionAgent):
    """The champion's search deciding by a learned value (see the module docstring).

    Args:
        path: the checkpoint directory (its ``weights.npz``).
        seed, rules, **search: as :class:`agents.champion.ChampionAgent` (``leave`` is
            the network's).
    """

    name = "value"

    def __init__(self, path: str | Path, seed: int | None = None, *, rules: str | Ruleset = "classroom",
                 **search: Any):
        params = load(Path(path) / WEIGHTS)
        ruleset = get_ruleset(rules) if isinstance(rules, str) else rules
        super().__init__(seed, rules=ruleset, leave=LearnedValue(ruleset, params), **search)
        self.path = str(path)

    @staticmethod
    def check_checkpoint(path: str | Path) -> None:
        """Refuse a checkpoint whose weights are missing, truncated or misshapen."""
        load(Path(path) / WEIGHTS)
