"""Player policies for pool_marl, behind one small interface (:class:`Policy`).

>>> import agents
>>> player = agents.make("random", seed=0)
"""

from agents.core import BasePolicy, Policy
from agents.registry import REGISTRY, make, register, resolve

__all__ = ["BasePolicy", "Policy", "REGISTRY", "make", "register", "resolve"]
