"""pool_marl: a PettingZoo arena for two-player 8-ball on the pooltool physics engine.

The public API for environments, agents and evaluation:

- :mod:`pool_marl.eight_ball_v0`: the AEC environment (``env()``, ``raw_env()``).
- :class:`TableState`, :func:`rack`: the table at rest; :class:`Action`: one strike.
- :func:`simulate`: one shot from a state -> :class:`ShotEvents`.
- :func:`get_ruleset` -> a :class:`Ruleset` whose ``judge(state, shot)`` gives the
  :class:`ShotOutcome`; the one judge of a shot, used by the environment and planners.
- :func:`decode_observation`: an observation back into a :class:`TableState`.
- :mod:`pool_marl.rewards`: the agents' per-shot reward tables.
"""

from pool_marl.action import Action
from pool_marl.noise import NoiseModel
from pool_marl.observation import decode as decode_observation
from pool_marl.observation import encode as encode_observation
from pool_marl.physics import MAX_EVENTS, ShotEvents, simulate
from pool_marl.planning import simulate_and_judge
from pool_marl.rules import EndReason, Foul, Ruleset, ShotOutcome, get_ruleset
from pool_marl.table_state import BALL_IDS, POCKETS, R, TABLE, Group, TableState, rack

__all__ = [
    "Action", "BALL_IDS", "EndReason", "Foul", "Group", "MAX_EVENTS", "NoiseModel",
    "POCKETS", "R", "Ruleset", "ShotEvents", "ShotOutcome", "TABLE", "TableState",
    "decode_observation", "encode_observation", "get_ruleset", "rack", "simulate",
    "simulate_and_judge",
]


def _register() -> None:
    """Register ``pool_marl/eight_ball-v0`` where PettingZoo has a registry (1.27+)."""
    try:
        from pettingzoo import register
    except ImportError:
        return
    try:
        register("aec", "pool_marl/eight_ball-v0", entry_point="pool_marl.eight_ball_v0:env")
    except Exception:  # already registered (re-import) or an older registry API
        pass


_register()
