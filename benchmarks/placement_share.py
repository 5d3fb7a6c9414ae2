"""What the ball-in-hand placement search costs of a player's decision (standard rules).

Seeded ball-in-hand positions: a rack broken by a hard stroke from the kitchen (noise
off), then the cue ball in hand anywhere (after a scratch), with the groups open or
decided. For each position and player the whole ``act`` is timed and, inside it, the
placement search (``agents.placement.choose_spot``: the grid of legal spots, their
geometric pre-score and the player's look-ahead on the best). Players alternate on every
position (A B A B ...), so both see the same machine load.

    uv run python benchmarks/placement_share.py --positions 12 --out benchmarks/results/placement_share.md
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
import types

import attrs
import numpy as np

import agents
import agents.placement as placement
from pool_marl import Action, encode_observation, get_ruleset, simulate
from timing import report, timed
from pool_marl.table_state import BALL_INDEX, CUE, TABLE, BallInHand, Group, TableState

RULES = get_ruleset("standard")
PLAYERS = ("new", "basic_pro", "basic")


def positions(n: int, seed: int) -> list[TableState]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        s = RULES.initial_state(rng, {})
        s = RULES.place_cue(s, (float(rng.uniform(0.2, TABLE.w - 0.2)), 0.4), clip=True)
        cue, apex = s.xy[BALL_INDEX[CUE]], min(s.xy[1:], key=lambda p: p[1])
        phi = np.degrees(np.arctan2(*(apex - cue)[::-1])) + rng.uniform(-2, 2)
        shot = simulate(s, Action(8.0, float(phi) % 360, cue=s.position(CUE)))
        if shot.error is not None:
            continue
        final = shot.final
        xy, pk = final.xy.copy(), final.pocketed.copy()
        xy[0], pk[0] = 0.0, True  # a scratch: the cue ball in hand
        groups = [(None, None), (Group.SOLID, Group.STRIPE)][len(out) % 2]
        out.append(attrs.evolve(final.with_balls(xy, pk), groups=groups, ball_in_hand=BallInHand.ANYWHERE,
                                break_shot=False, shooter=0))
    return out


def baseline(rev: str) -> dict[str, types.ModuleType]:
    """``agents/pairs.py`` and ``agents/placement.py`` of commit ``rev`` as modules."""
    mods = {}
    for name in ("pairs", "placement"):
        src = subprocess.run(["git", "show", f"{rev}:agents/{name}.py"], capture_output=True, text=True,
                             check=True).stdout.replace("from agents.pairs import", "from baseline_pairs import")
        mods[name] = sys.modules[f"baseline_{name}"] = types.ModuleType(f"baseline_{name}")
        exec(compile(src, f"{rev}:agents/{name}.py", "exec"), mods[name].__dict__)
    return mods


def same(a, b) -> bool:
    return bool(np.array_equal(a.to_array(), b.to_array())) and a.cue == b.cue and a.pocket == b.pocket


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--positions", type=int, default=12)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--players", nargs="+", default=list(PLAYERS), choices=PLAYERS)
    p.add_argument("--baseline", metavar="REV", help="also time the placement search of this commit, interleaved")
    p.add_argument("--out")
    args = p.parse_args(argv)

    spent: list[float] = []
    modules = {n: sys.modules[agents.resolve(n).__module__] for n in args.players}
    current = {"choose_spot": placement.choose_spot, "analyse_pairs": placement.analyse_pairs}
    variants = {"current": current}
    if args.baseline:
        old = baseline(args.baseline)
        variants = {f"{args.baseline}": {"choose_spot": old["placement"].choose_spot,
                                         "analyse_pairs": old["pairs"].analyse_pairs}, **variants}
    rows = {(n, v): [0.0, 0.0, 0] for n in args.players for v in variants}  # decision s, placement s, decisions
    load0 = os.getloadavg()[0]
    for k, state in enumerate(positions(args.positions, args.seed)):
        obs = encode_observation(state, 0, extended=True)
        for name, mod in modules.items():
            actions = []
            for v in (list(variants) if k % 2 == 0 else list(variants)[::-1]):
                mod.choose_spot = timed(variants[v]["choose_spot"], spent)
                if hasattr(mod, "analyse_pairs"):  # the player's own pair analysis, as that commit had it
                    mod.analyse_pairs = variants[v]["analyse_pairs"]
                player = agents.make(name, seed=k, rules=RULES)
                spent.clear()
                t0 = time.perf_counter()
                actions.append(player.act(obs))
                rows[name, v][0] += time.perf_counter() - t0
                rows[name, v][1] += sum(spent)
                rows[name, v][2] += 1
            if not all(same(a, actions[0]) for a in actions):
                raise SystemExit(f"position {k}, {name}: the placement searches gave different actions {actions}")
    for mod in modules.values():
        mod.choose_spot = current["choose_spot"]
        if hasattr(mod, "analyse_pairs"):
            mod.analyse_pairs = current["analyse_pairs"]
    cmd = f"uv run python benchmarks/placement_share.py --positions {args.positions} --seed {args.seed}"
    if args.players != list(PLAYERS):
        cmd += " --players " + " ".join(args.players)
    if args.baseline:
        cmd += f" --baseline {args.baseline}"
    lines = [
        "# Ball-in-hand placement search: its share of a decision (standard rules)",
        "",
        f"Command: `{cmd}`",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, shared with other "
        f"jobs (load average {load0:.2f} at start / {os.getloadavg()[0]:.2f} at end); "
        + ("players and placement searches interleaved on every position, the same actions from both."
           if args.baseline else "players interleaved on every position."),
        "",
        "| player | placement search | ball-in-hand decisions | mean decision (s) | mean placement search (s) | **share** |",
        "|---|---|---|---|---|---|",
    ]
    for (name, v), (dec, plc, n) in rows.items():
        lines.append(f"| {name} | {v} | {n} | {dec / n:.2f} | {plc / n:.3f} | **{100 * plc / dec:.1f} %** |")
    return report(lines, args.out)


if __name__ == "__main__":
    raise SystemExit(main())
