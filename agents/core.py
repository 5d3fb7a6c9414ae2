"""The player interface every agent implements."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from gymnasium import spaces

from agents.lookahead import as_action
from pool_marl.action import Action
from pool_marl.rules import Ruleset, get_ruleset
from pool_marl.table_state import TableState


@runtime_checkable
class Policy(Protocol):
    """A player: maps what it sees to an action.

    ``act`` receives the environment's observation (see
    :mod:`pool_marl.observation`; :func:`pool_marl.decode_observation` gives the
    :class:`pool_marl.TableState` to plan from) and returns the five action numbers
    ``(V0, phi, theta, a, b)`` as an array, sequence or :class:`pool_marl.Action` (under
    a ruleset with a ``Dict`` action space, e.g. ``standard``, a mapping of that space).
    It must not mutate the observation. ``act`` is all a player needs; two members are
    optional: ``reset(seed)``, called where present before each game with a seed for the
    player's own randomness (same seed, same decisions), and ``name``, its label (default:
    the class name or the spec). :class:`BasePolicy` provides both.

    Players are built as ``cls(seed=..., rules=...)``: ``rules`` is the game's ruleset
    (a name or a :class:`pool_marl.Ruleset`); :func:`agents.make` passes it to every
    player whose constructor takes it, and a player asks it (never re-implements it)
    what it may aim at, where it may place the cue ball and how a shot is judged.
    """

    def act(self, observation: np.ndarray) -> np.ndarray: ...


def reset_player(player: Any, seed: int | None) -> None:
    """``player.reset(seed)`` where the player has one (``reset`` is optional)."""
    if callable(getattr(player, "reset", None)):
        player.reset(seed)


class BasePolicy:
    """Convenience base: a ``name``, the game's ruleset ``self.rules`` and a seeded
    ``self.rng`` renewed by ``reset``."""

    name: str = "policy"

    def __init__(self, seed: int | None = None, *, rules: str | Ruleset = "classroom"):
        self.rules: Ruleset = get_ruleset(rules)
        self.dict_action = isinstance(self.rules.action_space(), spaces.Dict)
        self.reset(seed)

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, observation: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def finish(self, state: TableState, strike: np.ndarray, pocket: str | None = None) -> np.ndarray | Action:
        """What ``act`` returns for the five numbers ``strike`` planned from ``state``:
        the array under a ``Box``-action ruleset; under a ``Dict`` one (standard) an
        :class:`~pool_marl.Action` with the cue ball where ``state`` placed it (under
        ball in hand) and ``pocket`` as the call (read by the judge on the 8 only)."""
        strike = np.array(strike, dtype=np.float64)
        return as_action(state, strike, pocket) if self.dict_action else strike
