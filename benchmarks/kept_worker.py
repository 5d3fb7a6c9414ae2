"""What a game pays for a fresh guarded worker: the Ray backend's old path (a worker,
its imports and its players' zygote started for every game) against a kept worker
(``evaluation.runner.kept_game``, what a Ray task plays on now), interleaved game by
game on the same tasks, with the players isolated as ``pool-arena`` runs them.

    uv run python benchmarks/kept_worker.py --games 8 --out benchmarks/results/kept_worker.md
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import attrs  # noqa: E402

from evaluation import runner  # noqa: E402
from evaluation.config import MatchConfig, PlayerSpec  # noqa: E402
from evaluation.sandbox import Isolation  # noqa: E402
from evaluation.settings import GameSettings  # noqa: E402
from pool_marl.config import GameConfig  # noqa: E402

TINY = {"cue": (0.5, 0.5), "1": (0.5, 1.2), "9": (0.3, 1.5), "8": (0.7, 1.6)}
"""One ball each and the 8: a cheap game, so that what surrounds it shows."""


def fresh(task):
    """The old Ray task: a guarded worker of its own for one game."""
    for _, record in runner._run_guarded(iter([task]), 1):
        return record
    raise AssertionError("no record")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--games", type=int, default=8, help="games each way (a multiple of 4)")
    p.add_argument("--seed", type=int, default=5)
    p.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    a = p.parse_args(argv)
    config = MatchConfig(players=(PlayerSpec("random"), PlayerSpec("random")), games=a.games, seed=a.seed,
                         settings=GameSettings(GameConfig(layout=TINY)))
    tasks = [attrs.evolve(t, isolation=Isolation("auto")) for t in config.tasks("bench")]
    walls: dict[str, list[float]] = {"fresh": [], "kept": []}
    pids: dict[str, set[int]] = {"fresh": set(), "kept": set()}
    try:
        runner.kept_game(tasks[0])  # the kept worker's own start, paid once (not counted)
        for k, task in enumerate(tasks):
            for way in (("fresh", "kept") if k % 2 == 0 else ("kept", "fresh")):  # interleaved, order alternating
                t0 = time.perf_counter()
                record = fresh(task) if way == "fresh" else runner.kept_game(task)
                walls[way].append(time.perf_counter() - t0)
                pids[way].add(record.meta["timing"]["pid"])
    finally:
        runner._drop_kept()
    mean = {w: sum(v) / len(v) for w, v in walls.items()}
    lines = [
        "# A fresh guarded worker per game (the Ray backend before) against a kept one (now)\n",
        f"Command: `uv run python benchmarks/kept_worker.py --games {a.games} --seed {a.seed}` "
        f"(random vs random on a 3-ball table, players isolated as `--isolation auto`; interleaved game by game; "
        f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}, on 2 cores shared with other work).\n",
        "| worker | games | mean wall a game (s) | min | max | worker processes |",
        "|---|---|---|---|---|---|",
    ]
    for w in ("fresh", "kept"):
        lines.append(f"| {w} | {len(walls[w])} | {mean[w]:.2f} | {min(walls[w]):.2f} | {max(walls[w]):.2f} | "
                     f"{len(pids[w])} |")
    lines.append(f"\nA fresh worker costs {mean['fresh'] - mean['kept']:.2f} s a game more "
                 f"({mean['fresh'] / mean['kept']:.1f}x the kept worker's time a game).")
    text = "\n".join(lines)
    print(text)
    if a.out is not None:
        a.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
