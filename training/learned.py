"""A trained network as a plug-in player, and its checkpoint directory.

A checkpoint is a player directory (see :func:`agents.registry.make`): ``player.json``
names this module's :class:`LearnedPlayer`; ``weights.npz`` holds the policy network
(dense layers, ReLU between them, logits out; with the ``"shots"`` observation the
network scores each candidate's row of features, one logit a row); ``settings.json`` holds the observation
and action modes, the training seed and settings; ``ratings.json`` (self-play) the
rating history. Playing needs numpy only, not the RL extra:

>>> import agents
>>> player = agents.make("training/checkpoints/ppo_pot", seed=0)  # doctest: +SKIP
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.core import BasePolicy
from agents.registry import PLAYER_FILE
from pool_marl.rules import get_ruleset
from pool_marl.wrappers import CandidateShots, LearnerView

WEIGHTS = "weights.npz"
SETTINGS = "settings.json"


def forward(layers: Sequence[tuple[NDArray, NDArray]], x: NDArray) -> NDArray:
    """The MLP: ``x @ W + b`` per layer, ReLU between layers."""
    for k, (w, b) in enumerate(layers):
        x = x @ w + b
        if k < len(layers) - 1:
            x = np.maximum(x, 0.0)
    return x


def flat_input(view: LearnerView, seen: Any) -> tuple[NDArray, NDArray | None]:
    """The network input and the action mask (discrete mode) of a view's observation."""
    if isinstance(seen, dict):
        return np.asarray(seen["observation"], dtype=np.float32), np.asarray(seen["action_mask"], dtype=bool)
    return np.asarray(seen, dtype=np.float32), None


def view_to_dict(view: LearnerView) -> dict[str, Any]:
    c = view.candidates
    return {"observation": view.observation, "actions": view.actions, "rules": view.rules.name,
            "candidates": {"speeds": list(c.speeds), "spins": list(c.spins), "max_cut": c.max_cut}}


def view_from_dict(d: dict[str, Any]) -> LearnerView:
    c = d.get("candidates") or {}
    cands = CandidateShots(tuple(c.get("speeds", (0.7, 1.0, 1.5))), tuple(c.get("spins", (0.0,))),
                           float(c.get("max_cut", 75.0)))
    return LearnerView(d["observation"], d["actions"], cands, d.get("rules", "classroom"))


def save_checkpoint(path: str | Path, layers: Sequence[tuple[NDArray, NDArray]], view: LearnerView,
                    settings: dict[str, Any]) -> Path:
    """Write a checkpoint directory that :func:`agents.make` loads as a player."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    arrays = {f"{kind}{k}": np.asarray(a, dtype=np.float32) for k, (w, b) in enumerate(layers)
              for kind, a in (("w", w), ("b", b))}
    np.savez(path / WEIGHTS, **arrays)
    (path / SETTINGS).write_text(json.dumps({"view": view_to_dict(view), **settings}, indent=1, default=str))
    (path / PLAYER_FILE).write_text(json.dumps({"player": f"{__name__}:LearnedPlayer"}, indent=1))
    return path


def load_layers(path: str | Path) -> list[tuple[NDArray, NDArray]]:
    with np.load(Path(path) / WEIGHTS) as z:
        n = len([k for k in z.files if k.startswith("w")])
        return [(z[f"w{k}"], z[f"b{k}"]) for k in range(n)]


class LearnedPlayer(BasePolicy):
    """A checkpoint's network playing: the greedy (most likely) legal action, or a
    sample from its distribution with ``greedy=False`` (discrete mode).

    Args:
        path: the checkpoint directory.
        seed: seed of the sampling generator.
        greedy: take the most likely action.
        rules: the game's ruleset; it must be the one the network was trained under.
    """

    name = "learned"

    def __init__(self, path: str | Path, seed: int | None = None, *, greedy: bool = True, rules: Any = None):
        self.path = Path(path)
        meta = json.loads((self.path / SETTINGS).read_text())
        self.view = view_from_dict(meta["view"])
        if rules is not None and get_ruleset(rules).name != self.view.rules.name:
            raise ValueError(f"rules: {self.path} was trained under {self.view.rules.name!r}, "
                             f"not {get_ruleset(rules).name!r}")
        self.layers = load_layers(self.path)
        self.greedy = bool(greedy)
        self.name = str(meta.get("name") or self.path.name)
        super().__init__(seed, rules=self.view.rules)

    def act(self, observation: np.ndarray) -> np.ndarray:
        from pool_marl import decode_observation

        state = decode_observation(observation)
        x, mask = flat_input(self.view, self.view.observe(state, state.shooter))
        if self.view.observation == "shots":  # one row of features a candidate, the same weights for each
            out = forward(self.layers, x.reshape(self.view.candidates.n, -1))[:, 0]
        else:
            out = forward(self.layers, x)
        if mask is None:  # continuous: the network's mean action
            return np.asarray(self.view.to_action(np.clip(out[:5], -1.0, 1.0), state), dtype=np.float64)
        logits = np.where(mask, out, -np.inf)
        if self.greedy:
            i = int(np.argmax(logits))
        else:
            p = np.exp(logits - logits.max())
            i = int(self.rng.choice(len(p), p=p / p.sum()))
        return np.asarray(self.view.to_action(i, state), dtype=np.float64)
