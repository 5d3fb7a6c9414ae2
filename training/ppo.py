"""PPO from skrl (JAX) on the discrete, masked candidate-shot mode (the RL extra).

``python -m training.ppo --steps 30000 --seed 0 --out runs/ppo_pot``
trains a policy on the one-shot potting task (``PotTaskEnv``: 1-7 own balls, 0-7 of the
other group and the 8, Table I execution noise; ``--noise-ramp`` raises it from 0 over a
part of the run instead), with a progress bar. The run's configuration is a
:class:`training.config.TrainConfig` (every field an option, ``--help``), stored as
``OUT/config.json``. Every ``--stage`` steps it writes the checkpoint (a player
directory that ``agents.make`` and ``pool-arena`` load), skrl's agent (``--resume``
continues from it: a pickle, loaded only with the sha256 this module wrote beside it,
or with ``--trust``; see :mod:`training.pickled`), ``curve.csv`` and ``curve.png``
(potting rate over training) and TensorBoard scalars (``OUT/tb``,
:mod:`training.eventlog`). ``--seeds 0,1,2`` trains one run per seed
(``OUT/seed_0`` ...) and plots their curves with a band (``OUT/curves.png``). The
masked policy is skrl's ``CategoricalMixin`` whose logits are set to -1e9 where the
observation's ``action_mask`` is 0 (the mask rides in the flattened observation; see
:func:`split_mask`). With ``--observation shots`` (the default) the policy sees each
candidate's features and scores them with one shared MLP.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import attrs
import gymnasium as gym
import numpy as np

from pool_marl.curriculum import LinearSchedule
from pool_marl.wrappers import PotTaskEnv
from pool_marl.seeding import derive_seed
from evaluation.plot import integer_ticks
from agents.registry import PLAYER_FILE
from training.config import PPO as COMMAND
from training.config import TrainConfig, add_arguments, check_run, prepare_run
from training.eventlog import EventLog
from training.learned import SETTINGS, save_checkpoint
from training.pickled import TRUST_HELP, check_pickle, read_sidecar, write_sidecar
from training.seeds import SEEDS_HELP, planned_runs, plot_seeds

AGENT_FILE = "skrl_agent.pkl"
CURVE = "curve.csv"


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


class VectorEpisodeLog(gym.vector.VectorWrapper):
    """:class:`EpisodeLog` for a vector environment whose sub-environments reset in the
    step that ends them (``AutoresetMode.SAME_STEP``, their last info in
    ``info["final_info"]``): one row per finished episode, stamped with the transitions
    collected so far (every sub-environment's steps)."""

    def __init__(self, env: gym.vector.VectorEnv):
        super().__init__(env)
        self.rows: list[tuple[int, float, float, float]] = []
        self.steps = 0
        self._ret = np.zeros(env.num_envs)

    def step(self, actions):
        obs, r, term, trunc, info = self.env.step(actions)
        self.steps += self.num_envs
        self._ret += np.asarray(r, dtype=np.float64)
        ended = np.flatnonzero(np.logical_or(term, trunc))
        final = info.get("final_info", {})
        for i in ended:
            success = final["potted"][i] if "potted" in final else final.get("result", np.zeros(self.num_envs))[i] == 1
            noise = final["noise_scale"][i] if "noise_scale" in final else 1.0
            self.rows.append((self.steps, float(self._ret[i]), float(success), float(noise)))
            self._ret[i] = 0.0
        return obs, r, term, trunc, info


def vector_envs(factory: Callable[[], gym.Env], n: int) -> gym.Env:
    """``factory``'s environment wrapped in :class:`EpisodeLog` (``n`` 1), or ``n`` of them
    stepping at once in worker processes (``AsyncVectorEnv``, each reset in the step that
    ends it) under :class:`VectorEpisodeLog`. ``factory`` must pickle (e.g. a
    ``functools.partial``)."""
    if n == 1:
        return EpisodeLog(factory())
    return VectorEpisodeLog(gym.vector.AsyncVectorEnv([factory] * n, context="forkserver",
                                                      autoreset_mode=gym.vector.AutoresetMode.SAME_STEP))


def _view(env: gym.Env) -> Any:
    """The adapter's :class:`pool_marl.wrappers.LearnerView` (the first worker's in a vector env)."""
    return env.unwrapped.get_attr("view")[0] if isinstance(env, gym.vector.VectorEnv) else env.unwrapped.view


class PPOLearner:
    """skrl's PPO agent (JAX) learning in one discrete masked adapter, step by step.

    ``learn(steps)`` continues where the last call stopped (the same agent, memory and
    episode), so the self-play loop can snapshot it between generations.

    Args:
        env: a discrete-mode adapter (``actions="discrete"``), ideally wrapped in
            :class:`EpisodeLog`, or a vector environment of them (:func:`vector_envs`:
            each PPO update then takes ``rollouts`` steps of every one); with ``observation="shots"`` the networks score each
            candidate's features with shared weights (see :func:`build_models`).
        config: the run's configuration: the seed (network initialisation, action
            sampling), the hidden sizes and PPO's hyperparameters.
    """

    def __init__(self, env: gym.Env, config: TrainConfig = TrainConfig()):
        require_extra()
        from skrl import config as skrl_config
        from skrl.agents.jax.ppo import PPO, PPO_CFG
        from skrl.envs.wrappers.jax import wrap_env
        from skrl.memories.jax import RandomMemory
        from skrl.utils import set_seed

        skrl_config.jax.backend = "numpy"
        set_seed(config.seed)
        c = self.config = config
        self.env, self.hidden, self.seed = env, tuple(c.hidden), c.seed
        self.view = _view(env)
        self.per_candidate = self.view.observation == "shots"
        self.wrapped = wrap_env(env, wrapper="gymnasium", verbose=False)
        self.num_envs = int(self.wrapped.num_envs)
        obs_space, act_space = self.wrapped.observation_space, self.wrapped.action_space
        models = build_models(obs_space, act_space, c.hidden, self.per_candidate)
        for role, m in models.items():
            m.init_state_dict(role=role)
        self.policy = models["policy"]
        memory = RandomMemory(memory_size=c.rollouts, num_envs=self.num_envs, device=self.wrapped.device)
        cfg = PPO_CFG(rollouts=c.rollouts, learning_epochs=c.epochs, mini_batches=c.mini_batches,
                      discount_factor=c.discount, gae_lambda=c.gae_lambda, learning_rate=c.learning_rate,
                      grad_norm_clip=c.grad_norm_clip, ratio_clip=c.ratio_clip, value_clip=c.value_clip,
                      entropy_loss_scale=c.entropy, value_loss_scale=c.value_loss_scale,
                      experiment={"write_interval": 0, "checkpoint_interval": 0})
        self.agent = PPO(models=models, memory=memory, observation_space=obs_space,
                         action_space=act_space, device=self.wrapped.device, cfg=cfg)
        self.agent.init()
        self.agent.enable_training_mode(True)
        self.timestep = 0
        self._obs = None

    @property
    def transitions(self) -> int:
        """Learner steps so far, every environment's (``timestep``: skrl's, one a vector step)."""
        return self.timestep * self.num_envs

    @classmethod
    def for_selfplay(cls, pool: Any, config: TrainConfig = TrainConfig(), *, trust: bool = False) -> PPOLearner:
        """A learner playing full games (``config.balls`` per group on random tables, 0:
        racks) against ``pool`` (a :class:`training.selfplay.OpponentPool`) under
        ``config.rules``, shaped reward; ``config.init``: a checkpoint directory of this
        module whose networks it starts from (its pickled agent is checked by
        :func:`training.pickled.check_pickle`, ``trust``: not)."""
        from pool_marl.curriculum import RandomLayout
        from pool_marl.wrappers import SingleAgentEnv

        env = SingleAgentEnv(pool, observation=config.observation, actions="discrete",
                             config=attrs.evolve(config.game, reward="shaped"),
                             layouts=RandomLayout(n=config.balls) if config.balls else None)
        env = EpisodeLog(env, on_end=lambda info: pool.record(info["result"]))
        if config.init is not None:
            check_pickle(Path(config.init) / AGENT_FILE, trust=trust)
        learner = cls(env, config)
        if config.init is not None:
            learner.agent.load(str(Path(config.init) / AGENT_FILE))
        return learner

    def losses(self) -> dict[str, float]:
        """skrl's tracked means (policy and value loss, entropy ...) since the last call,
        as ``ppo/<name>`` scalars for the run log."""
        data = self.agent.tracking_data
        out = {"ppo/" + tag.replace(" / ", "/"): float(np.mean(v)) for tag, v in data.items() if len(v)}
        data.clear()
        return out

    def learn(self, steps: int, *, progress: bool = True, total: int | None = None, bar: Any = None) -> None:
        """``steps`` more learner steps (transitions: with ``n`` environments, ``steps / n``
        rounded up of each), PPO updating every ``rollouts`` rounds (``total``: the run's
        transitions; ``bar``: a tqdm bar to advance instead of a new one)."""
        import tqdm

        rounds = -(-steps // self.num_envs)
        total = -(-(total or self.transitions + steps) // self.num_envs)
        if self._obs is None:  # the first game (or the first after a restore): seed the environment
            self.env.reset(seed=self.seed if self.timestep == 0 else derive_seed(self.seed, self.timestep))
            self._obs, _ = self.wrapped.reset()
        own = bar is None
        bar = bar if bar is not None else tqdm.tqdm(total=steps, disable=not progress, file=sys.stderr,
                                                     desc="PPO steps")
        for _ in range(rounds):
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
            bar.update(self.num_envs)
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
        if isinstance(self.env, (EpisodeLog, VectorEpisodeLog)):  # the episodes' steps go on from there
            self.env.steps = self.transitions
        self._obs = None

    def episodes(self) -> list[tuple[int, float, float, float]]:
        """The finished episodes since this learner was made (:class:`EpisodeLog` rows)."""
        return list(getattr(self.env, "rows", []))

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
                "network": "per_candidate" if self.per_candidate else "mlp", "config": self.config.to_dict(),
                "steps_trained": self.transitions, "name": Path(path).name, **settings}
        Path(path).mkdir(parents=True, exist_ok=True)
        self.save_agent(Path(path) / AGENT_FILE)  # before player.json, which marks the checkpoint saved
        return save_checkpoint(path, self.layers(), self.view, meta)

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


def write_outputs(learner: PPOLearner, env: EpisodeLog | VectorEpisodeLog, out: Path, settings: dict[str, Any]) -> None:
    """The checkpoint, skrl's agent (to resume), ``curve.csv`` and ``curve.png``."""
    learner.save(out, settings)
    write_curve(env.rows, out / CURVE, "potted")
    plot_curve(env.rows, out / "curve.png")


def write_curve(rows: Sequence[tuple[int, float, float, float]], path: Path, success: str) -> None:
    """The episodes' ``step, return, <success>, noise_scale`` rows as CSV."""
    with open(path, "w") as f:
        f.write(f"step,return,{success},noise_scale\n")
        f.writelines(f"{s},{r},{int(pt)},{n}\n" for s, r, pt, n in rows)


def stage_scalars(rows: Sequence[tuple[int, float, float, float]], since: int, success: str) -> dict[str, float]:
    """The run log's scalars of the episodes that ended after step ``since``."""
    new = [r for r in rows if r[0] > since]
    if not new:
        return {}
    return {f"train/{success}_rate": float(np.mean([r[2] for r in new])),
            "train/episode_return": float(np.mean([r[1] for r in new])),
            "train/noise_scale": float(new[-1][3]), "train/episodes": float(len(new))}


def train(config: TrainConfig, out: Path, *, resume: bool, trust: bool, progress: bool, command: str) -> str:
    """One run of the potting task into ``out`` (see the module docstring); its summary
    line. ``ValueError`` (one line) for a folder that cannot take the run."""
    prepare_run(out, config, resume=resume, used=(out / PLAYER_FILE).exists())
    if resume:
        check_pickle(out / AGENT_FILE, trust=trust)

    task = {"n": (1, 7), "opponent_n": (0, 7), "observation": config.observation, "actions": "discrete"}
    n = config.num_envs
    ramp = LinearSchedule(int(config.noise_ramp * config.steps / n))  # episodes of each env, 0 -> the game's noise
    env = vector_envs(functools.partial(PotTaskEnv, **task, noise=ramp, config=config.game), n)
    try:
        return _train(config, env, out, resume=resume, trust=trust, progress=progress,
                      settings={"task": f"PotTaskEnv({', '.join(f'{k}={v!r}' for k, v in task.items())})",
                                "game": config.game.to_dict(), "command": command})
    finally:
        env.close()


def _train(config: TrainConfig, env: gym.Env, out: Path, *, resume: bool, trust: bool, progress: bool,
           settings: dict[str, Any]) -> str:
    import tqdm

    learner = PPOLearner(env, config)
    seconds = 0.0
    if resume:
        learner.restore_agent(out / AGENT_FILE, trust=trust)
        env.rows = [r for r in read_curve(out / CURVE) if r[0] <= learner.transitions]
        episodes = len(env.rows) // learner.num_envs  # the noise schedule's count, each env's
        if isinstance(env, gym.vector.VectorEnv):
            env.unwrapped.set_attr("episode", [episodes] * learner.num_envs)
        else:
            env.unwrapped.episode = episodes
        seconds = float(json.loads((out / SETTINGS).read_text()).get("train_seconds", 0.0))
    log = EventLog(out)
    bar = tqdm.tqdm(total=config.steps, initial=learner.transitions, disable=not progress, file=sys.stderr,
                    desc="PPO steps")
    while learner.transitions < config.steps:
        t0 = time.perf_counter()
        since = learner.transitions
        learner.learn(min(config.stage, config.steps - learner.transitions), total=config.steps, bar=bar)
        dt = time.perf_counter() - t0
        seconds += dt
        write_outputs(learner, env, out, {**settings, "train_seconds": round(seconds, 1)})
        log.scalars(learner.transitions, {**stage_scalars(env.rows, since, "potted"), **learner.losses(),
                                          "time/train_seconds": seconds,
                                          "time/steps_per_second": (learner.transitions - since) / max(dt, 1e-9)})
        last = [r[2] for r in env.rows[-1000:]]
        bar.set_postfix_str(f"potted {100 * np.mean(last):.1f}% (last {len(last)})")
    bar.close()
    last = env.rows[-min(1000, len(env.rows)):]
    return (f"{len(env.rows)} shots, {seconds:.0f} s of training; potting rate over the last {len(last)}: "
            f"{100 * np.mean([r[2] for r in last]):.1f}%  -> {out}")


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.ppo", description=__doc__.split("\n\n")[0])
    add_arguments(p, COMMAND)
    p.add_argument("--seeds", help=SEEDS_HELP)
    p.add_argument("--resume", action="store_true",
                   help="continue the run saved in --out with its stored configuration (options given now "
                        "override it; only --steps may change); unpickles its skrl_agent.pkl: runs code stored in it")
    p.add_argument("--trust", action="store_true", help=TRUST_HELP)
    p.add_argument("--out", default="runs/ppo_pot",
                   help="the run folder (default runs/ppo_pot); a fresh run refuses one that holds a run or checkpoint")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    args = sys.argv[1:] if argv is None else list(argv)
    command = "python -m training.ppo " + " ".join(x for x in args if x not in ("--resume", "--trust"))
    out = Path(a.out)
    try:
        runs = planned_runs(a, out)
        for folder, config in runs:  # every folder checked before any training, a foreign pickle first
            if a.resume and (folder / AGENT_FILE).exists():
                check_pickle(folder / AGENT_FILE, trust=a.trust)
            check_run(folder, config, resume=a.resume, used=(folder / PLAYER_FILE).exists())
        require_extra()
        for folder, config in runs:
            print(train(config, folder, resume=a.resume, trust=a.trust, progress=not a.no_progress, command=command))
        if a.seeds:
            path = plot_seeds([f for f, _ in runs], out / "curves.png", "potted",
                              ylabel="potting rate in training (%)", title="PPO on the one-shot potting task")
            print(f"learning curves over seeds {', '.join(str(c.seed) for _, c in runs)} -> {path}")
    except (ValueError, OSError) as e:
        print(f"training.ppo: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
