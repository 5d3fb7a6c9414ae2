"""PPO from skrl (JAX) on the discrete, masked candidate-shot mode (the RL extra).

``python -m training.ppo --steps 30000 --seed 0 --out runs/ppo_pot``
trains a policy on the one-shot potting task (``PotTaskEnv``: 1-7 own balls, 0-7 of the
other group and the 8, Table I execution noise; ``--noise-ramp`` raises it from 0 over a
part of the run instead), with a progress bar; every ``--stage`` steps it writes the
checkpoint (a player directory that ``agents.make`` and ``pool-arena`` load), skrl's
agent (``--resume`` continues from it: a pickle, loaded only with the sha256 this module
wrote beside it, or with ``--trust``; see :mod:`training.pickled`), ``curve.csv`` and ``curve.png`` (potting rate
over training). The masked policy is skrl's ``CategoricalMixin`` whose logits are set to
-1e9 where the observation's ``action_mask`` is 0 (the mask rides in the flattened
observation; see :func:`split_mask`). With ``--observation shots`` (the default) the
policy sees each candidate's features and scores them with one shared MLP.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from pool_marl.curriculum import LinearSchedule
from pool_marl.wrappers import PotTaskEnv
from pool_marl.seeding import derive_seed
from evaluation.plot import integer_ticks
from agents.registry import PLAYER_FILE
from training.learned import SETTINGS, save_checkpoint
from training.pickled import TRUST_HELP, check_pickle, read_sidecar, write_sidecar

HIDDEN = (64, 64)
AGENT_FILE = "skrl_agent.pkl"


def require_extra() -> None:
    try:
        import flax  # noqa: F401
        import jax  # noqa: F401
        import skrl  # noqa: F401
    except ImportError as e:
        raise SystemExit(f"training.ppo needs the RL extra ({e.name} missing): uv sync --extra rl") from e


def split_mask(space: gym.spaces.Dict) -> tuple[int, int]:
    """``(mask size, observation size)``: skrl flattens the Dict observation in the
    space's key order, ``action_mask`` then ``observation``."""
    keys = list(space.spaces)
    if keys != ["action_mask", "observation"]:
        raise ValueError(f"expected Dict keys ['action_mask', 'observation'], got {keys}")
    return int(space["action_mask"].shape[0]), int(space["observation"].shape[0])


def build_models(obs_space: gym.spaces.Dict, act_space: gym.spaces.Discrete, hidden: Sequence[int],
                 per_candidate: bool = False) -> dict:
    """skrl's masked categorical policy and a value network (flax).

    ``per_candidate`` (the ``"shots"`` observation: K rows of candidate features): the
    policy scores every row with the same MLP (one logit per candidate, the weights
    shared), and the value network pools the rows' hidden features (mean and max over
    the legal ones). Otherwise both are MLPs on the whole observation."""
    import flax.linen as nn
    import jax.numpy as jnp
    from skrl.models.jax import CategoricalMixin, DeterministicMixin, Model

    k, _ = split_mask(obs_space)
    sizes = tuple(hidden)

    def trunk(x, prefix=""):
        for i, n in enumerate(sizes):
            x = nn.relu(nn.Dense(n, name=f"{prefix}l{i}")(x))
        return x

    def split(inputs):
        x = inputs["observations"]
        mask, obs = x[:, :k], x[:, k:]
        return mask, (obs.reshape(obs.shape[0], k, -1) if per_candidate else obs)

    class Policy(CategoricalMixin, Model):
        def __init__(self, observation_space, action_space, device=None, **kwargs):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device,
                           **kwargs)
            CategoricalMixin.__init__(self, unnormalized_log_prob=True)

        @nn.compact
        def __call__(self, inputs, role):
            mask, obs = split(inputs)
            if per_candidate:
                logits = nn.Dense(1, name=f"l{len(sizes)}")(trunk(obs))[..., 0]
            else:
                logits = nn.Dense(k, name=f"l{len(sizes)}")(trunk(obs))
            return jnp.where(mask > 0.5, logits, -1e9), {}

    class Value(DeterministicMixin, Model):
        def __init__(self, observation_space, action_space, device=None, **kwargs):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device,
                           **kwargs)
            DeterministicMixin.__init__(self)

        @nn.compact
        def __call__(self, inputs, role):
            mask, obs = split(inputs)
            h = trunk(obs)
            if per_candidate:
                legal = (mask > 0.5)[..., None]
                n = jnp.maximum(legal.sum(axis=1), 1.0)
                mean = jnp.where(legal, h, 0.0).sum(axis=1) / n
                top = jnp.where(legal, h, 0.0).max(axis=1)
                h = nn.relu(nn.Dense(sizes[-1], name="pool")(jnp.concatenate([mean, top], axis=-1)))
            return nn.Dense(1, name=f"l{len(sizes)}")(h), {}

    return {"policy": Policy(obs_space, act_space), "value": Value(obs_space, act_space)}


class EpisodeLog(gym.Wrapper):
    """Keeps ``(step, return, success, noise_scale)`` for every finished episode (success:
    ``info["potted"]``, or a won game), and calls ``on_end(info)`` at each episode end."""

    def __init__(self, env: gym.Env, on_end: Callable[[dict], None] | None = None):
        super().__init__(env)
        self.rows: list[tuple[int, float, float, float]] = []
        self.steps = 0
        self.on_end = on_end
        self._ret = 0.0

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self.steps += 1
        self._ret += float(r)
        if term or trunc:
            success = info["potted"] if "potted" in info else info.get("result", 0.0) == 1.0
            self.rows.append((self.steps, self._ret, float(success), float(info.get("noise_scale", 1.0))))
            self._ret = 0.0
            if self.on_end is not None:
                self.on_end(info)
        return obs, r, term, trunc, info


class PPOLearner:
    """skrl's PPO agent (JAX) learning in one discrete masked adapter, step by step.

    ``learn(steps)`` continues where the last call stopped (the same agent, memory and
    episode), so the self-play loop can snapshot it between generations.

    Args:
        env: a discrete-mode adapter (``actions="discrete"``), ideally wrapped in
            :class:`EpisodeLog`; with ``observation="shots"`` the networks score each
            candidate's features with shared weights (see :func:`build_models`).
        seed: skrl's seed (network initialisation, action sampling).
        hidden: hidden layer sizes. rollouts: steps per PPO update, in
            ``mini_batches`` mini-batches for ``epochs`` epochs.
        learning_rate: Adam's step size. entropy: the entropy bonus's scale.
    """

    def __init__(self, env: gym.Env, *, seed: int = 0, hidden: Sequence[int] = HIDDEN, rollouts: int = 64,
                 learning_rate: float = 1e-3, epochs: int = 4, mini_batches: int = 2, entropy: float = 0.0):
        require_extra()
        from skrl import config
        from skrl.agents.jax.ppo import PPO, PPO_CFG
        from skrl.envs.wrappers.jax import wrap_env
        from skrl.memories.jax import RandomMemory
        from skrl.utils import set_seed

        config.jax.backend = "numpy"
        set_seed(seed)
        self.env, self.hidden, self.seed = env, tuple(hidden), seed
        self.per_candidate = env.unwrapped.view.observation == "shots"
        self.hyper = {"rollouts": rollouts, "learning_rate": learning_rate, "epochs": epochs,
                      "mini_batches": mini_batches, "entropy": entropy}
        self.wrapped = wrap_env(env, wrapper="gymnasium", verbose=False)
        models = build_models(env.observation_space, env.action_space, hidden, self.per_candidate)
        for role, m in models.items():
            m.init_state_dict(role=role)
        self.policy = models["policy"]
        memory = RandomMemory(memory_size=rollouts, num_envs=1, device=self.wrapped.device)
        cfg = PPO_CFG(rollouts=rollouts, learning_epochs=epochs, mini_batches=mini_batches, discount_factor=0.99,
                      gae_lambda=0.95, learning_rate=learning_rate, grad_norm_clip=0.5, ratio_clip=0.2,
                      value_clip=0.2, entropy_loss_scale=entropy, value_loss_scale=0.5,
                      experiment={"write_interval": 0, "checkpoint_interval": 0})
        self.agent = PPO(models=models, memory=memory, observation_space=env.observation_space,
                         action_space=env.action_space, device=self.wrapped.device, cfg=cfg)
        self.agent.init()
        self.agent.enable_training_mode(True)
        self.timestep = 0
        self._obs = None

    @classmethod
    def for_selfplay(cls, pool: Any, *, balls: int | None, seed: int, noise: bool | float = True,
                     observation: str = "shots", init: str | Path | None = None, trust: bool = False,
                     **kwargs: Any) -> PPOLearner:
        """A learner playing full games (``balls`` per group on random tables) against
        ``pool`` (a :class:`training.selfplay.OpponentPool`), shaped reward; ``init``: a
        checkpoint directory of this module whose networks it starts from (its pickled
        agent is checked by :func:`training.pickled.check_pickle`, ``trust``: not)."""
        from pool_marl.curriculum import RandomLayout
        from pool_marl.wrappers import SingleAgentEnv

        env = SingleAgentEnv(pool, observation=observation, actions="discrete", reward="shaped", noise=noise,
                             layouts=None if balls is None else RandomLayout(n=balls))
        env = EpisodeLog(env, on_end=lambda info: pool.record(info["result"]))
        if init is not None:
            check_pickle(Path(init) / AGENT_FILE, trust=trust)
        learner = cls(env, seed=seed, **kwargs)
        if init is not None:
            learner.agent.load(str(Path(init) / AGENT_FILE))
        return learner

    def learn(self, steps: int, *, progress: bool = True, total: int | None = None, bar: Any = None) -> None:
        """``steps`` more environment steps, PPO updating every ``rollouts`` steps
        (``bar``: a tqdm bar to advance instead of a new one)."""
        import tqdm

        total = total or self.timestep + steps
        if self._obs is None:  # the first game (or the first after a restore): seed the environment
            self.env.reset(seed=self.seed if self.timestep == 0 else derive_seed(self.seed, self.timestep))
            self._obs, _ = self.wrapped.reset()
        own = bar is None
        bar = bar if bar is not None else tqdm.tqdm(total=steps, disable=not progress, file=sys.stderr,
                                                     desc="PPO steps")
        for _ in range(steps):
            t = self.timestep
            self.agent.pre_interaction(timestep=t, timesteps=total)
            actions, _ = self.agent.act(self._obs, None, timestep=t, timesteps=total)
            nxt, rewards, terminated, truncated, infos = self.wrapped.step(actions)
            self.agent.record_transition(observations=self._obs, states=None, actions=actions, rewards=rewards,
                                         next_observations=nxt, next_states=None, terminated=terminated,
                                         truncated=truncated, infos=infos, timestep=t, timesteps=total)
            self.agent.post_interaction(timestep=t, timesteps=total)
            self.timestep += 1
            if np.any(terminated) or np.any(truncated):
                nxt, _ = self.wrapped.reset()
            self._obs = nxt
            bar.update(1)
        if own:
            bar.close()

    def save_agent(self, path: Path) -> None:
        """skrl's agent (both networks' parameters, pickled) and, beside it, the step
        count and the pickle's sha256, to resume from."""
        self.agent.save(str(path))
        write_sidecar(path, timestep=self.timestep)

    def restore_agent(self, path: Path, *, trust: bool = False) -> None:
        """Continue from :meth:`save_agent`'s files (Adam's moments start afresh; the
        environment is reseeded from the seed and the step count); the pickle is
        checked first (:func:`training.pickled.check_pickle`)."""
        check_pickle(path, trust=trust)
        self.agent.load(str(path))
        self.timestep = int(read_sidecar(path).get("timestep", 0))
        self._obs = None

    def layers(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The policy network's dense layers as numpy (what :class:`LearnedPlayer` runs)."""
        params = self.policy.state_dict.params
        params = params.get("params", params)
        return [(np.asarray(params[f"l{i}"]["kernel"]), np.asarray(params[f"l{i}"]["bias"]))
                for i in range(len(self.hidden) + 1)]

    def save(self, path: Path, settings: dict[str, Any]) -> Path:
        """The current policy as a checkpoint (player directory), with skrl's agent
        beside it (:data:`AGENT_FILE`, what :meth:`restore` continues from)."""
        meta = {"library": "skrl (JAX) PPO", "seed": self.seed, "hidden": list(self.hidden),
                "network": "per_candidate" if self.per_candidate else "mlp", **self.hyper,
                "steps_trained": self.timestep, "name": Path(path).name, **settings}
        Path(path).mkdir(parents=True, exist_ok=True)
        self.save_agent(Path(path) / AGENT_FILE)  # before player.json, which marks the checkpoint saved
        return save_checkpoint(path, self.layers(), self.env.unwrapped.view, meta)

    def restore(self, path: Path) -> None:
        """Continue from the checkpoint :meth:`save` wrote in ``path``."""
        self.restore_agent(Path(path) / AGENT_FILE)


def plot_curve(rows: Sequence[tuple[int, float, float, float]], path: Path, window: int = 200) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = np.array([r[0] for r in rows])
    potted = np.array([r[2] for r in rows])
    noise = np.array([r[3] for r in rows])
    w = max(1, min(window, len(rows)))
    smooth = np.convolve(potted, np.ones(w) / w, mode="valid")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(steps[w - 1:], 100 * smooth, label=f"potting rate, last {w} shots (%)")
    ax.plot(steps, 100 * noise, "--", color="grey", label="noise scale (% of Table I)")
    integer_ticks(ax.xaxis)
    ax.set_xlabel("training steps (shots)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    ax.set_title("PPO (skrl, JAX) on the one-shot potting task")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def read_curve(path: Path) -> list[tuple[int, float, float, float]]:
    lines = path.read_text().splitlines()[1:]
    return [(int(s), float(r), float(pt), float(n)) for s, r, pt, n in (line.split(",") for line in lines)]


def write_outputs(learner: PPOLearner, env: EpisodeLog, out: Path, settings: dict[str, Any]) -> None:
    """The checkpoint, skrl's agent (to resume), ``curve.csv`` and ``curve.png``."""
    learner.save(out, settings)
    with open(out / "curve.csv", "w") as f:
        f.write("step,return,potted,noise_scale\n")
        f.writelines(f"{s},{r},{int(pt)},{n}\n" for s, r, pt, n in env.rows)
    plot_curve(env.rows, out / "curve.png")


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.ppo", description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=30000, help="training steps in all (one shot each)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--observation", choices=("shots", "canonical"), default="shots",
                   help="shots: each candidate's features, scored with shared weights; canonical: the table")
    p.add_argument("--hidden", type=int, nargs="+", default=[64, 64])
    p.add_argument("--lr", type=float, default=1e-3, help="learning rate")
    p.add_argument("--rollouts", type=int, default=128, help="steps per PPO update")
    p.add_argument("--epochs", type=int, default=4)
    p.add_argument("--mini-batches", type=int, default=4)
    p.add_argument("--entropy", type=float, default=0.01, help="entropy bonus scale")
    p.add_argument("--noise-ramp", type=float, default=0.0,
                   help="fraction of the run over which noise goes 0 -> Table I (0: Table I throughout)")
    p.add_argument("--stage", type=int, default=2500, help="save the checkpoint every this many steps")
    p.add_argument("--resume", action="store_true",
                   help="continue the run saved in --out (unpickles its skrl_agent.pkl: runs code stored in it)")
    p.add_argument("--trust", action="store_true", help=TRUST_HELP)
    p.add_argument("--out", default="runs/ppo_pot",
                   help="the checkpoint folder (default runs/ppo_pot); a fresh run refuses one that holds a checkpoint")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    if not a.resume and (Path(a.out) / PLAYER_FILE).exists():
        print(f"training.ppo: {a.out} already holds a checkpoint: --resume continues it, or choose another --out",
              file=sys.stderr)
        return 2
    if a.resume:
        try:
            check_pickle(Path(a.out) / AGENT_FILE, trust=a.trust)
        except ValueError as e:
            print(f"training.ppo: {e}", file=sys.stderr)
            return 2
    require_extra()
    import tqdm

    out = Path(a.out)
    task = {"n": (1, 7), "opponent_n": (0, 7), "observation": a.observation, "actions": "discrete"}
    env = EpisodeLog(PotTaskEnv(**task, noise=LinearSchedule(int(a.noise_ramp * a.steps))))
    learner = PPOLearner(env, seed=a.seed, hidden=a.hidden, rollouts=a.rollouts, learning_rate=a.lr,
                         epochs=a.epochs, mini_batches=a.mini_batches, entropy=a.entropy)
    seconds = 0.0
    if a.resume:
        learner.restore_agent(out / AGENT_FILE, trust=a.trust)
        env.rows = read_curve(out / "curve.csv")[:learner.timestep]
        env.steps = env.unwrapped.episode = len(env.rows)
        seconds = float(json.loads((out / SETTINGS).read_text()).get("train_seconds", 0.0))
    args = sys.argv[1:] if argv is None else list(argv)
    settings = {"task": f"PotTaskEnv({', '.join(f'{k}={v!r}' for k, v in task.items())})",
                "noise_ramp": a.noise_ramp, "command": "python -m training.ppo " + " ".join(
                    x for x in args if x not in ("--resume", "--trust"))}
    bar = tqdm.tqdm(total=a.steps, initial=learner.timestep, disable=a.no_progress, file=sys.stderr,
                    desc="PPO steps")
    while learner.timestep < a.steps:
        t0 = time.perf_counter()
        learner.learn(min(a.stage, a.steps - learner.timestep), total=a.steps, bar=bar)
        seconds += time.perf_counter() - t0
        write_outputs(learner, env, out, {**settings, "train_seconds": round(seconds, 1)})
        last = [r[2] for r in env.rows[-1000:]]
        bar.set_postfix_str(f"potted {100 * np.mean(last):.1f}% (last {len(last)})")
    bar.close()
    last = env.rows[-min(1000, len(env.rows)):]
    print(f"{len(env.rows)} shots, {seconds:.0f} s of training; potting rate over the last {len(last)}: "
          f"{100 * np.mean([r[2] for r in last]):.1f}%  -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
