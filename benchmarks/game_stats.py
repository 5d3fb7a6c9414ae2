"""Where a player's games are won and lost: a match folder's records, one player's view.

    uv run python benchmarks/game_stats.py benchmarks/results/strength/champion_vs_basic_pro champion

Per player of the match: results by how the game ended and who made the last shot,
clean pots per shot (an own ball dropped, no foul), fouls by kind, run-outs (a visit
that pots every ball the player still needed, the 8 included, from 3 or more), break
results (the game's first shot, when this player broke), and decision time per game
(the sum of its decisions: median, 95th percentile, max) and per decision (max).
"""

from __future__ import annotations

import argparse
import collections
from pathlib import Path

import numpy as np

from evaluation.records import read_records
from pool_marl import SEATS


def player_stats(records: list[dict], name: str) -> dict:
    ends: collections.Counter = collections.Counter()
    fouls: collections.Counter = collections.Counter()
    breaks: collections.Counter = collections.Counter()
    per_game, per_decision = [], []
    shots = pots = runouts = 0
    for r in records:
        seats = [s for s, p in r["players"].items() if p == name]
        if len(seats) != 1:
            continue
        me = SEATS.index(seats[0])
        result = "draw" if r["winner"] is None else ("win" if r["winner"] == seats[0] else "loss")
        last = r["shots"][-1]["shooter"] if r["shots"] else None
        ends[(result, r["end"], "own shot" if last == me else "opponent's shot")] += 1
        t, visit_start_need, potted_in_visit = 0.0, None, 0
        for k, s in enumerate(r["shots"]):
            if s["shooter"] != me:
                visit_start_need = None
                continue
            t += s["decision_time"]
            per_decision.append(s["decision_time"])
            shots += 1
            clean = bool(s["own_pocketed"]) and not s["fouls"]
            pots += clean
            for f in s["fouls"]:
                fouls[f] += 1
            if k == 0:
                breaks["own ball, keeps table" if s["keeps_turn"] else ("foul" if s["fouls"] else "passes")] += 1
            if visit_start_need is None:
                g = r["groups"][seats[0]]
                own = [b for b in (range(1, 8) if g == "solid" else range(9, 16)) if str(b) in s["after"]]
                visit_start_need, potted_in_visit = len(own) + 1, 0
            potted_in_visit += len(s["own_pocketed"]) + (s["end"] == "eight_legal")
            if s["end"] == "eight_legal" and visit_start_need >= 3 and potted_in_visit >= visit_start_need:
                runouts += 1
        per_game.append(t)
    return {
        "games": len(per_game), "ends": ends, "fouls": fouls, "breaks": breaks,
        "shots": shots, "pots": pots, "runouts": runouts, "per_game": per_game, "per_decision": per_decision,
    }

def render(name: str, st: dict) -> str:
    g = np.asarray(st["per_game"])
    lines = [f"## {name}: {st['games']} games", ""]
    lines.append("| result | how the game ended | last shot by | games |")
    lines.append("|---|---|---|---|")
    for (res, end, by), n in sorted(st["ends"].items()):
        lines.append(f"| {res} | {end} | {by} | {n} |")
    lines += ["", f"Shots {st['shots']}, clean pots {st['pots']} ({st['pots'] / max(st['shots'], 1):.0%} of shots); "
              f"run-outs from 3+ balls: {st['runouts']}; fouls: "
              + (", ".join(f"{k} {v}" for k, v in sorted(st["fouls"].items())) or "none")
              + "; breaks: " + (", ".join(f"{k} {v}" for k, v in sorted(st["breaks"].items())) or "none") + "."]
    if len(g):
        lines.append(f"Decision time per game: median {np.median(g):.1f} s, 95th percentile "
                     f"{np.percentile(g, 95):.1f} s, max {g.max():.1f} s; slowest decision "
                     f"{max(st['per_decision']):.1f} s.")
    return "\n".join(lines) + "\n"

def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", type=Path, help="a match folder (holds games.jsonl)")
    ap.add_argument("players", nargs="*", help="players to report (default: both)")
    args = ap.parse_args(argv)
    records = [r.to_dict() for r in read_records(args.folder / "games.jsonl")]
    names = args.players or sorted({p for r in records for p in r["players"].values()})
    print("\n".join(render(n, player_stats(records, n)) for n in names))

if __name__ == "__main__":
    main()
