"""The planners' import path for :func:`~pool_marl.shot.simulate_and_judge`."""

from pool_marl.shot import simulate_and_judge

__all__ = ["simulate_and_judge"]
