"""Error rates of the match SPRT (evaluation.sprt), by simulation.

Each simulated test plays game pairs until the pentanomial LLR leaves Wald's bounds (or
``--max-pairs`` pairs, then it is undecided). A pair is two games with the seats
swapped; agent 0's expected score per game is the logistic score of the true Elo
difference ``elo``, shifted by ``+-seat`` for the game it breaks / trails (the break
favours the breaker, so the two games of a pair are not alike), with draws at ``draw``
per game. At ``elo = elo0`` the share of tests accepting H1 estimates alpha; at
``elo = elo1`` the share accepting H0 estimates beta.

    uv run python benchmarks/sprt_error_rates.py --runs 10000 --out benchmarks/results/sprt_error_rates.md
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from evaluation.sprt import Sprt, expected_score, llr  # noqa: E402


def game_probs(score: float, draw: float) -> np.ndarray:
    """(loss, draw, win) of a game of expected score ``score`` with draws at ``draw``."""
    win = np.clip(score - draw / 2, 0.0, 1.0 - draw)
    return np.array([1.0 - draw - win, draw, win])


def pair_probs(elo: float, seat: float = 0.1, draw: float = 0.02) -> np.ndarray:
    """The probabilities of the pair scores 0, 1/2, 1, 3/2, 2 (half points)."""
    s = float(expected_score(elo))
    breaks, trails = game_probs(s + seat, draw), game_probs(s - seat, draw)
    out = np.zeros(5)
    for i in range(3):
        for j in range(3):
            out[i + j] += breaks[i] * trails[j]
    return out


def simulate(test: Sprt, elo: float, runs: int, *, seed: int = 0, max_pairs: int = 5000,
             seat: float = 0.1, draw: float = 0.02) -> dict[str, float]:
    """``runs`` independent tests at the true ``elo``: the share accepting H0 and H1,
    the undecided share and the mean and largest number of games a test took."""
    rng = np.random.default_rng(seed)
    probs = pair_probs(elo, seat, draw)
    lower, upper = test.bounds
    counts = np.zeros((runs, 5))
    decision = np.zeros(runs, dtype=np.int8)  # 0 running, -1 H0, +1 H1
    pairs = np.zeros(runs, dtype=np.int64)
    for step in range(1, max_pairs + 1):
        live = np.flatnonzero(decision == 0)
        if not len(live):
            break
        outcome = rng.choice(5, size=len(live), p=probs)
        counts[live, outcome] += 1
        value = llr(counts[live], test.elo0, test.elo1)
        decision[live[value >= upper]] = 1
        decision[live[value <= lower]] = -1
        pairs[live] = step
    return {"elo": elo, "runs": runs, "H0": float(np.mean(decision == -1)), "H1": float(np.mean(decision == 1)),
            "undecided": float(np.mean(decision == 0)), "mean_games": float(2 * pairs.mean()),
            "max_games": int(2 * pairs.max())}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elo0", type=float, default=0.0)
    ap.add_argument("--elo1", type=float, default=100.0)
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--beta", type=float, default=0.05)
    ap.add_argument("--runs", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="also write the table here (Markdown)")
    args = ap.parse_args(argv)
    test = Sprt(args.elo0, args.elo1, args.alpha, args.beta)
    rows = []
    t0 = time.perf_counter()
    for k, elo in enumerate((test.elo0, test.elo1, (test.elo0 + test.elo1) / 2)):
        rows.append(simulate(test, elo, args.runs, seed=args.seed + k))
    seconds = time.perf_counter() - t0
    lines = [f"# SPRT error rates by simulation: [{test.elo0:g}, {test.elo1:g}], alpha {test.alpha:g}, "
             f"beta {test.beta:g}", "",
             "Command: `uv run python benchmarks/sprt_error_rates.py " + " ".join(argv or sys.argv[1:]) + "`", "",
             "Pairs drawn from the pentanomial of two games with the seats swapped (breaker +0.1 expected "
             "score, trailer -0.1, 2 % draws); a test stops when the LLR leaves Wald's bounds "
             f"{tuple(round(b, 3) for b in test.bounds)} (cap 5000 pairs).", "",
             "| true elo | runs | accepted H0 | accepted H1 | undecided | mean games | max games |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['elo']:g} | {r['runs']} | {100 * r['H0']:.2f} % | {100 * r['H1']:.2f} % | "
                     f"{100 * r['undecided']:.2f} % | {r['mean_games']:.1f} | {r['max_games']} |")
    a, b = rows[0]["H1"], rows[1]["H0"]
    lines += ["", f"alpha measured {100 * a:.2f} % (target {100 * test.alpha:g} %), beta measured {100 * b:.2f} % "
              f"(target {100 * test.beta:g} %); {seconds:.0f} s."]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
