"""How much an ``env.step`` costs beyond pooltool's own ``simulate`` of the same shot.

Plays seeded random-vs-random games (noise on) through ``eight_ball_v0.env()`` and, for
every shot, times the whole ``env.step`` and the time spent inside the simulation the
environment runs (``physics.run_pooltool``: the compiled event loop, or stock
``pooltool.simulate`` with ``POOL_MARL_STOCK_POOLTOOL=1``). The difference is everything
the environment adds:
action validation, noise, building the System from the table state, reading the events,
judging, observations and bookkeeping. Also reports the event counts per shot (what the
default ``max_events`` cap is measured against).

    uv run python benchmarks/env_overhead.py --games 6 --out benchmarks/results/env_overhead.md
    uv run python benchmarks/env_overhead.py --rules standard --games 6 \
        --out benchmarks/results/env_overhead_standard.md

Under standard rules the random player also places the cue ball at a uniform point of
the table whenever it has ball in hand (``env()`` moves it to the nearest legal point,
a cost counted in the overhead) and calls a uniform pocket.

Afterwards (``--stock``, the default) every shot is simulated again, from the same
prepared table and played strike, by stock ``pooltool.simulate`` and timed on its own:
``env.step`` over pooltool's own ``simulate`` of the same shots, side by side in one run.

Times are the thread's CPU time by default (``--clock wall``: wall time), so other jobs
on the machine do not stretch one part of a step more than another.

``--warmup`` games (other seeds) are played untimed first: the first shots load the
compiled event loop from numba's cache and import pooltool's lazily imported parts.
The overhead is split into the stages of the one shot path, each its own time (the
ruleset's ``prepare``, building pooltool's ``System``, reading its events, the rest of
the physics bridge: noise and freeing the ``System``, the judge), the garbage
collector's pauses that fall outside ``simulate`` and the rest (observation, infos,
rewards, PettingZoo's wrapper).
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import time

import numpy as np
import pooltool as pt
from pooltool.events import EventType

import pool_marl.physics as physics
from pool_marl import eight_ball_v0, get_ruleset
from timing import report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--games", type=int, default=6)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="write the markdown result here")
    p.add_argument("--rules", default="classroom")
    p.add_argument("--warmup", type=int, default=1, help="untimed games played first")
    p.add_argument("--clock", choices=("cpu", "wall"), default="cpu",
                   help="cpu: this thread's CPU time (default; steady on a shared machine), wall: perf_counter")
    p.add_argument("--stock", action=argparse.BooleanOptionalAction, default=True,
                   help="also time every shot with stock pooltool.simulate (default: on)")
    args = p.parse_args(argv)

    clock = time.thread_time if args.clock == "cpu" else time.perf_counter
    rules = type(get_ruleset(args.rules))
    stages = {"prepare": (rules, "prepare"), "build_system": (physics, "build_system"),
              "read_events": (physics, "read_events"), "judge": (rules, "judge"),
              "bridge": (physics, "_simulated"), "simulate": (physics, "run_pooltool")}
    spent = dict.fromkeys(stages, 0.0)  # s, each stage's own time (nested stages and pauses out)
    real = {k: getattr(owner, name) for k, (owner, name) in stages.items()}
    stack: list[list] = []  # [stage, time in nested stages] of the calls under way
    inside: list[float] = []
    paused = [0.0]
    t_gc = [0.0]

    def staged(k: str):
        def wrapper(*a, **kw):
            stack.append([k, 0.0])
            t0 = clock()
            try:
                return real[k](*a, **kw)
            finally:
                dt = clock() - t0
                _, nested = stack.pop()
                spent[k] += dt - nested
                if stack:
                    stack[-1][1] += dt
                if k == "simulate":
                    inside.append(dt)
        return wrapper

    def collector(phase: str, info: dict) -> None:  # pauses inside a step, outside simulate
        if phase == "start":
            t_gc[0] = clock()
        elif where["step"] and not (stack and stack[-1][0] == "simulate"):
            dt = clock() - t_gc[0]
            paused[0] += dt
            if stack:
                spent[stack[-1][0]] -= dt

    where = {"step": False}
    env = eight_ball_v0.env(rules=args.rules)
    space = env.action_space("player_0")
    dict_space = hasattr(space, "spaces")
    ruleset = env.unwrapped.rules
    steps, events, capped, stock, differ, played = [], [], 0, [], 0, []
    for g in range(-args.warmup, args.games):
        if g == 0:  # the timed games
            for k, (owner, name) in stages.items():
                setattr(owner, name, staged(k))
            gc.callbacks.append(collector)
            load0 = os.getloadavg()[0]
        seed = args.seed + g if g >= 0 else args.seed + 100_000 - g
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for agent in env.agent_iter():
            _, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            if dict_space:
                action = {"shot": rng.uniform(space["shot"].low, space["shot"].high),
                          "cue": rng.uniform(space["cue"].low, space["cue"].high),
                          "pocket": int(rng.integers(space["pocket"].n))}
            else:
                action = rng.uniform(space.low, space.high)
            before = env.unwrapped.table_state
            where["step"] = True
            t0 = clock()
            env.step(action)
            dt = clock() - t0
            where["step"] = False
            if g < 0:
                continue
            steps.append(dt)
            o = env.unwrapped.last_outcome
            events.append(o.shot.n_events)
            capped += o.shot.capped
            if args.stock:
                played.append((before, action, o.shot.action, o.shot.n_events))
    gc.callbacks.remove(collector)
    for k, (owner, name) in stages.items():
        setattr(owner, name, real[k])
    for k, (before, action, strike, n_events) in enumerate(played[:20] + played):
        # the same shots through stock pooltool, afterwards; the first 20 again untimed
        # first, for pooltool's lazily loaded kernels
        prepared, _ = ruleset.prepare(before, action, clip=env.unwrapped.clip_actions)
        system = physics.build_system(prepared, strike)
        t0 = clock()
        pt.simulate(system, inplace=True, max_events=env.unwrapped.max_events)
        if k >= min(20, len(played)):
            stock.append(clock() - t0)
            differ += sum(e.event_type != EventType.NONE for e in system.events) != n_events
    steps_a, inside_a, ev = np.array(steps), np.array(inside), np.array(events)
    overhead = steps_a.sum() / inside_a.sum() - 1
    per_shot = (steps_a - inside_a) * 1e3
    extra = steps_a.sum() - inside_a.sum()
    parts = {k: v for k, v in spent.items() if k not in ("bridge", "simulate")}
    parts["the rest of the physics bridge (noise, freeing the System)"] = spent["bridge"]
    parts["the collector's pauses"] = paused[0]
    parts["the rest (observation, infos, rewards, wrappers)"] = extra - sum(parts.values())
    loop = "stock pooltool.simulate" if physics.STOCK_POOLTOOL else "simulate (the compiled event loop)"
    stock_rows = []
    if stock:
        st = np.array(stock)
        stock_rows = [
            f"| the same shots with stock pooltool.simulate, each timed on its own | {st.sum():.2f} s "
            f"({st.sum() / inside_a.sum():.2f}x the loop above; shots whose event count differs: {differ}) |",
            f"| **env.step / stock pooltool.simulate of the same shots** | **{steps_a.sum() / st.sum():.3f}x** |",
        ]
    lines = [
        "# env.step overhead over pooltool.simulate",
        "",
        f"Command: `{'POOL_MARL_STOCK_POOLTOOL=1 ' if physics.STOCK_POOLTOOL else ''}"
        f"uv run python benchmarks/env_overhead.py --rules {args.rules} --games {args.games} "
        f"--seed {args.seed} --warmup {args.warmup}{'' if args.clock == 'cpu' else ' --clock wall'}` "
        f"(rules {args.rules}; times are {'CPU time of the thread' if args.clock == 'cpu' else 'wall time'})",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, shared with other jobs "
        f"(load average {load0:.2f} at start / {os.getloadavg()[0]:.2f} at end); "
        f"Python {platform.python_version()}; {args.warmup} untimed warm-up game(s) first; event loop: "
        + ("stock pooltool (`POOL_MARL_STOCK_POOLTOOL=1`)." if physics.STOCK_POOLTOOL else "ours (`pool_marl/engine`)."),
        "",
        "| measure | value |",
        "|---|---|",
        f"| shots (random players, noise on) | {len(steps)} in {args.games} games |",
        f"| total env.step time | {steps_a.sum():.2f} s |",
        f"| of which inside {loop} | {inside_a.sum():.2f} s |",
        f"| **overhead (step / simulate - 1)** | **{overhead * 100:.2f} %** |",
        *(f"| overhead: {k} | {v:.3f} s ({100 * v / inside_a.sum():.2f} % of simulate) |" for k, v in parts.items()),
        *stock_rows,
        f"| overhead per shot, median / max | {np.median(per_shot):.3f} / {per_shot.max():.3f} ms |",
        f"| simulate per shot, median / p99 / max | {np.median(inside_a) * 1e3:.1f} / "
        f"{np.percentile(inside_a, 99) * 1e3:.1f} / {inside_a.max() * 1e3:.1f} ms |",
        f"| events per shot, median / p99 / max | {np.median(ev):.0f} / {np.percentile(ev, 99):.0f} / {ev.max()} |",
        f"| shots that hit the max_events cap ({physics.MAX_EVENTS}) | {capped} |",
    ]
    return report(lines, args.out)


if __name__ == "__main__":
    raise SystemExit(main())
