"""How long each player takes to decide the break (the full-rack decision, where a
look-ahead's shots have the most events), against the default decision time limit.

    uv run python benchmarks/break_decision.py --agents new basic_pro basic champion --seeds 4 \
        --out benchmarks/results/break_decision.md

One fresh player per seed decides player_0's break of ``eight_ball_v0.env()`` reset with
that seed (Table I noise on). The table gives each player's median and slowest break
decision and the margin to ``GameSettings``' default ``decision_timeout``; the load
average is printed beside it, since a shared machine slows every player alike.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import agents
from pool_marl import eight_ball_v0
from evaluation.settings import DECISION_TIMEOUT
from timing import report


def break_times(name: str, seeds: range) -> list[float]:
    out = []
    for seed in seeds:
        env = eight_ball_v0.env()
        env.reset(seed=seed)
        player = agents.make(name, seed=seed)
        obs = env.observe("player_0")
        t0 = time.perf_counter()
        player.act(obs)
        out.append(time.perf_counter() - t0)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", nargs="+", default=["new", "basic_pro", "basic", "champion"])
    p.add_argument("--seeds", type=int, default=4, help="break decisions per player (seeds 0..N-1)")
    p.add_argument("--out", default=None, help="Markdown file to write")
    args = p.parse_args(argv)
    break_times(args.agents[0], range(1))  # JIT and caches warm before timing
    load0 = os.getloadavg()
    rows = ["| player | break decisions | median s | max s | default limit / max |", "|---|---|---|---|---|"]
    for name in args.agents:
        ts = break_times(name, range(args.seeds))
        worst = max(ts)
        margin = f"{DECISION_TIMEOUT / worst:.1f}x" if worst >= 0.01 else "- (no search)"
        rows.append(f"| {name} | {len(ts)} | {statistics.median(ts):.2f} | {worst:.2f} | {margin} |")
        print(rows[-1], flush=True)
    load1 = os.getloadavg()
    return report([
        "# Break decision time", "",
        f"Command: `uv run python benchmarks/break_decision.py --agents {' '.join(args.agents)} --seeds {args.seeds}`", "",
        f"Default decision time limit: {DECISION_TIMEOUT:g} s. Load average (1 min) {load0[0]:.1f} at the start, "
        f"{load1[0]:.1f} at the end on {os.cpu_count()} cores (above the core count, the machine was shared "
        "and every time is inflated by about load / cores).", "", *rows], args.out)


if __name__ == "__main__":
    raise SystemExit(main())
