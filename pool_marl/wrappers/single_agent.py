"""
# Eight Ball against an opponent (Gymnasium)

`SingleAgentEnv` turns the two-player AEC game into a Gymnasium environment for one
learner: each `step` plays the learner's shot, then every opponent shot until it is the
learner's turn again or the game is over.

```python
import gymnasium, agents
env = gymnasium.make("pool_marl/EightBall-v0", opponent="basic_pro", observation="canonical")
obs, info = env.reset(seed=7)
obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
```

## Description
The opponent is any player object (`act(observation)`, optional `reset(seed)`) or a
plain callable `observation -> action`; it sees the environment's raw observation from
its seat and is reset with a seed drawn from the adapter's generator before each game.
The learner's seat is `seat`: `"alternate"` (0, 1, 0, ... from the last seeded reset),
`0` (it breaks) or `1`. Its group is `group`: `"random"` (drawn each game), `"solid"`
or `"stripe"`. A game the opponent ends before the learner has acted (an 8 on the
break) is dealt again; `info["redeals"]` counts those of the episode.

## Action Space
`actions="box"`: the ruleset's action space (classroom: `V0, phi, theta, a, b`, float64;
standard: its `Dict` of the shot, the cue ball's placement and the call), clipped as
`eight_ball_v0.env()` clips (an illegal placement moved to the nearest legal point);
`"unit"`: `Box(-1, 1, (5,), float32)` mapped linearly onto the box, under the standard
rules `(8,)`: the five numbers, the placement over the ball-in-hand area (kitchen or
table) and the call (see `pool_marl.wrappers.view`); `"discrete"`: `Discrete(K)`
candidate shots (`pool_marl.wrappers.CandidateShots`, K = 144 by default) with a mask;
under ball in hand each candidate places the cue ball, on the 8 it calls its pocket.

A masked-out discrete slot is not played: `step` leaves the game as it was, returns the
same observation, reward `-masked_penalty` (default 1.0, as much as a lost game),
`terminated=truncated=False` and `info["masked"] = True`.

## Observation Space
`observation="raw"`: the environment's float64 vector (52; 55 under the standard rules,
`pool_marl.observation`); `"canonical"`: 52 float32 in [-1, 1] from the learner's seat,
own group first, and under the standard rules the ball-in-hand, kitchen and break flags
(55; `pool_marl.wrappers.canonical`). In the discrete mode the observation is
`{"observation": ..., "action_mask": Box(0, 1, (K,), int8)}`; `action_masks()` gives the
same mask as bools (sb3-contrib's convention). On an env from `gymnasium.make` it is
reachable as `env.action_masks()` (the ids add `pool_marl.wrappers.ActionMasks`, the
outermost wrapper, which forwards it), through any further wrapper as
`env.get_wrapper_attr("action_masks")()`, and on a vector env as
`envs.call("action_masks")`.

An opponent that raises or returns an action the game refuses raises `OpponentError`
(naming the opponent) from `step` or `reset`; the adapter then refuses `step` until the
next `reset` (a learner's own bad action is a `ValueError` and leaves the game as it was).

## Rewards
The learner's rewards from its own shot and from every opponent shot played inside the
step, summed: +1 / -1 at the end (0 for a draw), plus the learner's shaped points with
`reward="shaped"`.

## Starting State
A rack (or `layouts(rng, groups)`, e.g. `pool_marl.curriculum.RandomLayout(n=3)`, a new
table each game), with the opponent's shots played first when the learner trails.

## Episode End
1. Termination: the game ends with a result (8 pocketed, cue and 8; under the classroom
   rules also its 60-shot limit, which decides the game by the balls left).
2. Truncation: the game is cut off without a result (the standard rules' 200-shot
   limit, 0 reward each): `truncated=True, terminated=False`, so a learner bootstraps
   the value of the last observation instead of taking it as an end.

## Infos
Same keys and types at every reset and step (safe for `gymnasium.vector`): `seat`
(int), `redeals` (int), `opponent_shots` (int, played inside this step or reset),
`own_pocketed` (int, by the learner's shot), `foul` (str, the learner's decisive foul
or ""), `shot_count` (int), `end` (str, "" while the game goes on), `winner` (int seat,
-1 none or draw), `result` (float: 1 win, 0.5 draw, 0 loss, -1 while going); in the
discrete mode also `action_mask` (int8, (K,)) and `masked` (bool: the step's slot was masked
out and not played).

## Arguments
`opponent`, `seat="alternate"`, `group="random"`, `observation="raw"`, `actions="box"`,
`candidates=CandidateShots()`, `masked_penalty=1.0`, `layouts=None`, `config=GameConfig()` (the
game: noise, rules, layout, event cap, reward; its fields may also be given as keywords, e.g.
`rules="standard"`, `reward="shaped"`, `noise=False`, as to `eight_ball_v0.env`),
`max_redeals=100`, `render_mode=None | "ansi" | "rgb_array"`.

## Version History
* v0: initial release.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from pool_marl.config import GameConfig
from pool_marl.curriculum import RandomLayout
from pool_marl.envs.eight_ball import raw_env
from pool_marl.rules import ShotOutcome
from pool_marl.table_state import SEATS as AGENTS
from pool_marl.table_state import Group
from pool_marl.wrappers.candidates import CandidateShots
from pool_marl.wrappers.view import LearnerView

Opponent = Any
"""A player object with ``act(observation)`` (and optionally ``reset(seed)``), or a
callable ``observation -> action``."""


def opponent_act(opponent: Opponent) -> Callable[[np.ndarray], Any]:
    """The opponent's decision function (its ``act``, or the callable itself)."""
    act = getattr(opponent, "act", None)
    if callable(act):
        return act
    if callable(opponent):
        return opponent
    raise TypeError(f"opponent must have act(observation) or be callable, got {type(opponent).__name__}")


class OpponentError(RuntimeError):
    """The opponent failed inside ``step`` or ``reset`` (it raised, or returned an action
    the game refuses); the episode is over for the adapter: call ``reset()``."""


def _seat_choice(seat: str | int) -> str | int:
    if seat not in ("alternate", 0, 1):
        raise ValueError(f"seat must be 'alternate', 0 or 1, got {seat!r}")
    return seat


def _group_choice(group: str) -> str:
    if group not in ("random", "solid", "stripe"):
        raise ValueError(f"group must be 'random', 'solid' or 'stripe', got {group!r}")
    return group


def step_info(outcome: ShotOutcome | None, seat: int) -> dict[str, Any]:
    """The outcome fields of the info dict, from the learner's ``seat``."""
    if outcome is None:
        return {"own_pocketed": 0, "foul": "", "shot_count": 0, "end": "", "winner": -1, "result": -1.0}
    mine = outcome.shooter == seat
    result = -1.0
    if outcome.done:
        result = 0.5 if outcome.winner is None else float(outcome.winner == seat)
    return {
        "own_pocketed": len(outcome.own_pocketed) if mine else 0,
        "foul": str(outcome.foul or "") if mine else "",
        "shot_count": int(outcome.next_state.shot_count),
        "end": "" if outcome.end is None else str(outcome.end),
        "winner": -1 if outcome.winner is None else int(outcome.winner),
        "result": result,
    }


class SingleAgentEnv(gym.Env):
    """Eight ball for one learner against an opponent (see the module docstring)."""

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 1}

    def __init__(
        self,
        opponent: Opponent,
        *,
        seat: str | int = "alternate",
        group: str = "random",
        observation: str = "raw",
        actions: str = "box",
        candidates: CandidateShots | None = None,
        masked_penalty: float = 1.0,
        layouts: RandomLayout | Callable | None = None,
        config: GameConfig | None = None,
        max_redeals: int = 100,
        render_mode: str | None = None,
        **game: Any,
    ):
        self.opponent = opponent
        self._opponent_act = opponent_act(opponent)
        self.seat_mode = _seat_choice(seat)
        self.group_mode = _group_choice(group)
        self.layouts = layouts
        self.masked_penalty = float(masked_penalty)
        self.max_redeals = int(max_redeals)
        self.game = raw_env(render_mode, config=config, clip_actions=True, **game)
        self.render_mode = self.game.render_mode
        self.view = LearnerView(observation, actions, candidates or CandidateShots(), self.game.rules)
        self.observation_space = self.view.observation_space()
        self.action_space = self.view.action_space()
        self.seat = 0
        self.total_redeals = 0
        self._games = 0
        self._done = True

    # -- the opponent's turns ----------------------------------------------------------
    def _learner_reward(self) -> float:
        return float(self.game.rewards[AGENTS[self.seat]])

    def _over(self) -> bool:
        return self._terminated() or any(self.game.truncations.values())

    def _terminated(self) -> bool:
        return any(self.game.terminations.values())

    def _play_opponent(self) -> tuple[float, int]:
        """Play the opponent's shots until the learner's turn or the end."""
        reward, shots = 0.0, 0
        while not self._over() and self.game.agent_selection != AGENTS[self.seat]:
            agent = self.game.agent_selection
            try:
                self.game.step(self._opponent_act(self.game.observe(agent)))
            except Exception as e:  # noqa: BLE001 - the opponent's, not the learner's, whatever it was
                self._done = True
                raise OpponentError(f"the opponent ({agent}) failed: {type(e).__name__}: {e}; "
                                    "call reset() to start a new game") from e
            reward += self._learner_reward()
            shots += 1
        return reward, shots

    def _observe(self) -> Any:
        return self.view.observe(self.game.table_state, self.seat)

    def _info(self, outcome: ShotOutcome | None, redeals: int, opponent_shots: int,
              masked: bool = False) -> dict[str, Any]:
        info = {"seat": self.seat, "redeals": redeals, "opponent_shots": opponent_shots,
                **step_info(outcome, self.seat)}
        if self.view.actions == "discrete":
            info["action_mask"] = self.view.mask(self.game.table_state).astype(np.int8)
            info["masked"] = masked
        return info

    # -- Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._done = True  # until this reset completes (an opponent error leaves it so)
        if seed is not None:
            self._games = 0
        self.seat = (self._games % 2) if self.seat_mode == "alternate" else int(self.seat_mode)
        self._games += 1
        redeals = 0
        while True:
            opts = dict(options or {})
            learner_group = (str(self.np_random.choice(["solid", "stripe"])) if self.group_mode == "random"
                             else self.group_mode)
            g = Group(learner_group)
            groups = (g, g.other) if self.seat == 0 else (g.other, g)
            opts.setdefault("group", str(groups[0]))
            if self.layouts is not None and "layout" not in opts:
                opts["layout"] = self.layouts(self.np_random, groups)
            self.game.reset(seed=int(self.np_random.integers(2**31)), options=opts)
            if hasattr(self.opponent, "reset"):
                self.opponent.reset(seed=int(self.np_random.integers(2**31)))
            _, shots = self._play_opponent()
            if not self._over():
                break
            redeals += 1
            self.total_redeals += 1
            if redeals > self.max_redeals:
                raise RuntimeError(f"the opponent ended {redeals} games in a row before the learner could act")
        self._done = False
        return self._observe(), self._info(self.game.last_outcome if shots else None, redeals, shots)

    def step(self, action: Any):
        if self._done:
            raise RuntimeError("step() after the episode ended (or before reset()): call reset() first")
        state = self.game.table_state
        if self.view.masked(action, state):  # never played: the game as it was, a penalty
            info = self._info(None, 0, 0, masked=True)
            info["shot_count"] = int(state.shot_count)
            return self._observe(), -self.masked_penalty, False, False, info
        self.game.step(self.view.to_action(action, state))
        mine = self.game.last_outcome
        reward = self._learner_reward()
        more, shots = self._play_opponent()
        reward += more
        over = self._over()
        terminated = self._terminated()
        self._done = over
        info = self._info(mine, 0, shots)
        if over:  # the game's end, whoever shot last
            info.update({k: v for k, v in step_info(self.game.last_outcome, self.seat).items()
                         if k in ("end", "winner", "result", "shot_count")})
        return self._observe(), reward, terminated, over and not terminated, info

    def action_masks(self) -> np.ndarray:
        """The discrete mode's legal-slot mask, as bools (sb3-contrib's convention;
        through wrappers: ``env.get_wrapper_attr("action_masks")()``)."""
        return self.view.mask(self.game.table_state)

    def render(self):
        return self.game.render()

    def close(self) -> None:
        self.game.close()
