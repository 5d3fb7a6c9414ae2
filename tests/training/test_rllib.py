"""RLlib (the rllib extra, with torch): PPO training steps on the two-player game through
RLlib's own PettingZoo wrapper, in this process and with a Ray env runner
(``training.rllib_ppo``). Skipped unless installed (``uv sync --extra rllib``)."""

import numpy as np
import pytest

pytest.importorskip("torch")
from training import rllib_ppo  # noqa: E402  (before Ray: it keeps Ray's workers on this interpreter)

pytest.importorskip("ray.rllib.algorithms.ppo")
import ray  # noqa: E402

STEPS = 256


def weights(algo):
    return [p.detach().numpy().copy() for p in algo.get_module(rllib_ppo.POLICY).parameters()]


def test_ppo_trains_one_step_on_the_aec_game():
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    algo = rllib_ppo.ppo_config(batch=STEPS, hidden=(16,), seed=0).build_algo()
    try:
        before = weights(algo)
        result = algo.train()
        after = weights(algo)
    finally:
        algo.stop()
        ray.shutdown()
    runners = result["env_runners"]
    assert runners["num_env_steps_sampled_lifetime"] >= STEPS
    assert set(runners["num_agent_steps_sampled"]) == {"player_0", "player_1"}  # one policy, both seats
    assert runners["num_episodes"] >= 1  # games end (60 shots at most) within the batch
    assert any(not np.allclose(a, b) for a, b in zip(before, after))  # a real update


def test_the_script_samples_on_a_ray_env_runner_and_saves(tmp_path, capsys):
    out = tmp_path / "algo"
    assert rllib_ppo.main(["--iterations", "1", "--batch", str(STEPS), "--env-runners", "1", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "iteration 1: env steps" in printed and f"saved -> {out}" in printed
    assert any(out.iterdir())
