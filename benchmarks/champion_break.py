"""Search the champion's breaks offline and write them to ``--out`` (default
``runs/champion_break.json``; the champion plays ``agents/data/champion_break.json``,
which only an explicit ``--out agents/data/champion_break.json`` replaces).

    uv run python benchmarks/champion_break.py --seed 2026

Classroom rules: one break per group: the rack's slots are fixed (pooltool's pattern;
only which solid / stripe id sits in which solid / stripe slot changes), and the head
ball is always a solid slot, so a breaker owning the stripes must reach a stripe first.
``--rules standard`` searches the standard rules' break instead (an open table: any
first ball is legal; a legal break needs a pot or four object balls to a cushion; the
cue ball is placed on the rack's cue spot in the kitchen), judged by that ruleset, and
adds it to the file as ``"standard"`` with its own command. Steps, per break:

1. Aim sweep: phi from 88 to 103 deg in 0.1 deg steps, stopped at the first contact
   (a short event cap), on 8 racks; the aims whose first contact is a legal target
   (the ruleset says) on every rack, taken from the middle of the widest runs (so the
   0.1 deg aim noise stays legal), at most ``--aims``. Under the standard rules the
   whole rack is one run: the aims are its centre (the head ball full) and steps of
   ``--spread`` deg either side.
2. Candidates: those aims x speeds x draw / follow. Each is played from seeded racks
   (the same racks for every candidate) with Table I noise, judged by the classroom
   judge and valued as the champion values a shot
   (:meth:`agents.champion.ChampionAgent.value`: the breaker's chance to win after it).
   A candidate's score is its mean value minus ``--foul-cost`` times its foul rate (a
   foul hands the opponent the restored rack, which the leave value cannot see).
3. Successive halving with a hard veto: stage ``k`` plays every surviving candidate up
   to ``--stages[k]`` racks; a candidate that lost the game (the 8 early, cue with the
   8) on any rack is dropped for good; the best ``--keep[k]`` by score go on. At the
   last stage a finalist that loses is replaced by the next best survivor of the stage
   before, so the winner has played every rack of the last stage without a loss.
4. Check: the winner replayed on ``--check`` fresh racks (a separate seeded stream), so
   its rates are not the search's own, selected ones.

Compare breaks side by side (the same fresh racks and noise draws for each; nothing
written)::

    uv run python benchmarks/champion_break.py --replay solid 8,94.7,0,0,0 4,94.7,0,0,0 --racks 200
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from agents.champion import LOSSES, ChampionAgent
from agents.lookahead import as_action
from pool_marl import get_ruleset, simulate_and_judge
from pool_marl.noise import NoiseModel
from pool_marl.rules import Ruleset
from pool_marl.table_state import CUE

SPEEDS = (4.0, 5.5, 7.0, 8.0)
SPINS = (0.0, -0.3, 0.3, -0.5)
SWEEP = np.round(np.arange(88.0, 103.0, 0.1), 2)


def legal_aims(racks, n_aims: int, rules: Ruleset, spread: float | None = None) -> list[float]:
    """Step 1: aims whose first contact is a legal target on every rack, centres of the
    widest legal runs first (``spread``: the widest run's centre and steps of
    ``spread`` deg either side)."""
    ok = []
    for phi in SWEEP:
        ok.append(all(
            simulate_and_judge(s, as_action(s, [5.0, phi, 0, 0, 0]) if s.ball_in_hand else [5.0, phi, 0, 0, 0],
                               rules=rules, max_events=3).shot.first_contact in rules.legal_targets(s)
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
    if spread is not None:
        centre = float(SWEEP[(runs[0][0] + runs[0][1]) // 2])
        steps = [0] + [k * sign for k in range(1, n_aims) for sign in (-1, 1)]
        return [round(centre + spread * k, 2) for k in steps[:n_aims]]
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


def wilson_upper(k: int, n: int, z: float = 1.96) -> float:
    """The upper end of the 95 % Wilson interval of ``k`` in ``n``."""
    p = k / n
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre + half) / (1 + z * z / n)


class Tally:
    """One candidate's noisy samples (racks in order: sample ``k`` is rack ``k``)."""

    def __init__(self, action: np.ndarray, rules: Ruleset):
        self.action, self.rules = action, rules
        self.values: list[float] = []
        self.lost = self.own = self.fouls = 0

    def play(self, state, rng, noise, judge: ChampionAgent) -> None:
        act = as_action(state, self.action) if state.ball_in_hand else self.action  # the cue where the rack has it
        o = simulate_and_judge(state, act, rules=self.rules, rng=rng, noise=noise)
        self.values.append(judge.value(state.shooter, o))
        self.lost += o.end in LOSSES
        self.own += bool(o.own_pocketed) and not o.fouls
        self.fouls += bool(o.fouls)

    def score(self, foul_cost: float) -> float:
        return float(np.mean(self.values)) - foul_cost * self.fouls / len(self.values)

    def report(self) -> dict:
        n = len(self.values)
        return {
            "racks": n,
            "mean_value": round(float(np.mean(self.values)), 4),
            "own_pot_no_foul": round(self.own / n, 4),
            "foul": round(self.fouls / n, 4),
            "lost": round(self.lost / n, 4),
            "lost_upper95": round(wilson_upper(self.lost, n), 4),
        }


def new_rack(rules: Ruleset, group: str, rng: np.random.Generator):
    """A seeded rack: the ruleset's start (under the classroom rules the breaker owns
    ``group``; the standard rules decide groups by play)."""
    return rules.initial_state(rng, {"group": group})


def search(group: str, args, rng: np.random.Generator) -> dict:
    rules = get_ruleset(args.rules)
    judge = ChampionAgent(seed=0, book=False, rules=rules)
    noise = NoiseModel()
    racks = [new_rack(rules, group, rng) for _ in range(args.stages[-1])]
    t0 = time.perf_counter()
    aims = legal_aims(racks[:8], args.aims, rules, args.spread if rules.name == "standard" else None)
    print(f"{group}: legal aims {aims} ({time.perf_counter() - t0:.0f} s)", flush=True)
    tallies = [Tally(np.array([v, phi, 0.0, 0.0, b]), rules) for phi in aims for v in SPEEDS for b in SPINS]
    used = 0

    def grow(t: Tally, n: int) -> None:
        nonlocal used
        while len(t.values) < n and not t.lost:  # a loss vetoes: no more racks for it
            t.play(racks[len(t.values)], rng, noise, judge)
            used += 1

    ranked = list(tallies)  # stage 1 plays them all
    wanted = [len(tallies)] + list(args.keep)
    for stage, (n, m) in enumerate(zip(args.stages, wanted)):
        # walk the last ranking in order until m candidates have n racks without a loss
        done, walked = [], 0
        for t in ranked:
            if len(done) == m:
                break
            walked += 1
            grow(t, n)
            if not t.lost:
                done.append(t)
        if not done:
            raise SystemExit(f"{group}: every candidate lost a game; widen the search (--aims)")
        done.sort(key=lambda t: -t.score(args.foul_cost))
        ranked = done + [t for t in ranked[walked:] if not t.lost]  # the rest: reserves, in order
        print(f"{group}: stage {stage + 1}: {walked} candidates played to {n} racks, "
              f"{walked - len(done)} vetoed, best score {done[0].score(args.foul_cost):.3f}, "
              f"{used} simulations, {time.perf_counter() - t0:.0f} s", flush=True)
    best = ranked[0]
    for t in sorted(tallies, key=lambda t: (t.lost > 0, -len(t.values), -t.score(args.foul_cost)))[:6]:
        print(" ", np.round(t.action, 2), len(t.values), round(t.score(args.foul_cost), 3),
              "own", t.own, "fouls", t.fouls, "lost", t.lost)
    check = Tally(best.action, rules)
    check_rng = np.random.default_rng([args.seed, 1])
    for _ in range(args.check):
        check.play(new_rack(rules, group, check_rng), check_rng, noise, judge)
    print(f"{group}: check on {args.check} fresh racks: {check.report()}", flush=True)
    cue = racks[0].position(CUE) if racks[0].ball_in_hand else None
    return {
        "action": dict(zip(("V0", "phi", "theta", "a", "b"), map(float, best.action))),
        **({"cue": [round(float(c), 6) for c in cue]} if cue else {}),
        **best.report(),
        "check": check.report(),
    }


def replay(group: str, actions: list[str], n: int, seed: int) -> None:
    """Play each action (``V0,phi,theta,a,b``) on the same ``n`` fresh racks with the
    same noise draws (stream ``[seed, 2]``) and print its figures (``group``
    ``"standard"``: the standard rules' break from the rack's cue spot)."""
    rules = get_ruleset("standard" if group == "standard" else "classroom")
    judge, noise = ChampionAgent(seed=0, book=False, rules=rules), NoiseModel()
    for text in actions:
        t = Tally(np.array([float(x) for x in text.split(",")]), rules)
        rng = np.random.default_rng([seed, 2])
        for _ in range(n):
            t.play(new_rack(rules, group, rng), rng, noise, judge)
        print(group, text, json.dumps(t.report()), flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--stages", type=int, nargs="+", default=[10, 40, 150],
                    help="racks a candidate has played after each stage")
    ap.add_argument("--keep", type=int, nargs="+", default=[12, 4],
                    help="candidates going on after each stage but the last")
    ap.add_argument("--aims", type=int, default=5, help="legal aims kept from the sweep")
    ap.add_argument("--foul-cost", type=float, default=0.2, help="score = mean value - this x foul rate")
    ap.add_argument("--check", type=int, default=100, help="fresh racks the winner is replayed on")
    ap.add_argument("--rules", choices=("classroom", "standard"), default="classroom")
    ap.add_argument("--spread", type=float, default=0.3, help="standard rules: deg between the aims")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--out", type=Path, default="runs/champion_break.json",
                    help="the breaks' file (default runs/champion_break.json; the shipped one, which the champion "
                         "plays: agents/data/champion_break.json)")
    ap.add_argument("--replay", nargs="+", metavar=("GROUP", "ACTION"),
                    help="compare breaks instead of searching: a group, then V0,phi,theta,a,b ...")
    ap.add_argument("--racks", type=int, default=200, help="racks a --replay plays")
    args = ap.parse_args(argv)
    if args.replay:
        return replay(args.replay[0], args.replay[1:], args.racks, args.seed)
    if len(args.keep) != len(args.stages) - 1:
        ap.error("--keep needs one number per stage but the last")
    rng = np.random.default_rng(args.seed)
    command = (
        f"uv run python benchmarks/champion_break.py --stages {' '.join(map(str, args.stages))} "
        f"--keep {' '.join(map(str, args.keep))} --aims {args.aims} --foul-cost {args.foul_cost} "
        f"--check {args.check} --seed {args.seed}"
    )
    if args.rules == "standard":  # added to the classroom breaks already in the file
        out = json.loads(args.out.read_text()) if args.out.exists() else {}
        out["standard"] = {**search("standard", args, rng),
                           "command": f"{command} --rules standard --spread {args.spread}"}
    else:
        out = {g: search(g, args, rng) for g in ("stripe", "solid")}
        out["command"] = command
        if args.out.exists():  # keep another ruleset's break
            out.update({k: v for k, v in json.loads(args.out.read_text()).items() if k == "standard"})
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
