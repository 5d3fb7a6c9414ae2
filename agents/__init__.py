"""Player policies for pool_marl, behind one small interface (:class:`Policy`).

Registered names: ``basic`` (BasicAgent, Bayesian optimisation), ``basic_pro``
(BasicAgentPro, UCB over ghost-ball candidates), ``new`` (NewAgent, the seed paper's
hybrid), ``random``; or any ``"module:Class"`` path. ``docs/agents.md`` maps each agent
to its spec.

>>> import agents
>>> player = agents.make("random", seed=0)
"""

import gymnasium

from agents.core import BasePolicy, Policy
from agents.registry import REGISTRY, make, register, resolve
from pool_marl.wrappers.masks import SPEC

__all__ = ["BasePolicy", "Policy", "REGISTRY", "make", "register", "resolve"]


def _register() -> None:
    """The Gymnasium ids whose opponent is a named player (``import agents``, or
    ``gymnasium.make("agents:pool_marl/EightBall-v0", ...)``, registers them)."""
    for env_id, kwargs in (("pool_marl/EightBall-v0", {}), ("pool_marl/EightBall3-v0", {"balls": 3})):
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point="agents.opponents:eight_ball_env", kwargs=kwargs,
                               disable_env_checker=True, additional_wrappers=SPEC)


_register()
