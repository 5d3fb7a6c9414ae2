"""
# Eight Ball

| Import             | `from pool_marl import eight_ball_v0`          |
|--------------------|------------------------------------------------|
| Actions            | Continuous                                     |
| Parallel API       | No                                             |
| Manual Control     | No                                             |
| Agents             | `agents = ['player_0', 'player_1']`            |
| Agents             | 2                                              |
| Action Shape       | (5,)                                           |
| Action Values      | V0 [0.5, 8], phi [0, 360), theta [0, 90], a, b [-0.5, 0.5] |
| Observation Shape  | (52,)                                          |
| Observation Values | float64, see below                             |

Two-player 8-ball on the [pooltool](https://github.com/ekiefl/pooltool) physics engine,
under the classroom ruleset of the SJTU AI3603 course (the ruleset the seed paper's win
rates were measured under). `player_0` breaks. A player who pockets a ball of its own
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
leaves the game untouched. Out of range: `env()` clips (phi modulo 360), as PettingZoo's
continuous environments do; `raw_env()` raises `ValueError`. Execution noise (Table I:
sigma V0 0.1, phi 0.1, theta 0.1, a 0.003, b 0.003, then clipping) is added to the
action, drawn from the environment's seeded generator; the action actually played is in
`infos[agent]["shot"]["action"]`.

## Observation Space
`Box(low, high, (52,), float64)`, the whole state from the observing player's seat: for
each ball (cue, 1..15) x, y (m; bounds: the table including its pockets' mouths, where a
ball can stop) and a pocketed flag (a pocketed ball's x, y are 0); then the seat, its group (0 open,
1 solid, 2 stripe), an on-the-8 flag and the shot count. `pool_marl.decode_observation`
turns it back into a `TableState` for planning. No action mask (all actions are legal).

## Rewards
Terminal: +1 to the winner, -1 to the loser, 0 each for a draw. With
`reward="shaped"`, the shooter also gets `shaped_scale` (default 0.01) times the seed
paper's Table II points for every shot (own ball +50, opponent ball -20, legal 8 +100,
illegal 8 -200, cue -100, cue and 8 -150, contact or no-rail foul -30, clean miss +10).

## Starting State
`reset(seed=None, options=None)`; options: `group` (`"solid"` | `"stripe"`, player_0's
group, default solid) and `layout` (`{ball_id: (x, y)}` in metres, balls not named are
pocketed; overlapping or off-table positions raise `ValueError`).

## Episode End
1. Termination: the 8 is pocketed (legal: the shooter wins; early: it loses), or the
   cue ball and the 8 drop together (the shooter loses).
2. Termination: the 60th shot is played: fewer own-group balls left wins, equal is a
   draw.
No truncation under the classroom rules.

## Rules (classroom)
See `pool_marl.rules.classroom`: a foul (cue pocketed, no contact, wrong first ball,
no pocket and no rail) restores the table and passes the turn; no ball in hand. A
simulation that raises is a void shot (foul `sim_error`); a shot is capped at
`max_events` pooltool events (default 5000, deterministic) and judged where its balls
stopped.

## Infos
`infos[agent]["shot"]`: the last shot's judged outcome in plain types: shooter, action
played, first contact, pocketed `[ball, pocket]`, fouls, keeps_turn, end, winner,
shot_count, n_events, capped, error.

## Arguments
| Parameter      | Type                      | Default       | Description |
|----------------|---------------------------|---------------|-------------|
| `noise`        | bool, float, dict         | `True`        | Table I noise; a float scales it, `{field: sigma}` sets fields |
| `rules`        | str or Ruleset            | `"classroom"` | the ruleset |
| `reward`       | `"terminal"` / `"shaped"` | `"terminal"`  | opt-in per-shot shaped reward |
| `shaped_scale` | float                     | `0.01`        | points to reward |
| `max_events`   | int                       | `5000`        | pooltool event cap per shot |
| `render_mode`  | `None` / `"ansi"` / `"rgb_array"` | `None` | text summary / top-down table image (uint8 HxWx3) with the last shot's paths; `"human"` (no window here) warns and renders nothing |

## Version History
* v0: initial release (classroom rules, Table I noise, 52-value observation).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from gymnasium.utils import EzPickle, seeding
from pettingzoo import AECEnv
from pettingzoo.utils import wrappers

from pool_marl import observation as obs_codec
from pool_marl.noise import NoiseModel
from pool_marl.physics import MAX_EVENTS, simulate
from pool_marl.rewards import NEW_AGENT
from pool_marl.rules import Ruleset, ShotOutcome, get_ruleset
from pool_marl.table_state import TableState

AGENTS = ["player_0", "player_1"]
_KNOWN_OPTIONS = {"group", "target_ball", "layout"}


def env(**kwargs: Any) -> AECEnv:
    """The environment with PettingZoo's order enforcing, clipping out-of-range actions."""
    kwargs.setdefault("clip_actions", True)
    return wrappers.OrderEnforcingWrapper(raw_env(**kwargs))


class raw_env(AECEnv, EzPickle):
    """Two-player 8-ball (see the module docstring). Out-of-range actions raise."""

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
        noise: bool | float | dict = True,
        rules: str | Ruleset = "classroom",
        reward: str = "terminal",
        shaped_scale: float = 0.01,
        max_events: int = MAX_EVENTS,
        clip_actions: bool = False,
    ):
        EzPickle.__init__(self, render_mode, noise=noise, rules=rules, reward=reward,
                          shaped_scale=shaped_scale, max_events=max_events,
                          clip_actions=clip_actions)
        super().__init__()
        if render_mode == "human":
            # No window: pooltool's viewer needs a display and our users run headless.
            # Accepted (so generic tools such as PettingZoo's render_test can probe the
            # environment) but it renders nothing; use "rgb_array" or "ansi".
            warnings.warn('render_mode="human" is not supported (headless); rendering is off', stacklevel=2)
            render_mode = None
        elif render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} not in {self.metadata['render_modes']}")
        if reward not in ("terminal", "shaped"):
            raise ValueError(f"reward must be 'terminal' or 'shaped', got {reward!r}")
        self.render_mode = render_mode
        self.rules = get_ruleset(rules)
        self.noise = NoiseModel.from_spec(noise)
        self.reward_mode = reward
        self.shaped_scale = float(shaped_scale)
        self.max_events = int(max_events)
        self.clip_actions = bool(clip_actions)

        self.possible_agents = list(AGENTS)
        self.agents = []
        self.action_spaces = {a: self.rules.action_space() for a in self.possible_agents}
        obs_space = obs_codec.observation_space(self.rules.max_shots)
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
            raise RuntimeError("call reset() first")
        return self.state_

    def observe(self, agent: str) -> np.ndarray:
        return obs_codec.encode(self.table_state, AGENTS.index(agent))

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        if seed is not None or self.state_ is None:
            self.np_random, _ = seeding.np_random(seed)
        options = dict(options or {})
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
        self.agent_selection = AGENTS[self.state_.shooter]

    def step(self, action: Any) -> None:
        if self.terminations[self.agent_selection] or self.truncations[self.agent_selection]:
            self._was_dead_step(action)
            return
        state, strike = self.rules.prepare(self.table_state, action, clip=self.clip_actions)
        keep = self.render_mode == "rgb_array"  # the image draws the last shot's paths
        result = simulate(state, strike, self.np_random, self.noise, max_events=self.max_events,
                          return_system=keep)
        shot, self.last_system = result if keep else (result, None)
        outcome = self.rules.judge(state, shot)
        self._apply(outcome)

    def _apply(self, outcome: ShotOutcome) -> None:
        self.last_outcome = outcome
        self.state_ = outcome.next_state
        shooter = AGENTS[outcome.shooter]
        self.rewards = {a: 0.0 for a in self.agents}
        if self.reward_mode == "shaped":
            self.rewards[shooter] += self.shaped_scale * NEW_AGENT.score(outcome)
        info = {"shot": outcome.to_info()}
        self.infos = {a: dict(info) for a in self.agents}
        if outcome.done:
            for i, a in enumerate(AGENTS):
                if outcome.winner is not None:
                    self.rewards[a] += 1.0 if i == outcome.winner else -1.0
                self.terminations[a] = True
        self._cumulative_rewards[shooter] = 0.0
        self._accumulate_rewards()
        self.agent_selection = AGENTS[self.state_.shooter]

    def render(self) -> str | np.ndarray | None:
        if self.render_mode is None:
            return None
        if self.render_mode == "rgb_array":
            from pool_marl.render.frame import env_frame

            return env_frame(self.table_state, self.last_outcome, self.last_system)
        from pool_marl.text import describe_table

        return describe_table(self.table_state, self.last_outcome)

    def close(self) -> None:
        pass
