"""Search the champion's break offline and write it to ``agents/data/champion_break.json``.

    uv run python benchmarks/champion_break.py --racks 8 --seed 2026

Candidates: the cue ball aimed at the rack's head ball with small angle offsets, at
several speeds, with and without draw / follow. Each is played from seeded racks with
Table I noise, judged by the classroom judge and valued exactly as the champion values a
shot (:meth:`agents.champion.ChampionAgent.value`: the breaker's chance to win after
it). Successive halving: every candidate on ``--racks`` racks, the best third on three
times as many more, the best three on six times as many more; the best mean wins.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents.champion import BREAK_FILE, LOSSES, ChampionAgent
from agents.geometry import aim_phi, distance
from pool_marl import rack, simulate_and_judge
from pool_marl.noise import NoiseModel
from pool_marl.table_state import BALL_INDEX, CUE

SPEEDS = (3.0, 5.5, 7.0, 8.0)
OFFSETS = (-1.5, -0.5, 0.0, 0.5, 1.5)
SPINS = (0.0, -0.3, 0.3)


def head_phi(state) -> float:
    """Aim at the object ball nearest the cue ball (the rack's head ball)."""
    cue = state.xy[BALL_INDEX[CUE]]
    obj = state.xy[1:]
    head = obj[int(np.argmin([distance(cue, p) for p in obj]))]
    return aim_phi(cue, head)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--racks", type=int, default=8, help="racks a candidate in the first round")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--out", type=Path, default=BREAK_FILE)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    judge = ChampionAgent(seed=0, book=False)
    noise = NoiseModel()
    racks = [rack(rng) for _ in range(args.racks * 10)]
    phi0 = float(np.median([head_phi(s) for s in racks]))
    cands = [np.array([v, (phi0 + d) % 360.0, 0.0, 0.0, b]) for v in SPEEDS for d in OFFSETS for b in SPINS]
    stats = {i: {"values": [], "lost": 0, "own": 0, "fouls": 0} for i in range(len(cands))}
    used = 0
    t0 = time.perf_counter()
    alive = list(range(len(cands)))
    for n_new, keep in ((args.racks, max(3, len(cands) // 3)), (3 * args.racks, 3), (6 * args.racks, 1)):
        for i in alive:
            st = stats[i]
            for k in range(len(st["values"]), len(st["values"]) + n_new):
                s = racks[k % len(racks)]
                o = simulate_and_judge(s, cands[i], rng=rng, noise=noise)
                st["values"].append(judge.value(s.shooter, o))
                st["lost"] += o.end in LOSSES
                st["own"] += bool(o.own_pocketed) and not o.fouls
                st["fouls"] += bool(o.fouls)
                used += 1
        alive.sort(key=lambda i: -np.mean(stats[i]["values"]))
        print(f"round: {len(alive)} candidates, best mean {np.mean(stats[alive[0]]['values']):.3f}, "
              f"{used} simulations, {time.perf_counter() - t0:.0f} s", flush=True)
        alive = alive[:keep]
    best = alive[0]
    st = stats[best]
    n = len(st["values"])
    a = cands[best]
    out = {
        "action": dict(zip(("V0", "phi", "theta", "a", "b"), map(float, a))),
        "racks": n,
        "mean_value": float(np.mean(st["values"])),
        "own_pot_no_foul": st["own"] / n,
        "foul": st["fouls"] / n,
        "lost": st["lost"] / n,
        "command": f"uv run python benchmarks/champion_break.py --racks {args.racks} --seed {args.seed}",
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    ranked = sorted(stats, key=lambda i: -np.mean(stats[i]["values"]))[:8]
    for i in ranked:
        s = stats[i]
        print(np.round(cands[i], 2), len(s["values"]), round(float(np.mean(s["values"])), 3),
              "own", s["own"], "fouls", s["fouls"])


if __name__ == "__main__":
    main()
