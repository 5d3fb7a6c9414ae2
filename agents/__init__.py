"""Player policies for pool_marl, behind one small interface (:class:`Policy`).

Registered names: ``basic`` (BasicAgent, Bayesian optimisation), ``basic_pro``
(BasicAgentPro, UCB over ghost-ball candidates), ``new`` (NewAgent, the seed paper's
hybrid), ``random``; or any ``"module:Class"`` path. ``docs/agents.md`` maps each agent
to its spec.

>>> import agents
>>> player = agents.make("random", seed=0)
"""

from agents.core import BasePolicy, Policy
from agents.registry import REGISTRY, make, register, resolve

__all__ = ["BasePolicy", "Policy", "REGISTRY", "make", "register", "resolve"]
