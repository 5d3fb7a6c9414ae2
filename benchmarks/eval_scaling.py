"""Evaluation throughput: games per hour at 1, 2, ... workers for one pairing.

    uv run python benchmarks/eval_scaling.py --players new basic_pro --games 8 --workers 1 2 \
        --write benchmarks/results/eval_scaling.md

Every worker count plays the same games (same match seed), so the ratio of throughputs
is the speed-up of the pool alone. The worker pool's fork server is started and warmed
first, so it is not charged to the first measurement. The load average before and after
each run is recorded: on a shared machine the figures at more workers are depressed.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from datetime import datetime, timezone

import evaluation
from pool_marl.config import GameConfig


def _load() -> str:
    return " / ".join(f"{x:.2f}" for x in os.getloadavg())


def measure(players: list[str], games: int, workers: int, seed: int) -> dict:
    load_before = _load()
    t0 = time.perf_counter()
    res = evaluation.play_match(*players, games=games, seed=seed, runner=evaluation.Runner(workers=workers))
    wall = time.perf_counter() - t0
    shots = sum(len(r.shots) for r in res.records)
    cpu = sum(r.meta["timing"]["cpu_s"] for r in res.records)
    game_wall = sum(r.meta["timing"]["wall_s"] for r in res.records)
    return {"workers": workers, "games": games, "wall": wall, "games_per_hour": games / wall * 3600,
            "shots": shots, "cpu_per_game": cpu / games, "core_share": cpu / game_wall,
            "load_before": load_before, "load_after": _load(), "win_rate": res.win_rate}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--players", nargs=2, default=["new", "basic_pro"])
    ap.add_argument("--games", type=int, default=8, help="games per worker count (a multiple of 4)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--seed", type=int, default=2024)
    ap.add_argument("--write", default=None, help="append the results to this Markdown file")
    args = ap.parse_args()

    # Start and warm the pool's fork server (paid once per process, not per match).
    tiny = {"cue": (0.5, 0.5), "1": (0.5, 1.2), "9": (0.3, 1.5), "8": (0.7, 1.6)}
    evaluation.play_match("random", "random", games=4, seed=0, runner=evaluation.Runner(workers=max(args.workers)),
                          settings=evaluation.GameSettings(GameConfig(layout=tiny)))

    rows = []
    for w in args.workers:
        row = measure(args.players, args.games, w, args.seed)
        rows.append(row)
        print(f"{w} worker(s): {row['wall']:.1f} s, {row['games_per_hour']:.0f} games/h "
              f"(load {row['load_before']} -> {row['load_after']})", flush=True)
    base = rows[0]["games_per_hour"]
    cmd = (f"uv run python benchmarks/eval_scaling.py --players {' '.join(args.players)} --games {args.games} "
           f"--workers {' '.join(map(str, args.workers))} --seed {args.seed}")
    lines = [
        f"## {' vs '.join(args.players)}, {args.games} games, "
        f"{datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
        "",
        f"Command: `{cmd}`. Machine: {os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}.",
        "",
        "| workers | wall (s) | games/hour | speed-up | shots | CPU s/game | core share per worker "
        "| projected idle speed-up | load avg before (1/5/15 min) | after |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    r0 = rows[0]
    for r in rows:
        # throughput per core actually received, relative to the first row, times the workers
        proj = (r["games_per_hour"] / (r["workers"] * r["core_share"])) / (base / (r0["workers"] * r0["core_share"]))
        proj *= r["workers"] / r0["workers"]
        lines.append(f"| {r['workers']} | {r['wall']:.1f} | {r['games_per_hour']:.0f} | "
                     f"{r['games_per_hour'] / base:.2f}x | {r['shots']} | {r['cpu_per_game']:.2f} | "
                     f"{r['core_share']:.2f} | {proj:.2f}x | {r['load_before']} | {r['load_after']} |")
    lines += ["", "CPU s/game: CPU time of a game in its worker. Core share: CPU time / wall time of the "
              "games, i.e. how much of a core each worker actually got (1.00 on an idle machine). "
              "Projected idle speed-up: the measured speed-up rescaled as if every worker had had a whole "
              "core (an estimate, not a measurement)."]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write:
        with open(args.write, "a", encoding="utf-8") as f:
            f.write("\n" + text)


if __name__ == "__main__":
    main()
