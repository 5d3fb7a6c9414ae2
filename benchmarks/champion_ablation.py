"""The champion's ablation: each ingredient off in turn, a match against BasicAgentPro.

    uv run python benchmarks/champion_ablation.py            # print the commands
    uv run python benchmarks/champion_ablation.py --run      # play them into runs/ablation/, one after the other
    uv run python benchmarks/champion_ablation.py --table    # the table of what is recorded

Each variant is a registered name (``agents.registry.VARIANTS``: ``champion-no-book``,
``champion-no-position``, ...), so a match is an ordinary ``pool-arena match`` with the
protocol of the champion's own matches (seed 2026, one worker, decision limit 300 s)
and its own folder under ``--into`` (default ``runs/ablation/``; the recorded matches are
in ``benchmarks/results/strength/``, which only ``--into benchmarks/results/strength``
writes to, resuming them). A match is resumable: the same command continues an
interrupted folder, and a larger ``--games`` extends it. The
champion's own row is the ``champion_vs_basic_pro`` match with the same seed.

``--table`` compares each variant with the champion on the same games: the same match
seed gives game ``i`` the same rack, breaker and noise seed in both matches, so the
champion's row is taken over the games the variant has recorded. *What it adds* is the
champion's win rate minus the variant's on those games, with a 95 % paired bootstrap
interval (10,000 resamples of the games, seed 0). *Lost / won games* count the games
only one of the two won, and *p* is the exact two-sided sign test on them (McNemar's).
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np

from agents.registry import VARIANTS
from evaluation.records import read_records, unique_by_game
from evaluation.stats import wilson
from timing import report

OUT = "benchmarks/results/strength"
"""Where the recorded matches are (what ``--table`` reads and the games each had)."""
INTO = "runs/ablation"
"""Where the commands play by default (ignored by git)."""
ROOT = Path(__file__).resolve().parents[1]


GAMES = 80
"""Games a variant whose folder holds no match yet."""


def recorded_games(folder: Path) -> int | None:
    """The ``--games`` of the match stored in ``folder`` (None: no match there)."""
    try:
        return int(json.loads((folder / "match.json").read_text())["games"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def commands(games: int | None, seed: int, opponent: str, into: str = INTO) -> list[list[str]]:
    """One ``pool-arena match`` command a variant, into a folder under ``into``;
    ``games=None``: the games its recorded match has (so the command reproduces it, or
    resumes it with ``into`` :data:`OUT`), else :data:`GAMES`."""
    out = []
    for name in sorted(VARIANTS):
        if VARIANTS[name][0] != "champion":
            continue
        folder = f"{into}/{name}_vs_{opponent}"
        n = games or recorded_games(ROOT / OUT / f"{name}_vs_{opponent}") or GAMES
        out.append(["uv", "run", "pool-arena", "match", name, opponent, "--games", str(n), "--seed", str(seed),
                    "--workers", "1", "--decision-timeout", "300", "--out", folder])
    return out


def _scores(folder: Path, label: str) -> dict[int, float]:
    """Game index -> the result of ``label`` (1, 0.5, 0) in a match folder's records."""
    return {i: r.score(r.seat_of(label)) for i, r in unique_by_game(read_records(folder)).items()}


def _sign_test(b: int, c: int) -> float:
    """Exact two-sided p-value of ``b`` against ``c`` discordant games (McNemar)."""
    n, k = b + c, min(b, c)
    if n == 0:
        return 1.0
    return min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n)


def table(seed: int, opponent: str, out: str | None) -> int:
    """The ablation table from the recorded folders (see the module docstring)."""
    champion = _scores(Path(OUT) / f"champion_vs_{opponent}", "champion")
    rng = np.random.default_rng(0)
    lines = ["# The champion's ablation", "",
             f"Command: `uv run python benchmarks/champion_ablation.py --table --seed {seed} --opponent {opponent}`. "
             f"Each variant played `pool-arena match <variant> {opponent} --seed {seed} --workers 1 "
             "--decision-timeout 300` (classroom rules, Table I noise); the champion's row is its own match, "
             "over the same games.", "",
             "| variant | games | variant's win rate [95 %] | champion, same games | what it adds [95 %] "
             "| lost / won games | p |", "|---|---|---|---|---|---|---|"]
    for name in sorted(VARIANTS):
        if VARIANTS[name][0] != "champion":
            continue
        folder = Path(OUT) / f"{name}_vs_{opponent}"
        if not (folder / "games.jsonl").is_file():
            lines.append(f"| {name} | 0 | (not played) | | | | |")
            continue
        mine = _scores(folder, name)
        games = sorted(i for i in mine if i in champion)
        v = np.array([mine[i] for i in games])
        c = np.array([champion[i] for i in games])
        n = len(games)
        if not n:
            lines.append(f"| {name} | 0 | (no games) | | | | |")
            continue
        lo, hi = wilson(v.sum(), n)
        boot = rng.integers(0, n, (10_000, n))
        d = (c[boot] - v[boot]).mean(axis=1)
        b, w = int((c > v).sum()), int((v > c).sum())
        lines.append(f"| {name} | {n} | {100 * v.mean():.1f} % [{100 * lo:.1f}, {100 * hi:.1f}] | "
                     f"{100 * c.mean():.1f} % | {100 * (c.mean() - v.mean()):+.1f} points "
                     f"[{100 * np.percentile(d, 2.5):+.1f}, {100 * np.percentile(d, 97.5):+.1f}] | "
                     f"{b} / {w} | {_sign_test(b, w):.2f} |")
    return report(lines, out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--games", type=int, default=None,
                    help=f"games a variant (a multiple of 4; default: what its folder holds, else {GAMES})")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--opponent", default="basic_pro")
    ap.add_argument("--run", action="store_true", help="play the matches (else print the commands)")
    ap.add_argument("--into", default=INTO,
                    help=f"the folder the matches go under (default {INTO}; {OUT}: the recorded ones, resumed)")
    ap.add_argument("--table", action="store_true", help="print the table of the recorded matches")
    ap.add_argument("--out", help="with --table: also write it here (Markdown)")
    args = ap.parse_args(argv)
    if args.table:
        return table(args.seed, args.opponent, args.out)
    for cmd in commands(args.games, args.seed, args.opponent, args.into):
        print(shlex.join(cmd), flush=True)
        if args.run and subprocess.run(cmd).returncode != 0:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
