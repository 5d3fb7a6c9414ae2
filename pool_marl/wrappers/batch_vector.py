"""A Gymnasium vector env whose sub-envs' shots are played in one batch call.

:class:`BatchVectorEnv` is a ``gymnasium.vector.SyncVectorEnv`` (the same spaces,
seeding, autoreset modes and infos) whose ``step`` asks every sub-env for its shot
(``shot(action)``: :func:`pool_marl.simulate_and_judge`'s arguments), plays them all
through :func:`pool_marl.batch.simulate_batch` on the process's cores, and hands each
sub-env its outcome (``after_shot(outcome)``: the rest of its ``step``). Each sub-env
draws its noise from its own generator, so the transitions are ``SyncVectorEnv``'s.

```python
from pool_marl.wrappers.batch_vector import pot_task_vector
envs = pot_task_vector(8, n=3, noise=1.0)
obs, info = envs.reset(seed=0)
obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
```
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from copy import deepcopy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.vector.utils import concatenate, iterate

from pool_marl import batch
from pool_marl.wrappers.pot_task import PotTaskEnv


class BatchVectorEnv(SyncVectorEnv):
    """``SyncVectorEnv`` over sub-envs with ``shot`` / ``after_shot`` (e.g.
    :class:`~pool_marl.wrappers.pot_task.PotTaskEnv`), their shots in one batch call
    on ``threads`` threads (None: the process's cores; 1: one after the other)."""

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], *, threads: int | None = None,
                 autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, **kwargs: Any):
        super().__init__(env_fns, autoreset_mode=autoreset_mode, **kwargs)
        for env in self.envs:
            if not (callable(getattr(env, "shot", None)) and callable(getattr(env, "after_shot", None))):
                raise TypeError(f"BatchVectorEnv: {type(env).__name__} has no shot(action) / after_shot(outcome) "
                                "(build the env itself, e.g. PotTaskEnv(...), not gymnasium.make's wrapped one)")
        self.threads = batch.thread_count(threads)

    def step(self, actions: Any):
        mode = self.autoreset_mode
        results: list = [None] * self.num_envs  # (obs, reward, terminated, truncated, info) a sub-env
        shots: list[tuple[int, dict]] = []
        for i, action in enumerate(iterate(self.action_space, actions)):
            if mode == AutoresetMode.NEXT_STEP and self._autoreset_envs[i]:
                obs, info = self.envs[i].reset()
                results[i] = (obs, 0.0, False, False, info)
            else:
                shot = self.envs[i].shot(action)
                if isinstance(shot, tuple):  # a masked-out slot: not played, its step's result
                    results[i] = shot
                else:
                    shots.append((i, shot))
        args = [s for _, s in shots]
        outcomes = batch.simulate_batch(
            [a["state"] for a in args], [a["action"] for a in args], rules=[a["rules"] for a in args],
            rng=[a["rng"] for a in args], noise=[a["noise"] for a in args],
            max_events=_one(a["max_events"] for a in args), threads=self.threads)
        infos: dict = {}
        for (i, _), outcome in zip(shots, outcomes):
            results[i] = self.envs[i].after_shot(outcome)
        for i, (obs, reward, terminated, truncated, info) in enumerate(results):
            if mode == AutoresetMode.SAME_STEP and (terminated or truncated):
                infos = self._add_info(infos, {"final_obs": obs, "final_info": info}, i)
                obs, info = self.envs[i].reset()
            self._env_obs[i], self._rewards[i] = obs, reward
            self._terminations[i], self._truncations[i] = terminated, truncated
            infos = self._add_info(infos, info, i)
        self._observations = concatenate(self.single_observation_space, self._env_obs, self._observations)
        self._autoreset_envs = np.logical_or(self._terminations, self._truncations)
        return (deepcopy(self._observations) if self.copy else self._observations, np.copy(self._rewards),
                np.copy(self._terminations), np.copy(self._truncations), infos)


def _one(values) -> int:
    """The sub-envs' common event cap (one cap a batch call)."""
    caps = set(values)
    if len(caps) > 1:
        raise ValueError(f"BatchVectorEnv: the sub-envs' max_events differ ({sorted(caps)})")
    return caps.pop() if caps else 0


def pot_task_vector(num_envs: int, *, threads: int | None = None,
                    autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, **kwargs: Any) -> BatchVectorEnv:
    """``num_envs`` :class:`PotTaskEnv` (``kwargs``: its arguments) in a :class:`BatchVectorEnv`."""
    return BatchVectorEnv([lambda: PotTaskEnv(**kwargs) for _ in range(num_envs)], threads=threads,
                          autoreset_mode=autoreset_mode)
