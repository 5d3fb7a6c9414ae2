"""
# Pot task (Gymnasium): one shot at a random table

Each episode is one shot by the learner (seat 0) on a fresh `RandomLayout` table:
reward 1 for a legal pot of an own ball (or the legal 8), else 0; with `position=w`,
`+w` more when, after a legal pot, the next shot has an easy candidate (a slot of
`CandidateShots` with a cut of at most 30 degrees and a clear path to the ball). The
same judge as the game (`pool_marl.simulate_and_judge`).

```python
import gymnasium, pool_marl
from pool_marl.curriculum import LinearSchedule
env = gymnasium.make("pool_marl/PotTask-v0", n=3, noise=LinearSchedule(5000))  # 0 -> the game's noise
```

## Arguments
`n` (own balls, a count or `(lo, hi)`), `opponent_n` (default: 0, none of the other
group), `eight=True`, `noise` (the share of the game's noise played, 0 none to 1 all of
it, or a callable `episode -> share` such as `LinearSchedule`), `position=0.0`,
`observation="canonical"`, `actions="unit"`, `candidates`, `masked_penalty=1.0`,
`config=GameConfig()` (the game, as everywhere: its noise model (Table I by default),
its rules (`"standard"`: the same drill, the table's groups set, no ball in hand; the
observation and action modes of that ruleset) and its event cap; the task draws its
own tables and rewards, so a config with a `layout` or a shaped reward is refused).
As in `eight_ball_v0.env`, the config's fields but `noise` may be given as keywords too
(`rules="standard"`, `max_events=300`), replacing the config's.

## Infos
`potted` (bool), `foul` (str or ""), `own_pocketed` (int), `noise_scale` (float: the share of the game's noise),
`episode` (int, counted from the last seeded reset; it drives the schedule);
`action_mask` (int8, (K,)) and `masked` (bool) in the discrete mode.

## Episode End
Termination after the one shot; no truncation. A masked-out discrete slot is not
played: the table stays, reward `-masked_penalty`, not terminated, `info["masked"]`
True (`env.action_masks()` gives the mask, as in `SingleAgentEnv`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import attrs
import gymnasium as gym
import numpy as np

from pool_marl.config import GameConfig
from pool_marl.curriculum import Count, RandomLayout
from pool_marl.geometry import is_clear
from pool_marl.noise import NoiseModel
from pool_marl.shot import simulate_and_judge
from pool_marl.rules import Ruleset, ShotOutcome
from pool_marl.table_state import BALL_INDEX, CUE, R, Group, TableState
from pool_marl.wrappers.candidates import CandidateShots
from pool_marl.wrappers.view import LearnerView

EASY_CUT = 30.0


def has_easy_shot(state: TableState, rules: Ruleset) -> bool:
    """True when a legal candidate slot needs a cut of at most 30 degrees and the cue
    ball's path to the target is clear of the other balls."""
    easy = CandidateShots(speeds=(1.0,), max_cut=EASY_CUT)
    _, mask = easy.shots(state, rules)
    targets = easy.targets(state)
    legal = set(rules.legal_targets(state))
    cue = state.xy[BALL_INDEX[CUE]]
    others = [i for i in np.flatnonzero(~state.pocketed) if i != BALL_INDEX[CUE]]
    for t, ball in enumerate(targets):
        if ball not in legal or not state.on_table(ball) or not mask[t * 6:(t + 1) * 6].any():
            continue
        rest = state.xy[[i for i in others if i != BALL_INDEX[ball]]]
        if is_clear(cue, state.xy[BALL_INDEX[ball]], rest, 2 * R):
            return True
    return False


class PotTaskEnv(gym.Env):
    """One shot at a random table (see the module docstring)."""

    metadata = {"render_modes": [], "render_fps": 1}

    def __init__(
        self,
        *,
        n: Count = 3,
        opponent_n: Count = 0,
        eight: bool = True,
        noise: float | Callable[[int], float] = 0.0,
        position: float = 0.0,
        observation: str = "canonical",
        actions: str = "unit",
        candidates: CandidateShots | None = None,
        masked_penalty: float = 1.0,
        config: GameConfig | None = None,
        **game: Any,
    ):
        if config is not None and not isinstance(config, GameConfig):
            raise ValueError(f"config: expected a GameConfig, got {type(config).__name__}")
        self.config = attrs.evolve(config or GameConfig(), **game)
        if self.config.layout is not None or self.config.reward != "terminal":
            raise ValueError("config: the pot task draws its own tables and rewards a legal pot; "
                             "give a config without a layout or a shaped reward")
        self.layouts = RandomLayout(n=n, opponent_n=opponent_n, eight=eight)
        if not callable(noise):
            NoiseModel().scaled(float(noise))  # validates
        self.noise = noise
        self.position = float(position)
        self.max_events = self.config.max_events
        self.masked_penalty = float(masked_penalty)
        self.view = LearnerView(observation, actions, candidates or CandidateShots(), self.config.rules)
        self.observation_space = self.view.observation_space()
        self.action_space = self.view.action_space()
        self.episode = 0
        self.state: TableState | None = None

    @property
    def noise_scale(self) -> float:
        """The share of the game's noise the current episode plays (0 none, 1 all)."""
        return float(self.noise(self.episode) if callable(self.noise) else self.noise)

    def _noise(self) -> NoiseModel | None:
        """The current episode's noise: the game's model scaled by :attr:`noise_scale`."""
        return None if self.config.noise is None else self.config.noise.scaled(self.noise_scale)

    def _extra(self, state: TableState, masked: bool = False) -> dict[str, Any]:
        if self.view.actions != "discrete":
            return {}
        return {"action_mask": self.view.mask(state).astype(np.int8), "masked": masked}

    def action_masks(self) -> np.ndarray:
        """The discrete mode's legal-slot mask of the table to shoot, as bools."""
        if self.state is None:
            raise RuntimeError("action_masks() before reset(): call reset() first")
        return self.view.mask(self.state)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:  # a seeded reset restarts the schedule (same seed, same episodes)
            self.episode = 0
        g = Group(str(self.np_random.choice(["solid", "stripe"])))
        groups = (g, g.other)
        self.state = TableState.from_layout(self.layouts(self.np_random, groups), groups=groups,
                                            rules=self.view.rules.name)
        info = {"potted": False, "foul": "", "own_pocketed": 0, "noise_scale": self.noise_scale,
                "episode": self.episode, **self._extra(self.state)}
        return self.view.observe(self.state, 0), info

    def step(self, action: Any):
        shot = self.shot(action)
        return shot if isinstance(shot, tuple) else self.after_shot(simulate_and_judge(**shot))

    def shot(self, action: Any) -> dict[str, Any] | tuple:
        """The step's shot as :func:`pool_marl.simulate_and_judge`'s arguments (a batch
        vector env plays its sub-envs' shots in one call, then :meth:`after_shot`); for a
        masked-out slot, which is never played, already the step's result."""
        if self.state is None:
            raise RuntimeError("step() before reset(): call reset() first")
        if self.view.masked(action, self.state):  # never played: the same table, a penalty
            info = {"potted": False, "foul": "", "own_pocketed": 0, "noise_scale": self.noise_scale,
                    "episode": self.episode, **self._extra(self.state, masked=True)}
            return self.view.observe(self.state, 0), -self.masked_penalty, False, False, info
        return {"state": self.state, "action": self.view.to_action(action, self.state), "rules": self.view.rules,
                "rng": self.np_random, "noise": self._noise(), "max_events": self.max_events}

    def after_shot(self, outcome: ShotOutcome):
        """The rest of ``step`` once its shot is judged: ``(obs, reward, terminated, truncated, info)``."""
        scale = self.noise_scale
        potted = not outcome.fouls and (bool(outcome.own_pocketed) or outcome.winner == 0)
        reward = float(potted)
        if potted and self.position and not outcome.done and has_easy_shot(outcome.next_state, self.view.rules):
            reward += self.position
        final = attrs.evolve(outcome.next_state, shooter=0)
        info = {"potted": potted, "foul": str(outcome.foul or ""), "own_pocketed": len(outcome.own_pocketed),
                "noise_scale": scale, "episode": self.episode, **self._extra(final)}
        self.episode += 1
        self.state = None
        return self.view.observe(final, 0), reward, True, False, info
