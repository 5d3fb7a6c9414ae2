"""Where live ``pool-arena match --sprt`` runs stopped: one row a match folder, read from
its ``summary.json`` (the test's decision, games and pair counts) and records (agent 0's
wins, the players' decision time), as Markdown on stdout. No game is played.

    for S in 1 2 3 4 5 6 7 8 9 10; do
        uv run pool-arena match champion basic_pro --sprt 0,100 --seed $S --workers 1 --out runs/sprt_$S
    done
    uv run python benchmarks/sprt_live.py runs/sprt_{1..10}
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from evaluation.results import load_match  # noqa: E402


def row(folder: Path) -> dict:
    summary = json.loads((folder / "summary.json").read_text())
    test = summary.get("sprt")
    if test is None:
        raise SystemExit(f"{folder}: not a match run with --sprt")
    match = load_match(folder)
    a, b = match.config.labels
    scores = [r.score(r.seat_of(a)) for r in match.records]
    wins, draws = scores.count(1.0), scores.count(0.5)
    decide = {label: 0.0 for label in (a, b)}
    for r in match.records:
        for s in r.shots:
            decide[r.players[s.agent]] += s.decision_time or 0.0
    return {"seed": match.config.seed, "games": test["games"], "decision": test["decision"], "llr": test["llr"],
            "pairs": test["pairs"], "wins": wins, "draws": draws, "losses": len(match.records) - wins - draws,
            "decide": decide, "recorded": len(match.records), "labels": (a, b),
            "wall": sum(r.meta.get("timing", {}).get("wall_s", 0.0) for r in match.records),
            "test": (test["elo0"], test["elo1"], test["alpha"], test["beta"]), "cap": match.config.games}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folders", nargs="+", type=Path, help="match folders played with --sprt")
    args = p.parse_args(argv)
    rows = sorted((row(f) for f in args.folders), key=lambda r: r["seed"])
    a, b = rows[0]["labels"]
    elo0, elo1, alpha, beta = rows[0]["test"]
    print(f"| seed | games to decision | decision | LLR | pairs scoring 0 / 1/2 / 1 / 3/2 / 2 | {a} W-D-L | "
          f"decision time {a} / {b} (s) | games' wall time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        d = r["decide"]
        print(f"| {r['seed']} | {r['games']} | {r['decision'] or 'undecided'} | {r['llr']:.2f} | "
              f"{' / '.join(map(str, r['pairs']))} | {r['wins']}-{r['draws']}-{r['losses']} | "
              f"{d[a]:.0f} / {d[b]:.0f} | {r['wall']:.0f} |")
    games = [r["games"] for r in rows]
    decisions = {k: sum(r["decision"] == k for r in rows) for k in ("H1", "H0", None)}
    print(f"\n{len(rows)} runs of SPRT [{elo0:g}, {elo1:g}] (alpha {alpha:g}, beta {beta:g}, at most {rows[0]['cap']} "
          f"games): games to decision min {min(games)}, mean {sum(games) / len(games):.1f}, max {max(games)} "
          f"(a fixed match: {rows[0]['cap']}); accepted H1 {decisions['H1']}, H0 {decisions['H0']}, "
          f"undecided {decisions[None]}; {sum(r['recorded'] for r in rows)} games recorded in all.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
