"""Gymnasium adapters for learners (registered on ``import pool_marl``):

- :class:`SingleAgentEnv` (``pool_marl/EightBall-v0``, ``pool_marl/EightBall3-v0``):
  the learner's turns against an opponent played inside ``step``.
- :class:`PotTaskEnv` (``pool_marl/PotTask-v0``): one shot at a random table.
- :class:`LearnerView`: the observation modes (raw, seat-canonical float32) and action
  modes (box, unit [-1, 1], discrete masked candidate shots) both adapters share, under
  every ruleset.
- :class:`ActionMasks`: the outermost wrapper of the registered ids, forwarding
  ``action_masks()`` through Gymnasium's wrappers.

The two-player game itself: ``pettingzoo.utils.conversions.turn_based_aec_to_parallel(
eight_ball_v0.env())`` gives a parallel environment in which only the agent to shoot
acts (its ``infos[agent]["active_agent"]`` says which; the other's action is ignored).
"""

from pool_marl.wrappers.candidates import CandidateShots
from pool_marl.wrappers.masks import ActionMasks
from pool_marl.wrappers.pot_task import PotTaskEnv
from pool_marl.wrappers.single_agent import OpponentError, SingleAgentEnv
from pool_marl.wrappers.view import LearnerView

__all__ = ["ActionMasks", "CandidateShots", "LearnerView", "OpponentError", "PotTaskEnv", "SingleAgentEnv"]
