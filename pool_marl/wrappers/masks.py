"""``action_masks()`` on an environment from ``gymnasium.make``.

Gymnasium's wrappers (``OrderEnforcing``, ``PassiveEnvChecker``, ``TimeLimit``) do not
forward an environment's own methods, so the adapter's ``action_masks()`` would be
reachable only as ``env.unwrapped.action_masks()``. The registered ids add
:class:`ActionMasks` as their outermost wrapper (``additional_wrappers`` of the id's
spec), so ``env.action_masks()`` works on what ``gymnasium.make`` returns; under further
wrappers ``env.get_wrapper_attr("action_masks")()`` finds it, and a vector environment
gives every sub-environment's as ``envs.call("action_masks")``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import WrapperSpec


class ActionMasks(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Forwards ``action_masks()`` (the discrete mode's legal-slot mask, as bools)."""

    def __init__(self, env: gym.Env):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)

    def action_masks(self) -> np.ndarray:
        return self.env.get_wrapper_attr("action_masks")()


SPEC: tuple[WrapperSpec, ...] = (ActionMasks.wrapper_spec(),)
"""The ``additional_wrappers`` of the registered ids."""
