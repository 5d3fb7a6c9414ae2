"""The batch vector env: its sub-envs' shots in one batch call, the transitions of
Gymnasium's SyncVectorEnv over the same envs."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv

import pool_marl.batch as batch
from pool_marl.wrappers.batch_vector import BatchVectorEnv, pot_task_vector
from pool_marl.wrappers.pot_task import PotTaskEnv

KW = {"n": 3, "noise": 1.0, "position": 0.5}


def transitions(envs, steps: int, seed: int):
    actions = np.random.default_rng(seed)
    out = [envs.reset(seed=seed)]
    for _ in range(steps):
        a = actions.uniform(-1, 1, envs.action_space.shape).astype(np.float32)
        out.append(envs.step(a))
    return out


def same(x, y) -> bool:
    if isinstance(x, dict):
        return x.keys() == y.keys() and all(same(x[k], y[k]) for k in x)
    if isinstance(x, (tuple, list)) or (isinstance(x, np.ndarray) and x.dtype == object):
        return len(x) == len(y) and all(same(a, b) for a, b in zip(x, y))
    return np.array_equal(x, y)


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_transitions_equal_sync_vector_env(mode, monkeypatch):
    calls = []
    real = batch.simulate_batch
    monkeypatch.setattr(batch, "simulate_batch", lambda states, *a, **k: calls.append(len(states)) or real(
        states, *a, **k))
    reference = transitions(SyncVectorEnv([lambda: PotTaskEnv(**KW)] * 4, autoreset_mode=mode), 5, seed=3)
    assert not calls  # the sync env plays one shot at a time
    got = transitions(pot_task_vector(4, threads=2, autoreset_mode=mode, **KW), 5, seed=3)
    assert same(got, reference)
    assert calls and max(calls) == 4  # all four sub-envs' shots in one call


def test_sub_envs_without_the_shot_protocol_are_refused():
    import gymnasium

    with pytest.raises(TypeError, match="has no shot"):
        BatchVectorEnv([lambda: gymnasium.make("pool_marl/PotTask-v0")])
