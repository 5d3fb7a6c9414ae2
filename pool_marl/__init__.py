"""pool_marl: a PettingZoo arena for two-player 8-ball on the pooltool physics engine.

The public API for environments, agents and evaluation:

- :mod:`pool_marl.eight_ball_v0`: the AEC environment (``env()``, ``raw_env()``).
- :class:`TableState`, :func:`rack`: the table at rest; :class:`Action`: one strike.
- :func:`simulate`: the physics of one shot from a state -> :class:`ShotEvents`.
- :func:`get_ruleset` -> a :class:`Ruleset` whose ``judge(state, shot)`` gives the
  :class:`ShotOutcome`; the one judge of a shot. ``constraints(state)`` -> a
  :class:`ShotConstraints`: what the next shot allows (ball in hand, targets, a call).
- :func:`play_shot` (prepare -> simulate -> judge): the one shot path, used by the
  environment and, as :func:`simulate_and_judge`, by every planner;
  :func:`simulate_batch`: many of them in one call, on the process's cores.
- :class:`GameRecord` / :class:`ShotRecord`: the record of a played game (JSON via
  ``to_dict`` / ``from_dict``). :data:`SEATS`: the seats' agent names.
- :func:`decode_observation`: an observation back into a :class:`TableState`.
- :mod:`pool_marl.rewards`: the agents' per-shot reward tables.
- :func:`derive_seed`: a seed from seeds (a match's game, a game's seat).
- :class:`GameConfig`: how a game is played (noise, rules, layout, event cap, reward), one
  value for the environment, the adapters, the evaluator and training.
"""

from pool_marl.action import Action
from pool_marl.batch import simulate_batch
from pool_marl.config import GameConfig
from pool_marl.noise import NoiseModel
from pool_marl.observation import decode as decode_observation
from pool_marl.observation import encode as encode_observation
from pool_marl.physics import MAX_EVENTS, ShotEvents, simulate
from pool_marl.records import GameRecord, ShotRecord
from pool_marl.rules import EndReason, Foul, Ruleset, ShotConstraints, ShotOutcome, get_ruleset
from pool_marl.seeding import derive_seed
from pool_marl.shot import play_shot, simulate_and_judge
from pool_marl.table_state import BALL_IDS, POCKETS, SEATS, R, TABLE, Group, TableState, rack

__all__ = [
    "Action", "BALL_IDS", "EndReason", "Foul", "GameConfig", "GameRecord", "Group", "MAX_EVENTS", "NoiseModel",
    "POCKETS", "R", "Ruleset", "SEATS", "ShotConstraints", "ShotEvents", "ShotOutcome", "ShotRecord", "TABLE",
    "TableState", "decode_observation", "derive_seed", "encode_observation", "get_ruleset", "play_shot", "rack",
    "simulate", "simulate_and_judge", "simulate_batch",
]


def _register() -> None:
    """Register ``pool_marl/eight_ball-v0`` where PettingZoo has a registry (1.27+), and
    the Gymnasium adapter without an opponent, ``pool_marl/PotTask-v0`` (the ids whose
    opponent is a named player are registered by :mod:`agents`, the layer that has
    players); both kinds forward ``action_masks()`` (:mod:`pool_marl.wrappers.masks`)."""
    import gymnasium

    from pool_marl.wrappers.masks import SPEC

    if "pool_marl/PotTask-v0" not in gymnasium.registry:
        gymnasium.register("pool_marl/PotTask-v0", entry_point="pool_marl.wrappers.pot_task:PotTaskEnv",
                           disable_env_checker=True, additional_wrappers=SPEC)
    try:
        from pettingzoo import register
    except ImportError:
        return
    try:
        register("aec", "pool_marl/eight_ball-v0", entry_point="pool_marl.eight_ball_v0:env")
    except Exception:  # already registered (re-import) or an older registry API
        pass


_register()
