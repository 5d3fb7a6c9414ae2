"""
# Eight Ball

| Import             | `from pool_marl import eight_ball_v0`          |
|--------------------|------------------------------------------------|
| Actions            | Continuous                                     |
| Parallel API       | No                                             |
| Manual Control     | No                                             |
| Agents             | `agents = ['player_0', 'player_1']`            |
| Agents             | 2                                              |
| Action Shape       | (5,); standard rules: `Dict(shot, cue, pocket)`|
| Action Values      | V0 [0.5, 8], phi [0, 360), theta [0, 90], a, b [-0.5, 0.5] |
| Observation Shape  | (52,); standard rules: (55,)                   |
| Observation Values | float64, see below                             |

Two-player 8-ball on the [pooltool](https://github.com/ekiefl/pooltool) physics engine,
under the classroom ruleset of the SJTU AI3603 course (the default, the ruleset the seed
paper's win rates were measured under) or real 8-ball (`rules="standard"`, WPA-style:
see "Rules (standard)"). `player_0` breaks. A player who pockets a ball of its own
group (legally) shoots again, so the same agent may act several times in a row: always
loop with `agent_iter()`.

```python
from pool_marl import eight_ball_v0
env = eight_ball_v0.env(noise=True)
env.reset(seed=7, options={"group": "solid"})
for agent in env.agent_iter():
    obs, reward, termination, truncation, info = env.last()
    action = None if termination or truncation else env.action_space(agent).sample()
    env.step(action)
```

## Description
Groups are fixed at reset (`options["group"]` is player_0's). The table is pooltool's
default 7-ft table and 8-ball rack, built reproducibly from the reset seed.

## Action Space
`Box(low=[0.5, 0, 0, -0.5, -0.5], high=[8, 360, 90, 0.5, 0.5], float64)`: cue speed V0
(m/s), aim phi (degrees), elevation theta (degrees), tip offsets a, b (fractions of the
ball radius). Also accepted: a `{"V0":…, "phi":…, …}` mapping or a `pool_marl.Action`.
A NaN / infinite value, a wrong shape or type raises `ValueError` naming the field and
leaves the game untouched.

Standard rules: `Dict({"shot": Box(5) as above, "cue": Box([R, R], [w - R, l - R]),
"pocket": Discrete(6)})`. `cue` is the cue ball's (x, y) in metres, read only under
ball in hand (required then); `pocket` the called pocket, an index into
`("lb", "lc", "lt", "rb", "rc", "rt")` or the id itself, read only when shooting the 8
(required then). Keys not needed may be left out (five bare numbers are accepted when
neither is). A placement off the playing surface, touching a ball, or past the head
string (y > l/4) when the kitchen applies: `raw_env()` raises `ValueError` naming
`action['cue']`; `env()` moves it to the nearest legal point and reports
`placement_moved` in the shot's info. Missing or wrong-typed fields, NaN and an unknown
pocket raise `ValueError` naming the field, the game unchanged. Out of range: `env()` clips (phi modulo 360), as PettingZoo's
continuous environments do; `raw_env()` raises `ValueError`. Execution noise (Table I:
sigma V0 0.1, phi 0.1, theta 0.1, a 0.003, b 0.003, then clipping) is added to the
action, drawn from the environment's seeded generator; the action actually played is in
`infos[agent]["shot"]["action"]`.

## Observation Space
`Box(low, high, (52,), float64)`, the whole state from the observing player's seat: for
each ball (cue, 1..15) x, y (m; bounds: the table including its pockets' mouths, where a
ball can stop) and a pocketed flag (a pocketed ball's x, y are 0); then the seat, its group (0 open,
1 solid, 2 stripe), an on-the-8 flag and the shot count. Standard rules add three flags
(55 values): the seat to shoot has ball in hand, that ball in hand is restricted to the
kitchen, the next shot is the break (see `pool_marl.observation`). After a scratch the
cue ball's row is pocketed until it is placed. `pool_marl.decode_observation` turns it
back into a `TableState` (groups, ball in hand, break included) for planning. No action
mask (all actions are legal).

## Rewards
Terminal: +1 to the winner, -1 to the loser, 0 each for a draw. With
`reward="shaped"`, the shooter also gets `shaped_scale` (default 0.01) times the seed
paper's Table II points for every shot (own ball +50, opponent ball -20, legal 8 +100,
illegal 8 -200, cue -100, cue and 8 -150, contact or no-rail foul -30, clean miss +10).

## Starting State
`reset(seed=None, options=None)`; options: `group` (`"solid"` | `"stripe"`, player_0's
group, default solid; classroom only) and `layout` (`{ball_id: (x, y)}` in metres, balls
not named are pocketed; overlapping or off-table positions raise `ValueError`). Under
standard rules a game starts with the rack, an open table and player_0 to break with
the cue ball in hand in the kitchen; a `layout` starts an open table without a break
(`ball_in_hand`: `"anywhere"` / `"kitchen"` gives player_0 ball in hand).

## Episode End
1. Termination: the 8 is pocketed (legal: the shooter wins; early: it loses), or the
   cue ball and the 8 drop together (the shooter loses).
2. Termination: the 60th shot is played: fewer own-group balls left wins, equal is a
   draw.
No truncation under the classroom rules. Standard rules: termination by the 8 (see
below); the 200th shot without a result truncates the game (no winner, 0 reward each).

## Rules (classroom)
See `pool_marl.rules.classroom`: a foul (cue pocketed, no contact, wrong first ball,
no pocket and no rail) restores the table and passes the turn; no ball in hand. A
simulation that raises is a void shot (foul `sim_error`); a shot is capped at
`max_events` pooltool events (default 5000, deterministic) and judged where its balls
stopped.

## Rules (standard)
See `pool_marl.rules.standard` and `docs/standard-rules.md` (where the WPA rules were
read for a simulator). The break: legal with an object ball pocketed or four object
balls to a cushion; an illegal break re-racks (the same rack) and the opponent breaks; a
scratch on a legal break gives the opponent ball in hand in the kitchen; the 8 pocketed
on the break is spotted. The table is open after the break (any solid or stripe may be
hit first, the 8 first is a foul) until the first legal shot that pockets a ball: the
shooter takes that ball's group (the first to drop). A legal shot contacts a legal ball
first and then pockets a ball or drives one to a cushion. After any foul the opponent
has ball in hand anywhere; object balls pocketed on a foul stay down. The shooter keeps
the table after a legal pot of its group (open table: any ball). The 8, once the group
is cleared, is called: it wins in the called pocket and loses early, in another pocket,
with a foul or off the table. Shot limit: 200 shots, then truncation.

## Infos
`infos[agent]["shot"]`: the last shot's judged outcome in plain types: shooter, action
played, action requested (as accepted, i.e. clipped by `env()`, before noise), first contact, pocketed `[ball, pocket]`, fouls, keeps_turn, end, winner,
shot_count, n_events, capped, error; under standard rules also `placed` (the cue ball
as placed), `placement_moved`, `called` (the pocket), `break`, `groups` (after the
shot), `ball_in_hand` (the next shooter's: `"anywhere"`, `"kitchen"` or None) and
`truncated`. The action played (`action`) carries `cue` (as asked) and `pocket` then.

## Arguments
The game's arguments are the fields of one `pool_marl.config.GameConfig` (checked once,
the same value the evaluator and training take): pass `config=GameConfig(...)`, the
fields as keywords, or both (the keywords replace the config's fields).

| Parameter      | Type                      | Default       | Description |
|----------------|---------------------------|---------------|-------------|
| `config`       | `GameConfig`              | `GameConfig()`| the game's configuration (the fields below) |
| `noise`        | bool, float, dict, `NoiseModel` | `True`  | Table I noise; a float scales it, `{field: sigma}` sets fields |
| `rules`        | str or Ruleset            | `"classroom"` | `"classroom"`, `"standard"` or a Ruleset |
| `reward`       | `"terminal"` / `"shaped"` | `"terminal"`  | opt-in per-shot shaped reward |
| `shaped_scale` | float                     | `0.01`        | points to reward |
| `max_events`   | int                       | `5000`        | pooltool event cap per shot |
| `layout`       | `{ball_id: (x, y)}`       | `None`        | every `reset` starts from it (a rack when None; a `layout` reset option wins) |
| `render_mode`  | `None` / `"ansi"` / `"rgb_array"` | `None` | text summary / top-down table image (uint8 HxWx3) with the last shot's paths; `"human"` (no window here) warns and renders nothing |

## Version History
* v0: initial release (classroom rules, Table I noise, 52-value observation).
* v0, additive: `rules="standard"` (real 8-ball: break, open table, ball in hand, called
  8; a `Dict` action, a 55-value observation, truncation at 200 shots). The default
  classroom environment is unchanged (same spaces, same games for the same seeds), so
  the version stays v0: a new option, not a change to existing behaviour.
"""

from __future__ import annotations

import warnings
from typing import Any

import attrs
import numpy as np
from gymnasium.utils import seeding
from pettingzoo import AECEnv
from pettingzoo.utils import wrappers

from pool_marl import observation as obs_codec
from pool_marl.config import GameConfig
from pool_marl.rewards import NEW_AGENT
from pool_marl.rules import ShotOutcome, get_ruleset
from pool_marl.shot import play_shot
from pool_marl.table_state import SEATS, TableState

def env(**kwargs: Any) -> AECEnv:
    """The environment with PettingZoo's order enforcing, clipping out-of-range actions."""
    kwargs.setdefault("clip_actions", True)
    return OrderEnforcing(raw_env(**kwargs))


def _before_reset(what: str) -> RuntimeError:
    return RuntimeError(f"{what} before reset(): call reset() first")


def _game_over(what: str) -> RuntimeError:
    return RuntimeError(f"{what}: the game is over and every agent is done; call reset() to play again")


class OrderEnforcing(wrappers.OrderEnforcingWrapper):
    """PettingZoo's order enforcing, raising the same ``RuntimeError`` as
    :class:`raw_env` for ``step``, ``observe`` and ``last`` before ``reset`` (PettingZoo
    asserts) and for a ``step`` once every agent is done (PettingZoo warns and ignores it)."""

    def step(self, action: Any) -> None:
        if not self._has_reset:
            raise _before_reset("step()")
        if not self.agents:
            raise _game_over("step()")
        super().step(action)

    def observe(self, agent: str) -> np.ndarray:
        if not self._has_reset:
            raise _before_reset("observe()")
        return super().observe(agent)

    def last(self, observe: bool = True):
        if not self._has_reset:
            raise _before_reset("last()")
        return self.env.last(observe)


class raw_env(AECEnv):
    """Two-player 8-ball (see the module docstring). Out-of-range actions raise.

    ``copy.deepcopy`` and pickle carry the whole game (table, turn, generator state,
    rewards, infos): a copy continues exactly as the original under the same actions.
    """

    metadata = {
        "render_modes": ["ansi", "rgb_array"],
        "name": "eight_ball_v0",
        "is_parallelizable": False,
        "render_fps": 1,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        config: GameConfig | None = None,
        clip_actions: bool = False,
        **game: Any,
    ):
        super().__init__()
        if render_mode == "human":
            # No window: pooltool's viewer needs a display and our users run headless.
            # Accepted (so generic tools such as PettingZoo's render_test can probe the
            # environment) but it renders nothing; use "rgb_array" or "ansi".
            warnings.warn('render_mode="human" is not supported (headless); rendering is off', stacklevel=2)
            render_mode = None
        elif render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} not in {self.metadata['render_modes']}")
        unknown = set(game) - set(attrs.fields_dict(GameConfig))
        if unknown:
            raise TypeError(f"raw_env: unknown arguments {sorted(unknown)} (the game's are GameConfig's fields)")
        self.config = attrs.evolve(config or GameConfig(), **game)
        self.render_mode = render_mode
        self.rules = get_ruleset(self.config.rules)
        self.noise = self.config.noise
        self.reward_mode = self.config.reward
        self.shaped_scale = self.config.shaped_scale
        self.max_events = self.config.max_events
        self.clip_actions = bool(clip_actions)

        self.possible_agents = list(SEATS)
        self.agents = []
        self.action_spaces = {a: self.rules.action_space() for a in self.possible_agents}
        self._extended = bool(self.rules.extended_observation)
        obs_space = obs_codec.observation_space(self.rules.max_shots, self._extended)
        self.observation_spaces = {a: obs_space for a in self.possible_agents}
        self.state_: TableState | None = None
        self.last_outcome: ShotOutcome | None = None
        self.last_system = None  # the last shot's pooltool System, kept for rgb_array only
        self.np_random, _ = seeding.np_random(None)

    def observation_space(self, agent: str):
        return self.observation_spaces[agent]

    def action_space(self, agent: str):
        return self.action_spaces[agent]

    @property
    def table_state(self) -> TableState:
        """The table as it stands (with whose turn it is)."""
        if self.state_ is None:
            raise _before_reset("the table state is read")
        return self.state_

    def _check_live(self, what: str) -> None:
        if self.state_ is None:
            raise _before_reset(what)
        if not self.agents:
            raise _game_over(what)

    def observe(self, agent: str) -> np.ndarray:
        if self.state_ is None:
            raise _before_reset("observe()")
        if agent not in SEATS:
            raise ValueError(f"observe(): unknown agent {agent!r}; agents are {list(SEATS)}")
        return obs_codec.encode(self.state_, SEATS.index(agent), self._extended)

    def last(self, observe: bool = True):
        self._check_live("last()")
        return super().last(observe)

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        if seed is not None or self.state_ is None:
            self.np_random, _ = seeding.np_random(seed)
        options = dict(options or {})
        if self.config.layout is not None:
            options.setdefault("layout", self.config.layout)
        # Unknown keys are ignored (PettingZoo's api_test passes some).
        self.state_ = self.rules.initial_state(self.np_random, options)
        self.last_outcome = None
        self.last_system = None
        self.agents = list(self.possible_agents)
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self.agent_selection = SEATS[self.state_.shooter]

    def step(self, action: Any) -> None:
        self._check_live("step()")
        if self.terminations[self.agent_selection] or self.truncations[self.agent_selection]:
            self._was_dead_step(action)
            return
        outcome, system = play_shot(self.table_state, action, rules=self.rules, rng=self.np_random,
                                    noise=self.noise, max_events=self.max_events,
                                    clip=self.clip_actions, keep_system=self.render_mode == "rgb_array")
        self.last_system = system  # the image draws the last shot's paths; None in other modes
        self._apply(outcome)

    def _apply(self, outcome: ShotOutcome) -> None:
        self.last_outcome = outcome
        self.state_ = outcome.next_state
        shooter = SEATS[outcome.shooter]
        self.rewards = {a: 0.0 for a in self.agents}
        if self.reward_mode == "shaped":
            self.rewards[shooter] += self.shaped_scale * NEW_AGENT.score(outcome)
        info = {"shot": outcome.to_info()}
        self.infos = {a: dict(info) for a in self.agents}
        if outcome.done:
            ended = self.truncations if outcome.truncated else self.terminations
            for i, a in enumerate(SEATS):
                if outcome.winner is not None:
                    self.rewards[a] += 1.0 if i == outcome.winner else -1.0
                ended[a] = True
        self._cumulative_rewards[shooter] = 0.0
        self._accumulate_rewards()
        self.agent_selection = SEATS[self.state_.shooter]

    def render(self) -> str | np.ndarray | None:
        if self.render_mode is None:
            return None
        if self.render_mode == "rgb_array":
            from pool_marl.render.frame import env_frame

            return env_frame(self.table_state, self.last_outcome, self.last_system)
        from pool_marl.text import describe_table

        return describe_table(self.table_state, self.last_outcome, self.rules)

    def close(self) -> None:
        pass
