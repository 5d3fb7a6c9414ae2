"""Search the champion's breaks offline and write them to ``agents/data/champion_break.json``.

    uv run python benchmarks/champion_break.py --racks 4 --seed 2026

One break per group: the rack's slots are fixed (pooltool's pattern; only which solid /
stripe id sits in which solid / stripe slot changes), and the head ball is always a
solid slot, so a breaker owning the stripes must reach a stripe first. Steps, per group:

1. Aim sweep: phi from 88 to 103 deg in 0.1 deg steps, stopped at the first contact
   (a short event cap), on 8 racks; the aims whose first contact is an own ball on
   every rack, taken from the middle of the widest runs (so the 0.1 deg aim noise stays
   legal), at most ``--aims``.
2. Candidates: those aims x speeds x draw / follow. Each is played from seeded racks
   with Table I noise, judged by the classroom judge and valued as the champion values
   a shot (:meth:`agents.champion.ChampionAgent.value`: the breaker's chance to win
   after it). Successive halving: every candidate on ``--racks`` racks, the best third
   on three times as many more, the best three on six times as many more; the best
   mean wins.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents.champion import BREAK_FILE, LOSSES, ChampionAgent
from pool_marl import rack, simulate_and_judge
from pool_marl.noise import NoiseModel
from pool_marl.rules.classroom import groups_for

SPEEDS = (3.0, 5.5, 7.0, 8.0)
SPINS = (0.0, -0.3, 0.3)
SWEEP = np.round(np.arange(88.0, 103.0, 0.1), 2)


def legal_aims(racks, n_aims: int) -> list[float]:
    """Step 1: aims whose first contact is an own ball on every rack, centres of the
    widest legal runs first."""
    ok = []
    for phi in SWEEP:
        ok.append(all(
            simulate_and_judge(s, [5.0, phi, 0, 0, 0], max_events=3).shot.first_contact
            in s.remaining(s.groups[s.shooter])
            for s in racks
        ))
    runs, start = [], None
    for i, good in enumerate(ok + [False]):
        if good and start is None:
            start = i
        if not good and start is not None:
            runs.append((start, i - 1))
            start = None
    runs.sort(key=lambda r: -(r[1] - r[0]))
    aims = []
    for a, b in runs:
        width = b - a
        if width < 2:
            break
        centre = (a + b) // 2
        aims.append(float(SWEEP[centre]))
        if width >= 8 and len(aims) < n_aims:  # a wide run: also near its edges
            aims += [float(SWEEP[a + 3]), float(SWEEP[b - 3])]
        if len(aims) >= n_aims:
            break
    return aims[:n_aims]


def search(group: str, args, rng: np.random.Generator) -> dict:
    judge = ChampionAgent(seed=0, book=False)
    noise = NoiseModel()
    racks = [rack(rng, groups=groups_for(group)) for _ in range(args.racks * 10)]
    t0 = time.perf_counter()
    aims = legal_aims(racks[:8], args.aims)
    print(f"{group}: legal aims {aims} ({time.perf_counter() - t0:.0f} s)", flush=True)
    cands = [np.array([v, phi, 0.0, 0.0, b]) for phi in aims for v in SPEEDS for b in SPINS]
    stats = {i: {"values": [], "lost": 0, "own": 0, "fouls": 0} for i in range(len(cands))}
    used = 0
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
        print(f"{group}: {len(alive)} candidates, best mean {np.mean(stats[alive[0]]['values']):.3f}, "
              f"{used} simulations, {time.perf_counter() - t0:.0f} s", flush=True)
        alive = alive[:keep]
    st = stats[alive[0]]
    n = len(st["values"])
    for i in sorted(stats, key=lambda i: -np.mean(stats[i]["values"]))[:6]:
        s = stats[i]
        print(" ", np.round(cands[i], 2), len(s["values"]), round(float(np.mean(s["values"])), 3),
              "own", s["own"], "fouls", s["fouls"], "lost", s["lost"])
    return {
        "action": dict(zip(("V0", "phi", "theta", "a", "b"), map(float, cands[alive[0]]))),
        "racks": n,
        "mean_value": round(float(np.mean(st["values"])), 4),
        "own_pot_no_foul": round(st["own"] / n, 4),
        "foul": round(st["fouls"] / n, 4),
        "lost": round(st["lost"] / n, 4),
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--racks", type=int, default=4, help="racks a candidate in the first round")
    ap.add_argument("--aims", type=int, default=5, help="legal aims kept from the sweep")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--out", type=Path, default=BREAK_FILE)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    out = {g: search(g, args, rng) for g in ("stripe", "solid")}
    out["command"] = f"uv run python benchmarks/champion_break.py --racks {args.racks} --aims {args.aims} --seed {args.seed}"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
