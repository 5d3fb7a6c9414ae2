"""Decision time of the players over seeded whole games, and how much of it is pooltool.

    uv run python benchmarks/agent_speed.py --agents new basic_pro basic --games 2 --max-decisions 15

Each game is a self-play game (one seeded instance of the agent per seat) in
``eight_ball_v0.env()`` with Table I noise. ``pooltool.simulate`` is wrapped by a timer
(in this script only) that counts while an agent is deciding, so the environment's own
shot is not counted. For BasicAgent the time inside ``BayesianOptimization.suggest`` (GP
fit + acquisition optimisation) and inside sklearn's ``GaussianProcessRegressor.fit`` is
timed too. ``--max-decisions`` cuts the games of the ``--capped`` agents (default
BasicAgent, ~5 s a decision) short. The table is written to ``--out`` (Markdown; default
``runs/agent_speed.md``, so a trial never overwrites the recorded table) and printed.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections import defaultdict

import numpy as np

import agents
import pool_marl.physics as physics
from pool_marl import eight_ball_v0, rack
from timing import report

RACK_BALLS = 13
"""Object balls on the table from which a decision counts as early-game (full-rack)."""

_timers: dict[str, float] = defaultdict(float)
_counts: dict[str, int] = defaultdict(int)
_deciding = False


def _timed(key: str, fn):
    def wrapper(*args, **kwargs):
        if not _deciding:
            return fn(*args, **kwargs)
        t = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            _timers[key] += time.perf_counter() - t
            _counts[key] += 1

    return wrapper


def _patch() -> None:
    physics.run_pooltool = _timed("simulate", physics.run_pooltool)
    from bayes_opt import BayesianOptimization
    from sklearn.gaussian_process import GaussianProcessRegressor

    BayesianOptimization.suggest = _timed("suggest", BayesianOptimization.suggest)
    GaussianProcessRegressor.fit = _timed("gp_fit", GaussianProcessRegressor.fit)


def play(name: str, seed: int, max_decisions: int | None) -> list[dict]:
    """One self-play game; a record per decision (time, sims, time in simulate...)."""
    global _deciding
    env = eight_ball_v0.env(noise=True)
    env.reset(seed=seed, options={"group": "solid" if seed % 2 == 0 else "stripe"})
    players = {a: agents.make(name, seed=seed * 10 + i) for i, a in enumerate(env.possible_agents)}
    rows = []
    for agent in env.agent_iter():
        obs, _, term, trunc, _ = env.last()
        if term or trunc or (max_decisions is not None and len(rows) >= max_decisions):
            if not (term or trunc):
                break
            env.step(None)
            continue
        _timers.clear()
        _counts.clear()
        balls = int(16 - obs[2:48:3].sum())
        _deciding = True
        t, c = time.perf_counter(), time.process_time()
        action = players[agent].act(obs)
        dt, dc = time.perf_counter() - t, time.process_time() - c
        _deciding = False
        rows.append({"time": dt, "cpu": dc, "sims": _counts["simulate"], "sim_time": _timers["simulate"],
                     "suggest": _timers["suggest"], "gp_fit": _timers["gp_fit"], "balls": balls,
                     "first": not rows})
        env.step(action)
    env.close()
    return rows


def summarise(name: str, rows: list[dict]) -> dict:
    t = np.array([r["time"] for r in rows])
    sim = np.array([r["sim_time"] for r in rows])
    early = [r for r in rows if r["balls"] - 1 >= RACK_BALLS]
    return {
        "agent": name,
        "decisions": len(rows),
        "median_s": float(np.median(t)),
        "max_s": float(t.max()),
        "median_cpu_s": float(np.median([r["cpu"] for r in rows])),
        "median_rack_s": float(np.median([r["time"] for r in early])) if early else float("nan"),
        "n_rack": len(early),
        "sims_median": float(np.median([r["sims"] for r in rows])),
        "sims_max": int(max(r["sims"] for r in rows)),
        "in_simulate": float(sim.sum() / t.sum()),
        "outside_simulate": float(1 - sim.sum() / t.sum()),
        "suggest": float(sum(r["suggest"] for r in rows) / t.sum()),
        "gp_fit": float(sum(r["gp_fit"] for r in rows) / t.sum()),
    }


def markdown_lines(stats: list[dict], command: str, load: tuple[tuple, tuple], wall: float) -> list[str]:
    lines = [
        "# Agent decision speed",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}; load average (1, 5, 15 min) before "
        f"{load[0][0]:.2f} {load[0][1]:.2f} {load[0][2]:.2f}, after "
        f"{load[1][0]:.2f} {load[1][1]:.2f} {load[1][2]:.2f} (shared machine: absolute "
        f"times are noisy; CPU time (this process) and the shares inside simulate much less so). Total "
        f"{wall:.0f} s.",
        "",
        f"Self-play games, Table I noise on. *rack* = decisions with {RACK_BALLS}+ object "
        "balls on the table (the break and early game). pooltool's JIT is loaded before "
        "timing. *inside simulate*: share of decision wall time spent in "
        "`pooltool.simulate`; *outside*: everything else (building systems, judging, "
        "scoring, the planner itself). *BO suggest*: BasicAgent's "
        "`BayesianOptimization.suggest` (GP fit + acquisition maximisation); *GP fit*: "
        "the part of it in `GaussianProcessRegressor.fit`.",
        "",
        "| agent | decisions | median s | median CPU s | max s | median s, rack (n) | sims / decision (median, max) "
        "| inside simulate | outside simulate | BO suggest | GP fit |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in stats:
        lines.append(
            f"| {s['agent']} | {s['decisions']} | {s['median_s']:.2f} | {s['median_cpu_s']:.2f} | "
            f"{s['max_s']:.2f} | "
            f"{s['median_rack_s']:.2f} ({s['n_rack']}) | {s['sims_median']:.0f}, {s['sims_max']} | "
            f"{100 * s['in_simulate']:.1f} % | {100 * s['outside_simulate']:.1f} % | "
            f"{100 * s['suggest']:.1f} % | {100 * s['gp_fit']:.1f} % |"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", nargs="+", default=["new", "basic_pro", "basic"])
    p.add_argument("--games", type=int, default=2, help="seeded self-play games per agent")
    p.add_argument("--max-decisions", type=int, default=None,
                   help="stop a game of a --capped agent after this many decisions")
    p.add_argument("--capped", nargs="*", default=["basic"],
                   help="agents whose games --max-decisions cuts short (default: basic)")
    p.add_argument("--seed", type=int, default=0, help="first game seed")
    p.add_argument("--out", default="runs/agent_speed.md",
                   help="the Markdown table (default runs/agent_speed.md; the recorded ones need it named)")
    args = p.parse_args(argv)
    _patch()
    physics.simulate(rack(np.random.default_rng(0)), physics.Action(2.0, 90.0))  # load the JIT
    load0, t0 = os.getloadavg(), time.perf_counter()
    stats = []
    for name in args.agents:
        rows = []
        for g in range(args.games):
            rows += play(name, args.seed + g, args.max_decisions if name in args.capped else None)
            print(f"{name}: game {g + 1}/{args.games} done, {len(rows)} decisions", file=sys.stderr)
        stats.append(summarise(name, rows))
    command = "uv run python benchmarks/agent_speed.py " + " ".join(argv if argv is not None else sys.argv[1:])
    return report(markdown_lines(stats, command, (load0, os.getloadavg()), time.perf_counter() - t0), args.out)


if __name__ == "__main__":
    raise SystemExit(main())
