"""Self-play PPO from RLlib on the two-player game (the rllib extra: Ray's RLlib, torch).

``python -m training.rllib_ppo --iterations 10 --env-runners 1 --out runs/rllib`` trains
one policy for both seats on ``eight_ball_v0.env()`` through RLlib's own
``PettingZooEnv`` (it follows ``agent_selection``, so a player who pots acts again),
prints each iteration's sampled steps, finished games, their length and player_0's mean
return, and saves the algorithm to ``--out``. On a Ray cluster (``ray start --head`` on
one node, ``ray start --address=HEAD:6379`` on the others, this project installed on
each) the same command with ``--address HEAD:6379`` runs its env runners on every node
(each node's workers use the Python that ran ``ray start`` there).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pool_marl import eight_ball_v0
from pool_marl.config import GAME_OPTIONS, GameConfig, add_game_options

# Under `uv run`, Ray would start its workers with `uv run` in a fresh copy of this folder
# (a new environment without the extra, its JIT cache cold); they use this interpreter
# instead. Read when Ray is first imported; set it to 1 to have Ray's behaviour back.
os.environ.setdefault("RAY_ENABLE_UV_RUN_RUNTIME_ENV", "0")

ENV_NAME = "pool_marl_eight_ball"
POLICY = "shooter"


def require_extra() -> None:
    try:
        import ray.rllib  # noqa: F401
        import torch  # noqa: F401
    except ImportError as e:
        raise SystemExit(f"training.rllib_ppo needs the rllib extra ({e.name} missing): uv sync --extra rllib") from e


def make_env(cfg: dict[str, Any]):
    """The AEC game in RLlib's wrapper; ``cfg`` (a ``GameConfig.to_dict()``) goes to ``eight_ball_v0.env``."""
    from ray.rllib.env.wrappers.pettingzoo_env import PettingZooEnv

    return PettingZooEnv(eight_ball_v0.env(**cfg))


def ppo_config(*, batch: int = 2000, env_runners: int = 0, hidden: Sequence[int] = (256, 256),
               seed: int = 0, env_config: dict[str, Any] | None = None):
    """RLlib's ``PPOConfig``: both seats mapped to one policy; ``env_runners=0`` samples
    in this process."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    register_env(ENV_NAME, make_env)
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=dict(env_config or {}))
        .multi_agent(policies={POLICY}, policy_mapping_fn=lambda agent_id, episode, **kw: POLICY)
        # No sample timeout: RLlib drops a batch that takes over 60 s (its default), and
        # 2,000 shots can, on a busy machine.
        .env_runners(num_env_runners=env_runners, rollout_fragment_length="auto", sample_timeout_s=None)
        .training(train_batch_size_per_learner=batch, minibatch_size=min(batch, 128), num_epochs=4)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(hidden)))
        .debugging(seed=seed)
    )


def summary(result: dict[str, Any]) -> str:
    """One iteration: steps sampled, games finished, their mean length and player_0's mean
    return (the game is zero-sum, so the episode return of both seats is 0)."""
    r = result["env_runners"]
    p0 = r.get("agent_episode_returns_mean", {}).get("player_0", float("nan"))
    return (f"env steps {r['num_env_steps_sampled_lifetime']:.0f}, games {r.get('num_episodes_lifetime', 0):.0f}, "
            f"{r.get('episode_len_mean', float('nan')):.1f} shots a game, player_0's mean return {p0:+.2f}")


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.rllib_ppo", description=__doc__.split("\n\n")[0])
    p.add_argument("--iterations", type=int, default=10, help="training iterations (one batch each)")
    p.add_argument("--batch", type=int, default=2000, help="env steps a training iteration")
    p.add_argument("--env-runners", type=int, default=1, help="sampling workers (0: this process)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/rllib")
    p.add_argument("--address", default=os.environ.get("RAY_ADDRESS"),
                   help="a Ray cluster's head, HOST:PORT (default $RAY_ADDRESS; none: a local Ray)")
    add_game_options(p, (*GAME_OPTIONS, "reward", "shaped_scale"))
    a = p.parse_args(argv)
    try:
        game = GameConfig.from_args(a)
    except ValueError as e:
        print(f"training.rllib_ppo: {e}", file=sys.stderr)
        return 2
    require_extra()
    import ray

    if a.address:
        ray.init(address=a.address)  # the cluster's own resources
    else:
        ray.init(num_cpus=max(1, a.env_runners), include_dashboard=False)
    algo = ppo_config(batch=a.batch, env_runners=a.env_runners, seed=a.seed, env_config=game.to_dict()).build_algo()
    try:
        t0 = time.perf_counter()
        for i in range(1, a.iterations + 1):
            print(f"iteration {i}: {summary(algo.train())}, {time.perf_counter() - t0:.0f} s", flush=True)
        out = algo.save_to_path(str(Path(a.out).resolve()))
        print(f"saved -> {out}")
    finally:
        algo.stop()
        ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
