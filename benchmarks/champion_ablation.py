"""The champion's ablation: each ingredient off in turn, a match against BasicAgentPro.

    uv run python benchmarks/champion_ablation.py            # print the commands
    uv run python benchmarks/champion_ablation.py --run      # play them, one after the other

Each variant is a registered name (``agents.registry.VARIANTS``: ``champion-no-book``,
``champion-no-position``, ...), so a match is an ordinary ``pool-arena match`` with the
protocol of the champion's own matches (seed 2026, one worker, decision limit 300 s)
and its own folder under ``benchmarks/results/strength/``. A match is resumable: the
same command continues an interrupted folder, and a larger ``--games`` extends it. The
champion's own row is the ``champion_vs_basic_pro`` match with the same seed.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys

from agents.registry import VARIANTS

OUT = "benchmarks/results/strength"


def commands(games: int, seed: int, opponent: str) -> list[list[str]]:
    """One ``pool-arena match`` command a variant."""
    return [
        ["uv", "run", "pool-arena", "match", name, opponent, "--games", str(games), "--seed", str(seed),
         "--workers", "1", "--decision-timeout", "300", "--out", f"{OUT}/{name}_vs_{opponent}"]
        for name in sorted(VARIANTS) if VARIANTS[name][0] == "champion"
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--games", type=int, default=80, help="games a variant (a multiple of 4; default 80)")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--opponent", default="basic_pro")
    ap.add_argument("--run", action="store_true", help="play the matches (else print the commands)")
    args = ap.parse_args(argv)
    for cmd in commands(args.games, args.seed, args.opponent):
        print(shlex.join(cmd), flush=True)
        if args.run and subprocess.run(cmd).returncode != 0:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
