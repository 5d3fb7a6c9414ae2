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
from training.config import TrainConfig  # noqa: E402
from training.eventlog import read_scalars  # noqa: E402
from training.selfplay import OpponentPool, run  # noqa: E402


def test_ppo_learner_updates_and_saves_a_player(tmp_path):
    env = ppo.EpisodeLog(PotTaskEnv(n=1, observation="canonical", actions="discrete"))
    env.reset(seed=0)
    learner = ppo.PPOLearner(env, TrainConfig(seed=0, hidden=(16,), rollouts=16))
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
    learner = ppo.PPOLearner(env, TrainConfig(seed=1, hidden=(8,), rollouts=16, mini_batches=2))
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
    assert first["config"]["rollouts"] == 8 and first["config"]["entropy"] == 0.01  # the one config's defaults
    stored = json.loads((out / "config.json").read_text())
    assert stored["hidden"] == [8] and stored["steps"] == 16 and stored["stage"] == 8
    logged = read_scalars(next((out / "tb").iterdir()))
    assert [s for s, tag, _ in logged if tag == "train/potted_rate"] == [8, 16]
    assert any(tag.startswith("ppo/Loss") for _, tag, _ in logged)  # skrl's losses reach the run log
    assert ppo.main(["--steps", "16", *common]) == 2  # a rerun refuses the used folder
    assert ppo.main(["--resume", "--steps", "24", "--rollouts", "16", "--no-progress", "--out", str(out)]) == 2
    assert ppo.main(["--resume", "--steps", "24", "--no-progress", "--out", str(out)]) == 0  # the stored config
    rows = (out / "curve.csv").read_text().splitlines()
    assert len(rows) == 1 + 24 and [int(r.split(",")[0]) for r in rows[1:]] == list(range(1, 25))
    assert json.loads((out / "settings.json").read_text())["steps_trained"] == 24
    assert len(list((out / "tb").iterdir())) == 2  # the resumed run's log beside the first
    # self-play can start from the trained networks
    warm = ppo.PPOLearner.for_selfplay(OpponentPool("latest", seed=0), TrainConfig(balls=1, hidden=(8,), rollouts=8,
                                                                                     init=str(out)))
    saved = load_layers(out)
    assert all(np.allclose(w, v) for (w, _), (v, _) in zip(warm.layers(), saved))


def test_seeds_make_one_run_each_and_a_banded_curve(tmp_path, capsys):
    out = tmp_path / "seeds"
    assert ppo.main(["--seeds", "0,1,2", "--steps", "8", "--stage", "8", "--hidden", "4", "--rollouts", "8",
                     "--mini-batches", "1", "--no-progress", "--out", str(out)]) == 0
    for s in (0, 1, 2):
        assert json.loads((out / f"seed_{s}" / "config.json").read_text())["seed"] == s
        assert (out / f"seed_{s}" / "player.json").is_file()
    assert (out / "curves.png").stat().st_size > 0
    head, *rows = (out / "curves.csv").read_text().splitlines()
    assert head == "step,mean_potted,low,high,seed_0,seed_1,seed_2" and len(rows) == 8
    for row in rows:
        step, mean, lo, hi, *each = map(float, row.split(","))
        assert lo <= mean <= hi and min(each) == lo and max(each) == hi
    assert "learning curves over seeds 0, 1, 2" in capsys.readouterr().out


def test_split_mask_rejects_other_layouts():
    import gymnasium

    with pytest.raises(ValueError, match="Dict keys"):
        ppo.split_mask(gymnasium.spaces.Dict({"obs": gymnasium.spaces.Discrete(2)}))


def test_selfplay_with_ppo_trains_and_resumes_after_its_last_generation(tmp_path):
    layout = {"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.6], "8": [0.7, 1.6]}
    config = TrainConfig(steps=16, stage=16, games=4, balls=1, seed=2, league_layout=layout, hidden=(16,), rollouts=8)
    pool = OpponentPool(config.sampling, seed=0)
    history = run(config, ppo.PPOLearner.for_selfplay(pool, config), pool, tmp_path, echo=lambda s: None)
    assert {h.label for h in history} == {"random", "gen_001"}
    assert sum(pool.games) > 2  # the learner's games were counted against the pool
    assert (tmp_path / "gen_001" / ppo.AGENT_FILE).is_file()  # what a resume continues from
    games = (tmp_path / "curve.csv").read_text().splitlines()[1:]
    assert games and all(0 < int(g.split(",")[0]) <= 16 for g in games)
    import attrs

    longer = attrs.evolve(config, steps=32)
    pool = OpponentPool(config.sampling, seed=0)
    run(longer, ppo.PPOLearner.for_selfplay(pool, longer), pool, tmp_path, echo=lambda s: None, resume=True)
    assert json.loads((tmp_path / "gen_002" / "settings.json").read_text())["steps_trained"] == 32
    assert pool.labels == ["random", "gen_001", "gen_002"]
    steps = [int(g.split(",")[0]) for g in (tmp_path / "curve.csv").read_text().splitlines()[1:]]
    assert steps == sorted(steps) and steps[-1] > 16  # the curve goes on after the resume
    tags = {tag for f in (tmp_path / "tb").iterdir() for _, tag, _ in read_scalars(f)}
    assert {"league/gen_002", "train/won_rate"} <= tags


def test_num_envs_collects_from_environments_in_two_processes(tmp_path):
    out = tmp_path / "two"
    common = ["--hidden", "4", "--rollouts", "4", "--mini-batches", "1", "--no-progress", "--out", str(out)]
    assert ppo.main(["--num-envs", "2", "--steps", "16", "--stage", "8", *common]) == 0
    steps = [int(r.split(",")[0]) for r in (out / "curve.csv").read_text().splitlines()[1:]]
    assert steps == [s for k in range(2, 17, 2) for s in (k, k)]  # two one-shot episodes every learner round
    assert json.loads((out / "settings.json").read_text())["steps_trained"] == 16
    logged = read_scalars(next((out / "tb").iterdir()))
    assert [s for s, tag, _ in logged if tag == "time/steps_per_second"] == [8, 16]
    assert ppo.main(["--resume", "--steps", "24", "--no-progress", "--out", str(out)]) == 0
    steps = [int(r.split(",")[0]) for r in (out / "curve.csv").read_text().splitlines()[1:]]
    assert len(steps) == 24 and steps[-1] == 24
    agents.make(str(out), seed=0)
