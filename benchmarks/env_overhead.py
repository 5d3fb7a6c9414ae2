"""How much an ``env.step`` costs beyond pooltool's own ``simulate`` of the same shot.

Plays seeded random-vs-random games (noise on) through ``eight_ball_v0.env()`` and, for
every shot, times the whole ``env.step`` and the time spent inside ``pooltool.simulate``
(a timing wrapper around it). The difference is everything the environment adds:
action validation, noise, building the System from the table state, reading the events,
judging, observations and bookkeeping. Also reports the event counts per shot (what the
default ``max_events`` cap is measured against).

    uv run python benchmarks/env_overhead.py --games 6 --out benchmarks/results/env_overhead.md
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import pool_marl.physics as physics
from pool_marl import eight_ball_v0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--games", type=int, default=6)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="write the markdown result here")
    args = p.parse_args(argv)

    inside: list[float] = []
    real_simulate = physics.run_pooltool

    def timed(*a, **kw):
        t0 = time.perf_counter()
        try:
            return real_simulate(*a, **kw)
        finally:
            inside.append(time.perf_counter() - t0)

    physics.run_pooltool = timed
    steps, events, capped = [], [], 0
    env = eight_ball_v0.env()
    space = env.action_space("player_0")
    load0 = os.getloadavg()[0]
    for g in range(args.games):
        env.reset(seed=args.seed + g)
        rng = np.random.default_rng(args.seed + g)
        for agent in env.agent_iter():
            _, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            action = rng.uniform(space.low, space.high)
            t0 = time.perf_counter()
            env.step(action)
            steps.append(time.perf_counter() - t0)
            o = env.unwrapped.last_outcome
            events.append(o.shot.n_events)
            capped += o.shot.capped
    physics.run_pooltool = real_simulate
    steps_a, inside_a, ev = np.array(steps), np.array(inside), np.array(events)
    overhead = steps_a.sum() / inside_a.sum() - 1
    per_shot = (steps_a - inside_a) * 1e3
    lines = [
        "# env.step overhead over pooltool.simulate",
        "",
        f"Command: `uv run python benchmarks/env_overhead.py --games {args.games} --seed {args.seed}`",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {load0:.2f} at start / {os.getloadavg()[0]:.2f} at end; "
        f"Python {platform.python_version()}.",
        "",
        "| measure | value |",
        "|---|---|",
        f"| shots (random players, noise on) | {len(steps)} in {args.games} games |",
        f"| total env.step time | {steps_a.sum():.2f} s |",
        f"| of which inside pooltool.simulate | {inside_a.sum():.2f} s |",
        f"| **overhead (step / simulate - 1)** | **{overhead * 100:.2f} %** |",
        f"| overhead per shot, median / max | {np.median(per_shot):.3f} / {per_shot.max():.3f} ms |",
        f"| simulate per shot, median / p99 / max | {np.median(inside_a) * 1e3:.1f} / "
        f"{np.percentile(inside_a, 99) * 1e3:.1f} / {inside_a.max() * 1e3:.1f} ms |",
        f"| events per shot, median / p99 / max | {np.median(ev):.0f} / {np.percentile(ev, 99):.0f} / {ev.max()} |",
        f"| shots that hit the max_events cap ({physics.MAX_EVENTS}) | {capped} |",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
