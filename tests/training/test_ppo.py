"""The RL extra (skrl on JAX): skipped unless it is installed (``uv sync --extra rl``)."""

import json

import numpy as np
import pytest

pytest.importorskip("skrl")
pytest.importorskip("jax")

import agents  # noqa: E402
from pool_marl import decode_observation  # noqa: E402
from pool_marl.wrappers import PotTaskEnv  # noqa: E402
from training import ppo  # noqa: E402
from training.learned import load_layers  # noqa: E402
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


def test_per_candidate_policy_plays_as_trained(tmp_path):
    """The shots observation: one shared scorer over the candidates' rows; the saved
    player (numpy) picks the skrl policy's most likely legal candidate."""
    env = ppo.EpisodeLog(PotTaskEnv(n=(1, 3), observation="shots", actions="discrete"))
    learner = ppo.PPOLearner(env, seed=1, hidden=(8,), rollouts=16, mini_batches=2, entropy=0.01)
    learner.learn(16, progress=False)
    (w0, _), (w1, b1) = learner.layers()
    assert w0.shape == (12, 8) and w1.shape == (8, 1)  # one row of features in, one logit out
    path = learner.save(tmp_path / "ck", {})
    assert json.loads((path / "settings.json").read_text())["network"] == "per_candidate"
    player = agents.make(str(path), seed=0)
    raw = PotTaskEnv(n=(1, 3), observation="raw", actions="box")
    for seed in range(3):
        obs, _ = raw.reset(seed=seed)
        seen = env.unwrapped.view.observe_raw(obs)
        flat = np.concatenate([seen["action_mask"], seen["observation"]]).astype(np.float32)[None]
        logits = np.asarray(learner.policy.apply(learner.policy.state_dict.params,
                                                 {"observations": flat}, "policy")[0])[0]
        best = int(np.argmax(logits))
        assert seen["action_mask"][best] == 1
        state = decode_observation(obs)
        assert np.allclose(player.act(obs), env.unwrapped.view.to_action(best, state))


def test_a_run_resumes_from_its_stage(tmp_path):
    out = tmp_path / "run"
    common = ["--seed", "3", "--hidden", "8", "--rollouts", "8", "--mini-batches", "1", "--no-progress",
              "--out", str(out)]
    assert ppo.main(["--steps", "16", "--stage", "8", *common]) == 0
    first = json.loads((out / "settings.json").read_text())
    assert first["steps_trained"] == 16 and (out / "curve.png").exists()
    assert ppo.main(["--steps", "24", "--resume", *common]) == 0
    rows = (out / "curve.csv").read_text().splitlines()
    assert len(rows) == 1 + 24 and [int(r.split(",")[0]) for r in rows[1:]] == list(range(1, 25))
    assert json.loads((out / "settings.json").read_text())["steps_trained"] == 24
    # self-play can start from the trained networks
    warm = ppo.PPOLearner.for_selfplay(OpponentPool("latest", seed=0), balls=1, seed=0, hidden=(8,), rollouts=8,
                                       init=out)
    saved = load_layers(out)
    assert all(np.allclose(w, v) for (w, _), (v, _) in zip(warm.layers(), saved))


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


def test_selfplay_with_ppo_resumes_after_its_last_generation(tmp_path):
    layout = {"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.6], "8": [0.7, 1.6]}
    settings = SelfPlaySettings(generations=1, steps=16, games=4, balls=1, seed=2, league_layout=layout)

    def learner(pool):
        return ppo.PPOLearner.for_selfplay(pool, balls=1, seed=2, hidden=(16,), rollouts=8)

    pool = OpponentPool(settings.sampling, seed=0)
    run(settings, learner(pool), pool, tmp_path, echo=lambda s: None)
    assert (tmp_path / "gen_001" / ppo.AGENT_FILE).is_file()  # what a resume continues from
    pool = OpponentPool(settings.sampling, seed=0)
    resumed = learner(pool)
    import attrs

    run(attrs.evolve(settings, generations=2), resumed, pool, tmp_path, echo=lambda s: None, resume=True)
    assert json.loads((tmp_path / "gen_002" / "settings.json").read_text())["steps_trained"] == 32
    assert pool.labels == ["random", "gen_001", "gen_002"]
