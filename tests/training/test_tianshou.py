"""Tianshou (the tianshou extra, with torch): a PPO rollout and update on the Gymnasium
adapter in Tianshou's own vector environment and collector. Skipped unless installed
(``uv sync --extra tianshou``).

Tianshou's ``PettingZooEnv`` wraps the AEC game, but its collector stacks every step's
``info`` into the replay buffer, and the game's ``info["shot"]`` holds lists whose length
varies (``pocketed``), which the buffer refuses; the Gymnasium adapter's infos are
vector-safe by design.
"""

import gymnasium
import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("tianshou")

from tianshou.algorithm import PPO  # noqa: E402
from tianshou.algorithm.modelfree.reinforce import ProbabilisticActorPolicy  # noqa: E402
from tianshou.algorithm.optim import AdamOptimizerFactory  # noqa: E402
from tianshou.data import Collector, VectorReplayBuffer  # noqa: E402
from tianshou.env import DummyVectorEnv  # noqa: E402
from tianshou.utils.net.common import Net  # noqa: E402
from tianshou.utils.net.continuous import ContinuousActorProbabilistic, ContinuousCritic  # noqa: E402
from tianshou.utils.torch_utils import policy_within_training_step  # noqa: E402

import agents  # noqa: E402,F401  (registers the Gymnasium ids with opponents)

STEPS = 256


def gaussian(loc_scale):
    loc, scale = loc_scale
    return torch.distributions.Independent(torch.distributions.Normal(loc, scale), 1)


def make_env():
    return gymnasium.make("pool_marl/EightBall-v0", opponent="random", observation="canonical", actions="unit")


def ppo_for(env: gymnasium.Env) -> PPO:
    """PPO with a Gaussian actor over the five unit shot numbers."""
    obs_shape, act = env.observation_space.shape, env.action_space
    actor = ContinuousActorProbabilistic(preprocess_net=Net(state_shape=obs_shape, hidden_sizes=[16]),
                                         action_shape=act.shape, unbounded=True)
    critic = ContinuousCritic(preprocess_net=Net(state_shape=obs_shape, hidden_sizes=[16]))
    policy = ProbabilisticActorPolicy(actor=actor, dist_fn=gaussian, action_space=act,
                                      observation_space=env.observation_space,
                                      action_scaling=False)  # the adapter's actions are already [-1, 1]
    return PPO(policy=policy, critic=critic, optim=AdamOptimizerFactory(lr=1e-3))


def test_ppo_collects_and_updates_on_the_gymnasium_adapter():
    torch.manual_seed(0)
    envs = DummyVectorEnv([make_env for _ in range(2)])
    envs.seed(0)
    ppo = ppo_for(make_env())
    buffer = VectorReplayBuffer(STEPS, len(envs))
    collector = Collector(ppo, envs, buffer)
    collector.reset()
    stats = collector.collect(n_step=STEPS)
    assert stats.n_collected_steps >= STEPS
    assert stats.n_collected_episodes >= 1  # full games against random end within the rollout
    assert np.isin(buffer.rew[: len(buffer)], (-1.0, 0.0, 1.0)).all()  # terminal rewards, opponent's summed in
    assert buffer.info.opponent_shots[: len(buffer)].sum() > 0  # the opponent played inside step

    before = [p.detach().clone() for p in ppo.parameters()]
    with policy_within_training_step(ppo.policy):  # what Tianshou's trainer does around an update
        ppo.update(buffer=buffer, batch_size=64, repeat=1)
    assert any(not torch.equal(a, b) for a, b in zip(before, ppo.parameters()))  # a real update
