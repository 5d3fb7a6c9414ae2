"""Learner steps per second of the single-agent adapter (``pool_marl/EightBall-v0``, a
random learner against the random player): a full rack and 3-ball tables, in one
process, in two lockstep processes (``gymnasium.vector.AsyncVectorEnv``) and in two
free-running processes (``training.collector.AsyncCollector``).

Modes are interleaved (A B C A B C ...) for ``--rounds`` rounds of ``--seconds`` each,
so every ratio compares runs under the same load; the load average is recorded.

    uv run python benchmarks/selfplay_throughput.py --seconds 40 --rounds 2 \\
        --out benchmarks/results/selfplay_throughput.md
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import time
from pathlib import Path

import gymnasium
import numpy as np

import agents  # noqa: F401  (registers the ids with opponents)
from training.collector import AsyncCollector, UniformPolicy

TABLES = {
    "full rack": functools.partial(gymnasium.make, "pool_marl/EightBall-v0", opponent="random", opponent_seed=0),
    "3-ball tables": functools.partial(gymnasium.make, "pool_marl/EightBall3-v0", opponent="random", opponent_seed=0),
}


def one_process(make, seconds: float, seed: int) -> float:
    env = make()
    policy = UniformPolicy(env.action_space, seed)
    obs, _ = env.reset(seed=seed)
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        obs, _, term, trunc, _ = env.step(policy(obs))
        steps += 1
        if term or trunc:
            obs, _ = env.reset()
    return steps / (time.perf_counter() - t0)


def lockstep(make, seconds: float, seed: int) -> float:
    envs = gymnasium.vector.AsyncVectorEnv([make, make])
    try:
        envs.action_space.seed(seed)
        envs.reset(seed=seed)
        envs.step(envs.action_space.sample())  # workers warm
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            envs.step(envs.action_space.sample())  # autoreset: the next step after a game's end resets it
            steps += 2
        return steps / (time.perf_counter() - t0)
    finally:
        envs.close()


def free_running(make, seconds: float, seed: int) -> float:
    space = make().action_space
    with AsyncCollector([make, make], UniformPolicy(space, seed), seed=seed, buffer=64) as c:
        c.collect(2)  # workers warm
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            c.collect(1)
            steps += 1
        return steps / (time.perf_counter() - t0)


MODES = {"1 process": one_process, "2 processes, lockstep": lockstep, "2 processes, async collector": free_running}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=40.0)
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None)
    a = p.parse_args()
    results: dict[tuple[str, str], list[float]] = {}
    loads = [os.getloadavg()[0]]
    for r in range(a.rounds):
        for table, make in TABLES.items():
            for mode, fn in MODES.items():
                sps = fn(make, a.seconds, a.seed + r)
                results.setdefault((table, mode), []).append(sps)
                loads.append(os.getloadavg()[0])
                print(f"round {r + 1}: {table:14s} {mode:30s} {sps:7.2f} steps/s (load {loads[-1]:.1f})", flush=True)
    lines = ["# Self-play throughput: learner steps per second", "",
             f"`uv run python benchmarks/selfplay_throughput.py --seconds {a.seconds:g} --rounds {a.rounds}`; "
             f"{os.cpu_count()} cores; modes interleaved, {a.rounds} rounds of {a.seconds:g} s each; "
             f"1-minute load average {min(loads):.1f} to {max(loads):.1f} during the run "
             + ("(a nearly idle machine)." if max(loads) < os.cpu_count() + 0.5 else
                "(the machine was shared with other jobs, so these are not idle-machine figures)."), "",
             "| tables | mode | steps/s (median of rounds) | rounds | vs 1 process |", "|---|---|---|---|---|"]
    for table in TABLES:
        base = statistics.median(results[(table, "1 process")])
        for mode in MODES:
            v = results[(table, mode)]
            m = statistics.median(v)
            lines.append(f"| {table} | {mode} | {m:.2f} | {', '.join(f'{x:.2f}' for x in v)} | {m / base:.2f}x |")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
