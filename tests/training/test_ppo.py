"""The RL extra (skrl on JAX): skipped unless it is installed (``uv sync --extra rl``)."""

import json

import numpy as np
import pytest

pytest.importorskip("skrl")
pytest.importorskip("jax")

import agents  # noqa: E402
from pool_marl.wrappers import PotTaskEnv  # noqa: E402
from training import ppo  # noqa: E402
from training.selfplay import OpponentPool, SelfPlaySettings, run  # noqa: E402


def test_ppo_learner_updates_and_saves_a_player(tmp_path):
    env = ppo.EpisodeLog(PotTaskEnv(n=1, observation="canonical", actions="discrete"))
    env.reset(seed=0)
    learner = ppo.PPOLearner(env, seed=0, hidden=(16,), rollouts=16)
    before = [w.copy() for w, _ in learner.layers()]
    learner.learn(32, progress=False)  # two PPO updates
    after = [w for w, _ in learner.layers()]
    assert any(not np.allclose(a, b) for a, b in zip(before, after))
    assert len(env.rows) == 32  # one shot an episode
    path = learner.save(tmp_path / "ck", {"note": "test"})
    meta = json.loads((path / "settings.json").read_text())
    assert meta["steps_trained"] == 32 and meta["library"].startswith("skrl")
    player = agents.make(str(path), seed=0)
    obs, _ = PotTaskEnv(n=2, observation="raw", actions="box").reset(seed=3)
    assert player.act(obs).shape == (5,)


def test_split_mask_rejects_other_layouts():
    import gymnasium

    with pytest.raises(ValueError, match="Dict keys"):
        ppo.split_mask(gymnasium.spaces.Dict({"obs": gymnasium.spaces.Discrete(2)}))


def test_selfplay_with_ppo_for_one_generation(tmp_path):
    layout = {"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.6], "8": [0.7, 1.6]}
    settings = SelfPlaySettings(generations=1, steps=16, games=4, balls=1, seed=2, league_layout=layout)
    pool = OpponentPool(settings.sampling, seed=0)
    learner = ppo.PPOLearner.for_selfplay(pool, balls=1, seed=2, hidden=(16,), rollouts=8)
    history = run(settings, learner, pool, tmp_path, echo=lambda s: None)
    assert {h.label for h in history} == {"random", "gen_001"}
    assert sum(pool.games) > 2  # the learner's games were counted against the pool
