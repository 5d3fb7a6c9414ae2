"""Learner throughput on 1 and 2 cores: transitions (recorded positions) and games per
second of expert iteration's self-play stage (:func:`training.expert.selfplay`, the
stage that makes the shipped learned player's data: full games of the search against
itself) with 1 worker and with 2, and ``training.ppo``'s steps per second with
``--num-envs 1`` and ``2`` (from its own run log; needs the ``rl`` extra).

The runs are interleaved (1 core, 2 cores, 1 core, ...) for ``--rounds`` rounds, so every
ratio compares runs under the same load; round ``r`` plays the same seeded games (seed
``--seed + r``) in each. "1 core" is the process's CPU affinity (Linux) set to one core:
the search's batch calls then run on one thread (``--unpinned`` adds 1 worker on every
core, as ``--workers 1`` runs). A self-play sample is the stage as a run calls it, into a
fresh folder: 1 worker plays in this process (warmed by one game first), 2 workers on
expert iteration's spawned pool, started and warmed before the clock (each worker plays
the same first game: its start, which a run pays once a generation, is timed apart). CPU time is this process's and the workers' (PPO:
the learner process's); the load average is recorded at the start and the end.

    uv run --extra rl python benchmarks/learner_throughput.py --out runs/learner_throughput.md
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import platform
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from multiprocessing.pool import Pool
from pathlib import Path
from typing import Any

import attrs

import agents
from pool_marl.cores import usable_cores
from timing import report
from training import expert
from training.eventlog import read_scalars


@attrs.frozen
class Sample:
    """One timed run: its wall and CPU seconds and what it produced."""

    wall_s: float
    cpu_s: float
    transitions: float
    games: int = 0
    played: tuple = ()  # (game, winner, tables) of each game: the same games under either count
    rate: float | None = None  # transitions/s as the run logged it (PPO), else transitions / wall_s

    @property
    def per_second(self) -> float:
        return self.rate if self.rate is not None else self.transitions / self.wall_s


def _cpu() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def timed(fn: Callable[[], tuple[float, int, tuple, float | None]]) -> Sample:
    t0, c0 = time.perf_counter(), _cpu()
    transitions, games, played, rate = fn()
    return Sample(time.perf_counter() - t0, _cpu() - c0, transitions, games, played, rate)


def selfplay_sample(config: expert.ExpertConfig, spec: str, params: dict, pool: Pool | None) -> Sample:
    """Generation 0's self-play stage of ``config`` into a fresh folder: on ``pool``, or in
    this process (1 worker)."""
    with tempfile.TemporaryDirectory() as folder:
        def stage():
            games = expert.selfplay(Path(folder) / "gen_000.jsonl", spec, params,
                                    attrs.evolve(config, workers=1), 0, pool=pool)
            played = tuple((g["game"], g["winner"], len(g["tables"])) for g in games)
            return sum(len(g["tables"]) for g in games), len(games), played, None

        return timed(stage)


def _probe(_: int) -> tuple[int, float]:
    time.sleep(0.05)  # long enough that an idle worker takes the next task
    return os.getpid(), time.process_time()


def on_every_worker(pool: Pool, workers: int, task: Callable, arg: Any = 0) -> dict[int, float]:
    """``task(arg)`` (which answers ``(pid, cpu)``) run until each of the pool's ``workers``
    has answered; the CPU seconds each had used."""
    seen: dict[int, float] = {}
    while len(seen) < workers:
        seen.update(pool.imap_unordered(task, [arg] * (2 * workers), chunksize=1))
    return seen


def worker_cpu(pool: Pool, workers: int) -> float:
    """The CPU seconds the pool's ``workers`` have used so far (a task on each asks)."""
    return sum(on_every_worker(pool, workers, _probe).values())


_WARM: list[int] = []


def _warm(job: tuple) -> tuple[int, float]:
    """A first self-play game in this worker (what this process played before timing:
    the numba caches of the engine and the search loaded, the player's caches filled),
    once a process."""
    if not _WARM:
        expert._selfplay_game(job)
        _WARM.append(1)
    return _probe(0)


def started_pool(workers: int, job: tuple) -> tuple[Pool, float]:
    """Expert iteration's pool of ``workers``, every worker started and warm (it has
    played game ``job`` once, as this process has), and the seconds that took."""
    t0 = time.perf_counter()
    pool = expert.spawn_pool(workers)
    on_every_worker(pool, workers, _warm, job)
    return pool, time.perf_counter() - t0


def ppo_available() -> bool:
    return all(importlib.util.find_spec(m) is not None for m in ("skrl", "jax", "flax"))


def ppo_sample(num_envs: int, steps: int, stage: int, seed: int, pin: bool) -> Sample:
    """A ``training.ppo`` run (its own process, on one core if ``pin``) with ``num_envs``;
    the rate is its steps over its training seconds as its run log has them, after the
    first stage (which pays JAX's compilation)."""
    with tempfile.TemporaryDirectory() as folder:
        def run():
            cmd = [sys.executable, "-m", "training.ppo", "--num-envs", str(num_envs), "--steps", str(steps),
                   "--stage", str(stage), "--seed", str(seed), "--no-progress", "--out", folder]
            with one_core() if pin else contextlib.nullcontext():  # the affinity it starts with
                done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode != 0:
                raise RuntimeError(f"training.ppo failed ({done.returncode}): {done.stderr.strip()[-500:]}")
            logged = [(step, v) for f in sorted((Path(folder) / "tb").iterdir()) for step, tag, v in read_scalars(f)
                      if tag == "time/train_seconds"]
            (s0, t0), (s1, t1) = logged[0], logged[-1]
            return float(s1 - s0), 0, (), (s1 - s0) / (t1 - t0)

        return timed(run)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def table(title: str, unit: str, samples: dict[str, list[Sample]], cpu_note: str) -> list[str]:
    base = statistics.median(s.per_second for s in next(iter(samples.values())))
    lines = [f"### {title}", "",
             f"| run | {unit}/s (median) | rounds | games/s | wall s | CPU s{cpu_note} | CPU / wall | vs the first |",
             "|---|---|---|---|---|---|---|---|"]
    for label, ss in samples.items():
        m = statistics.median(s.per_second for s in ss)
        wall, cpu = sum(s.wall_s for s in ss), sum(s.cpu_s for s in ss)
        games = sum(s.games for s in ss) / wall
        lines.append(f"| {label} | {m:.2f} | {', '.join(f'{s.per_second:.2f}' for s in ss)} | "
                     + (f"{games:.3f}" if games else "-") + f" | {wall:.1f} | {cpu:.1f} | {cpu / wall:.2f} | "
                     f"{m / base:.2f}x |")
    return lines


@contextlib.contextmanager
def one_core() -> Iterator[None]:
    """This process on one core (its CPU affinity) inside the block: the search's batch
    calls then play on one thread (:func:`pool_marl.cores.usable_cores`)."""
    before = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(before)})
    try:
        yield
    finally:
        os.sched_setaffinity(0, before)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=2, help="rounds of every run (default 2)")
    p.add_argument("--games", type=int, default=8, help="self-play games a sample, a multiple of 4 (default 8)")
    p.add_argument("--budget", type=float, default=expert.ExpertConfig().budget,
                   help="the search's simulations a decision (default: expert iteration's)")
    p.add_argument("--player", default=None,
                   help="the self-play player: a checkpoint folder (default: generation 0, the start player)")
    p.add_argument("--ppo-steps", type=int, default=512, help="training.ppo steps a sample (default 512)")
    p.add_argument("--ppo-stage", type=int, default=256,
                   help="its --stage: the first stage is left out; at its default 128 rollouts, a multiple of 256 "
                        "holds whole PPO updates for either count (default 256)")
    p.add_argument("--no-ppo", action="store_true", help="self-play only")
    p.add_argument("--unpinned", action="store_true",
                   help="also 1 worker on every core (its search's batch calls on threads), as --workers 1 runs")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None, help="also write the Markdown table here (default: print only)")
    return p


def main(argv: list[str] | None = None) -> int:
    a = parser().parse_args(argv)
    try:
        if a.rounds < 1:
            raise ValueError(f"--rounds: expected at least 1, got {a.rounds}")
        if a.ppo_stage < 1 or a.ppo_steps < 2 * a.ppo_stage:
            raise ValueError("--ppo-steps must be at least twice --ppo-stage, which must be positive "
                             "(its first stage is left out)")
        config = expert.ExpertConfig(seed=a.seed, games=a.games, budget=a.budget)
        if a.player:
            agents.make(a.player, rules=config.rules)
    except (ValueError, OSError) as e:
        print(f"learner_throughput: {e}", file=sys.stderr)
        return 2
    spec, params = (a.player, {}) if a.player else (config.start, {"budget": config.budget})
    ppo = not a.no_ppo and ppo_available()
    command = "uv run " + ("--extra rl " if ppo else "") + "python benchmarks/learner_throughput.py " \
              + shlex.join(sys.argv[1:] if argv is None else argv)
    loads = [os.getloadavg()]
    warm = (spec, params, config.rules, config.seed, 0)
    expert._selfplay_game(warm)  # this process warm, as after a first game
    modes = [("1 worker, 1 core", 1, True), ("2 workers, 2 cores", 2, False)]
    if a.unpinned:
        modes.append(("1 worker, 2 cores (its search's threads)", 1, False))
    selfplay: dict[str, list[Sample]] = {label: [] for label, _, _ in modes}
    trained: dict[str, list[Sample]] = {f"num_envs {n}, {n} core{'s' * (n > 1)}": [] for n in (1, 2)}
    played, starts = set(), []
    for r in range(a.rounds):
        c = attrs.evolve(config, seed=a.seed + r)
        for label, n, pin in modes:
            pool, started = started_pool(n, warm) if n > 1 else (None, 0.0)
            try:
                before = worker_cpu(pool, n) if pool else 0.0
                with one_core() if pin else contextlib.nullcontext():
                    s = selfplay_sample(c, spec, params, pool)
                if pool is not None:
                    s = attrs.evolve(s, cpu_s=s.cpu_s + worker_cpu(pool, n) - before)
                    starts.append(started)
            finally:
                if pool is not None:
                    pool.terminate()
                    pool.join()
            selfplay[label].append(s)
            played.add((r, s.played))
            print(f"round {r + 1}: self-play, {label}: {s.per_second:.2f} transitions/s, {s.games} games "
                  f"in {s.wall_s:.1f} s (load {os.getloadavg()[0]:.1f})", file=sys.stderr, flush=True)
        for (label, ss), n in zip(trained.items(), (1, 2)) if ppo else ():
            s = ppo_sample(n, a.ppo_steps, a.ppo_stage, a.seed + r, pin=n == 1)
            ss.append(s)
            print(f"round {r + 1}: training.ppo {label}: {s.per_second:.2f} steps/s "
                  f"(load {os.getloadavg()[0]:.1f})", file=sys.stderr, flush=True)
    same = len(played) == a.rounds
    loads.append(os.getloadavg())
    load = ", ".join(f"{x:.2f}" for x in loads[0]) + " at the start; " + ", ".join(f"{x:.2f}" for x in loads[1])
    lines = ["# Learner throughput on 1 and 2 cores", "",
             f"`{command}`", "",
             f"Machine: {os.cpu_count()} cores ({usable_cores()} usable), {cpu_model()}, Python "
             f"{platform.python_version()}. Load average (1, 5, 15 min) {load} at the end. "
             f"{a.rounds} round{'s' * (a.rounds > 1)}, the runs interleaved, the same seeds in a round; "
             "\"1 core\": the process's CPU affinity one core.", "",
             f"Expert iteration's self-play stage (`training.expert.selfplay`): {a.games} full games a sample by "
             f"`{spec}`" + (f" (budget {a.budget:g})" if not a.player else "") + "; a transition is a recorded "
             "position (a table the player decided from, kept with its game's result). 2 workers play on a "
             f"started pool (`training.expert.spawn_pool`), each worker warmed by the game this process played "
             f"first; starting and warming it took {statistics.median(starts):.1f} s (median), which each "
             "generation's self-play pays once. "
             + ("Every run of a round played the same games (winners and positions)."
                if same else "**The runs of a round did not play the same games.**"), "",
             *table("Self-play (expert iteration)", "transitions", selfplay, " (all processes)")]
    if ppo:
        lines += ["", f"`training.ppo --num-envs N --steps {a.ppo_steps} --stage {a.ppo_stage}` (the potting "
                      "task, its default 128 rollouts an update), each in its own process; steps/s is the steps over "
                      "the training seconds of its run log (`time/train_seconds`) after its first stage (JAX's "
                      "compilation); wall time includes starting it. Its CPU "
                      "is the learner process's only: the environments' processes are forked by "
                      "multiprocessing's forkserver, which it does not wait for.", "",
                  *table("PPO (training.ppo)", "steps", trained, " (learner process)")]
    elif not a.no_ppo:
        lines += ["", "`training.ppo --num-envs` not measured: the rl extra is not installed "
                      "(`uv run --extra rl python benchmarks/learner_throughput.py`)."]
    return report(lines, a.out)


if __name__ == "__main__":
    raise SystemExit(main())
