"""The asynchronous collector: transitions from every worker, policy updates, clean stop."""

import functools

import gymnasium
import numpy as np
import pytest

import pool_marl  # noqa: F401  (registers the ids)

from training.collector import AsyncCollector, UniformPolicy

make_env = functools.partial(gymnasium.make, "pool_marl/PotTask-v0", n=1, opponent_n=0)


class Fixed:
    """Always the same shot (picklable)."""

    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)

    def __call__(self, observation):
        return self.action


def test_collector_gathers_from_both_workers_and_switches_policy():
    space = make_env().action_space
    with AsyncCollector([make_env, make_env], UniformPolicy(space, seed=1), seed=3, buffer=8, chunk=2) as c:
        first = []
        while {t.worker for t in first} != {0, 1}:  # until both have delivered (collect's timeout bounds it)
            first += c.collect(1)
        assert all(t.terminated and t.observation.shape == (52,) for t in first)  # one shot an episode
        c.set_policy(Fixed(np.zeros(5)))
        later = c.collect(40)
        assert any(t.policy_version == 1 for t in later)
        switched = [t for t in later if t.policy_version == 1]
        assert all(np.array_equal(t.action, np.zeros(5, np.float32)) for t in switched)
    assert all(not p.is_alive() for p in c.procs)


def test_workers_deliver_whole_chunks():
    space = make_env().action_space
    with AsyncCollector([make_env, make_env], UniformPolicy(space, seed=1), seed=3, chunk=4, max_delay=600) as c:
        got = c.collect(16)
    for i in range(0, 16, 4):
        run = got[i:i + 4]
        assert len({t.worker for t in run}) == 1  # a chunk is one worker's four consecutive steps
    for w in (0, 1):
        mine = [t for t in got if t.worker == w]
        assert len(mine) % 4 == 0


def test_bad_chunk_settings_are_refused():
    with pytest.raises(ValueError, match="chunk"):
        AsyncCollector([], UniformPolicy(make_env().action_space), chunk=0)
