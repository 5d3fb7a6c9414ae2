"""When would ``--sprt`` have stopped a recorded match? No game is played.

For each match folder: the number of games after which the SPRT is decided when the
recorded pairs arrive in game-index order (what ``pool-arena match --sprt`` would have
played with one worker, the seeds being the same), and, as an estimate of the spread
over other seeds, the same over ``--orders`` random orders of the recorded pairs
(a resampling of the match's own pairs with replacement, so it also answers for a
match longer than the record).

    uv run python benchmarks/sprt_on_records.py benchmarks/results/strength/champion_vs_basic_pro --sprt 0,100
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from evaluation.results import load_match  # noqa: E402
from evaluation.sprt import Sprt, pair_counts  # noqa: E402


def stop_in_order(test: Sprt, scores: dict[int, float]) -> tuple[int | None, str | None]:
    """(games, decision) when the pairs arrive in index order; (None, None) if never."""
    seen: dict[int, float] = {}
    for i in sorted(scores):
        seen[i] = scores[i]
        status = test.status(pair_counts(seen))
        if status.decision is not None:
            return status.games, status.decision
    return None, None


def stop_resampled(test: Sprt, pair_scores: np.ndarray, orders: int, seed: int, cap: int = 2000) -> np.ndarray:
    """Games to a decision over ``orders`` sequences of pairs drawn from ``pair_scores``."""
    rng = np.random.default_rng(seed)
    out = np.zeros(orders, dtype=np.int64)
    for k in range(orders):
        counts = np.zeros(5, dtype=np.int64)
        for n in range(1, cap + 1):
            counts[rng.choice(pair_scores)] += 1
            if test.status(counts).decision is not None:
                break
        out[k] = 2 * n
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--sprt", default="0,100")
    ap.add_argument("--orders", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    test = Sprt.from_text(args.sprt)
    print(f"| match | recorded games | agent 0 score | SPRT {test.elo0:g},{test.elo1:g} in game order | "
          f"over {args.orders} resampled orders: games (min / mean / max) |")
    print("|---|---|---|---|---|")
    for folder in args.folders:
        m = load_match(folder)
        scores = {r.index: r.score(r.seat_of(m.config.labels[0])) for r in m.records}
        games, decision = stop_in_order(test, scores)
        pairs = np.array([int(round(2 * (scores[i] + scores[i + 1]))) for i in scores if i % 2 == 0 and i + 1 in scores])
        many = stop_resampled(test, pairs, args.orders, args.seed)
        when = "undecided" if games is None else f"{decision} after {games} games"
        print(f"| {folder.name} | {len(scores)} | {np.mean(list(scores.values())):.3f} | {when} | "
              f"{many.min()} / {many.mean():.1f} / {many.max()} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
