"""A trained network as a plug-in player, and its checkpoint directory.

A checkpoint is a player directory (see :func:`agents.registry.make`): ``player.json``
names the checkpoint kind ``learned`` (this module's :class:`LearnedPlayer`, declared in
``pyproject.toml``); ``weights.npz`` holds the policy network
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
from pool_marl.action import Action
from pool_marl.records import SCHEMA_VERSION
from pool_marl.rules import get_ruleset
from pool_marl.wrappers import CandidateShots, LearnerView

WEIGHTS = "weights.npz"
SETTINGS = "settings.json"
KIND = "learned"
"""The checkpoint kind ``player.json`` names (an entry point of ``pool_marl.checkpoints``)."""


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
    (path / PLAYER_FILE).write_text(json.dumps({"schema_version": SCHEMA_VERSION, "player": KIND}, indent=1))
    return path


def load_layers(path: str | Path) -> list[tuple[NDArray, NDArray]]:
    """The dense layers in ``weights.npz``; ``ValueError`` if the file is missing,
    cut short or not ``w0, b0, w1, b1 ...`` of float arrays."""
    file = Path(path) / WEIGHTS
    try:
        with np.load(file, allow_pickle=False) as z:
            n = len([k for k in z.files if k.startswith("w")])
            if not n or sorted(z.files) != sorted(f"{kind}{k}" for k in range(n) for kind in "wb"):
                raise ValueError(f"arrays {sorted(z.files)}, expected w0, b0, w1, b1 ...")
            layers = [(z[f"w{k}"], z[f"b{k}"]) for k in range(n)]
    except FileNotFoundError:
        raise ValueError(f"{file}: missing") from None
    except ValueError as e:
        raise ValueError(f"{file}: {e}") from None
    except Exception as e:  # a truncated or foreign file: zipfile / numpy errors
        raise ValueError(f"{file}: not a weights file ({type(e).__name__}: {e})") from None
    if any(w.dtype.kind != "f" or b.dtype.kind != "f" for w, b in layers):
        raise ValueError(f"{file}: the weights are not floating-point arrays")
    return layers


def check_layers(layers: Sequence[tuple[NDArray, NDArray]], view: LearnerView) -> None:
    """``ValueError`` unless the layers chain (``w: (m, n)``, ``b: (n,)``) from the
    view's input size to its output size (one logit a candidate row in the ``"shots"``
    mode, a logit a candidate in the discrete mode, at least five means in a box mode)."""
    space = view.observation_space()
    base = space["observation"] if view.actions == "discrete" else space
    size = int(np.prod(base.shape))
    n_in = size // view.candidates.n if view.observation == "shots" else size
    n_out = 1 if view.observation == "shots" else view.candidates.n if view.actions == "discrete" else _n_means(view)
    width = n_in
    for k, (w, b) in enumerate(layers):
        if w.ndim != 2 or w.shape[0] != width or b.shape != (w.shape[1],):
            raise ValueError(f"layer {k}: w{k} {w.shape}, b{k} {b.shape}; expected w{k} ({width}, n), b{k} (n,)")
        width = w.shape[1]
    if width < n_out or (view.actions == "discrete" and width != n_out):
        raise ValueError(f"the network has {width} outputs, its {view.observation}/{view.actions} view needs {n_out}")


def read_view(path: str | Path) -> tuple[dict[str, Any], LearnerView]:
    """``settings.json`` and the view it names; ``ValueError`` naming the file if broken."""
    file = Path(path) / SETTINGS
    try:
        meta = json.loads(file.read_text())
        return meta, view_from_dict(meta["view"])
    except FileNotFoundError:
        raise ValueError(f"{file}: missing") from None
    except (OSError, ValueError, KeyError, TypeError, AttributeError, RecursionError) as e:
        raise ValueError(f"{file}: not a checkpoint's settings ({type(e).__name__}: {e})") from None


def _n_means(view: LearnerView) -> int:
    """The continuous action's size: 5, or the unit action's (8 with a placement and a call)."""
    return int(view.action_space().shape[0]) if view.actions == "unit" else 5


def _played(action: Any) -> Any:
    """The view's action as ``act`` returns it: float64 numbers, or the ``Action`` (with
    its placement and call) under a ruleset whose action is a ``Dict``."""
    return action if isinstance(action, Action) else np.asarray(action, dtype=np.float64)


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
        meta, self.view = read_view(self.path)
        if rules is not None and get_ruleset(rules).name != self.view.rules.name:
            raise ValueError(f"rules: {self.path} was trained under {self.view.rules.name!r}, "
                             f"not {get_ruleset(rules).name!r}")
        self.layers = load_layers(self.path)
        check_layers(self.layers, self.view)
        self.greedy = bool(greedy)
        self.name = str(meta.get("name") or self.path.name)
        super().__init__(seed, rules=self.view.rules)

    @staticmethod
    def check_checkpoint(path: str | Path) -> None:
        """``ValueError`` (one line, naming the file) unless ``path`` holds a playable
        network: readable settings and weights whose shapes fit its view."""
        check_layers(load_layers(path), read_view(path)[1])

    def act(self, observation: np.ndarray) -> np.ndarray:
        from pool_marl import decode_observation

        state = decode_observation(observation)
        x, mask = flat_input(self.view, self.view.observe(state, state.shooter))
        if self.view.observation == "shots":  # one row of features a candidate, the same weights for each
            out = forward(self.layers, x.reshape(self.view.candidates.n, -1))[:, 0]
        else:
            out = forward(self.layers, x)
        if mask is None:  # continuous: the network's mean action
            return _played(self.view.to_action(np.clip(out[:_n_means(self.view)], -1.0, 1.0), state))
        logits = np.where(mask, out, -np.inf)
        if self.greedy:
            i = int(np.argmax(logits))
        else:
            p = np.exp(logits - logits.max())
            i = int(self.rng.choice(len(p), p=p / p.sum()))
        return _played(self.view.to_action(i, state))
