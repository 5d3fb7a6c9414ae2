"""How much an ``env.step`` costs beyond pooltool's own ``simulate`` of the same shot.

Plays seeded random-vs-random games (noise on) through ``eight_ball_v0.env()`` and, for
every shot, times the whole ``env.step`` and the time spent inside ``pooltool.simulate``
(a timing wrapper around it). The difference is everything the environment adds:
action validation, noise, building the System from the table state, reading the events,
judging, observations and bookkeeping. Also reports the event counts per shot (what the
default ``max_events`` cap is measured against).

    uv run python benchmarks/env_overhead.py --games 6 --out benchmarks/results/env_overhead.md
    uv run python benchmarks/env_overhead.py --rules standard --games 6 \
        --out benchmarks/results/env_overhead_standard.md

Under standard rules the random player also places the cue ball at a uniform point of
the table whenever it has ball in hand (``env()`` moves it to the nearest legal point,
a cost counted in the overhead) and calls a uniform pocket.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import pool_marl.physics as physics
from pool_marl import eight_ball_v0
from timing import report, timed


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--games", type=int, default=6)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="write the markdown result here")
    p.add_argument("--rules", default="classroom")
    args = p.parse_args(argv)

    inside: list[float] = []
    real_simulate = physics.run_pooltool
    physics.run_pooltool = timed(real_simulate, inside)
    steps, events, capped = [], [], 0
    env = eight_ball_v0.env(rules=args.rules)
    space = env.action_space("player_0")
    dict_space = hasattr(space, "spaces")
    load0 = os.getloadavg()[0]
    for g in range(args.games):
        env.reset(seed=args.seed + g)
        rng = np.random.default_rng(args.seed + g)
        for agent in env.agent_iter():
            _, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            if dict_space:
                action = {"shot": rng.uniform(space["shot"].low, space["shot"].high),
                          "cue": rng.uniform(space["cue"].low, space["cue"].high),
                          "pocket": int(rng.integers(space["pocket"].n))}
            else:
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
        f"Command: `uv run python benchmarks/env_overhead.py --rules {args.rules} --games {args.games} "
        f"--seed {args.seed}` (rules {args.rules})",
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
    return report(lines, args.out)


if __name__ == "__main__":
    raise SystemExit(main())
