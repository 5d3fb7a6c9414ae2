"""Stock pooltool 0.6.0 vs pool_marl's compiled event loop, interleaved shot by shot.

Each shot is simulated by both from fresh ``System``s, in alternating order (stock
first, then ours; ours first, then stock; ...), so machine load hits both alike. Reports
the total time of each and the ratio for full-rack breaks, for shots from the tables of
random games (their breaks left out) and for 3-ball tables, where per-shot overhead
dominates. ``--compile-time`` also times the first shot in a fresh numba cache
(a fresh environment), stock and ours, each in its own process.

    uv run python benchmarks/pooltool_speedup.py --breaks 30 --games 3 --three-ball 150
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import agents
import pool_marl.physics as physics
import pooltool as pt
from pool_marl import eight_ball_v0, fast_simulate
from pool_marl.physics import build_system

from shot_sets import breaks, game_tables, layouts  # the bit-identity test's shot sets

_FIRST_SHOT = """
import time; t0 = time.perf_counter()
import numpy as np, pooltool as pt
from pool_marl import Action, fast_simulate, rack
from pool_marl.physics import build_system
t1 = time.perf_counter()
system = build_system(rack(np.random.default_rng(0)), Action(6.0, 90.0))
({fn})(system, inplace=True, max_events=5000)
print(time.perf_counter() - t1, t1 - t0)
"""


def interleaved(shots) -> tuple[dict, dict, int]:
    """Seconds (wall clock, and CPU time of this thread) in stock and in ours over
    ``shots``, and the number of events."""
    wall, cpu = {False: 0.0, True: 0.0}, {False: 0.0, True: 0.0}
    n_events = 0
    for k, (state, action, max_events) in enumerate(shots):
        for fast in ((True, False) if k % 2 else (False, True)):
            system = build_system(state, action)
            run = fast_simulate.simulate if fast else pt.simulate
            t0, c0 = time.perf_counter(), time.thread_time()
            run(system, inplace=True, max_events=max_events)
            cpu[fast] += time.thread_time() - c0
            wall[fast] += time.perf_counter() - t0
        n_events += len(system.events)
    return wall, cpu, n_events


def profile(shots) -> dict[str, float]:
    """Where our loop's CPU time goes over ``shots`` (shares): the compiled step (pooltool's
    collision-time kernels and evolution, called from numba), pooltool's resolvers (Python
    and scipy: its cushion model's 1-D solve, make_kiss, the ball-ball and stick models,
    transitions) and the rest (our Python per event, building the histories)."""
    import pooltool.evolution.event_based.simulate as stock_loop

    spent = {"compiled step": 0.0, "pooltool resolvers": 0.0}
    resolver = type(stock_loop.DEFAULT_ENGINE.resolver)
    originals = {"advance": fast_simulate.advance, "_resolve_cushion": fast_simulate._resolve_cushion,
                 "resolve": resolver.resolve}

    def timed(fn, key):
        def wrapper(*args, **kwargs):
            c0 = time.thread_time()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[key] += time.thread_time() - c0
        return wrapper

    fast_simulate.advance = timed(originals["advance"], "compiled step")
    fast_simulate._resolve_cushion = timed(originals["_resolve_cushion"], "pooltool resolvers")
    resolver.resolve = timed(originals["resolve"], "pooltool resolvers")
    try:
        systems = [build_system(state, action) for state, action, _ in shots]
        c0 = time.thread_time()
        for system, (_, _, max_events) in zip(systems, shots):
            fast_simulate.simulate(system, inplace=True, max_events=max_events)
        total = time.thread_time() - c0
    finally:
        fast_simulate.advance = originals["advance"]
        fast_simulate._resolve_cushion = originals["_resolve_cushion"]
        resolver.resolve = originals["resolve"]
    return {**{k: v / total for k, v in spent.items()}, "rest": 1 - sum(spent.values()) / total}


def _using(fast: bool) -> None:
    physics.run_pooltool = fast_simulate.simulate if fast else pt.simulate


def env_steps(shots, seed: int) -> tuple[list[float], list[float]]:
    """Seconds of ``env.step`` from each shot's table (reset to it), stock and ours,
    alternating which goes first; the two environments must end in the same state."""
    envs = {False: eight_ball_v0.env(), True: eight_ball_v0.env()}
    times = {False: [], True: []}
    for k, (state, action, _) in enumerate(shots):
        layout = {b: state.position(b) for b in state.balls_on_table()}
        for fast in ((True, False) if k % 2 else (False, True)):
            env = envs[fast]
            env.reset(seed=seed + k, options={"layout": layout})
            _using(fast)
            t0 = time.perf_counter()
            env.step(action.to_array())
            times[fast].append(time.perf_counter() - t0)
        assert envs[False].unwrapped.table_state == envs[True].unwrapped.table_state
    _using(True)
    return times[False], times[True]


def twin_games(seats: tuple[str, str], n_games: int, max_decisions: int | None, seed: int):
    """Self-play (or match) games with Table I noise where every decision is made twice
    from the same observation by two same-seeded players, one on stock pooltool and one
    on ours (alternating which goes first; their actions must agree), and every shot is
    simulated by both paths in two environments kept in lockstep. Returns per path the
    decision times seat by seat, the decisions' CPU times, and the game times (decisions
    plus env steps)."""
    decisions = {False: {0: [], 1: []}, True: {0: [], 1: []}}
    cpu = {False: [], True: []}
    games = {False: [], True: []}
    for g in range(n_games):
        envs = {f: eight_ball_v0.env(noise=True) for f in (False, True)}
        for env in envs.values():
            env.reset(seed=seed + g)
        agents_ = envs[True].possible_agents
        twins = {a: {f: agents.make(seats[i], seed=(seed + g) * 10 + i) for f in (False, True)}
                 for i, a in enumerate(agents_)}
        clock = {False: 0.0, True: 0.0}
        n = 0
        for agent in envs[True].agent_iter():
            obs, _, term, trunc, _ = envs[True].last()
            if term or trunc or (max_decisions is not None and n >= max_decisions):
                break
            for fast in ((True, False) if n % 2 else (False, True)):
                _using(fast)
                t0, c0 = time.perf_counter(), time.thread_time()
                act = np.asarray(twins[agent][fast].act(envs[fast].last()[0]))
                decided = time.perf_counter()
                cpu[fast].append(time.thread_time() - c0)
                envs[fast].step(act)
                stepped = time.perf_counter()
                decisions[fast][agents_.index(agent)].append(decided - t0)
                clock[fast] += stepped - t0
            assert envs[False].unwrapped.table_state == envs[True].unwrapped.table_state
            n += 1
        for f in (False, True):
            games[f].append(clock[f])
            envs[f].close()
    _using(True)
    return decisions, cpu, games


def first_shot(fn: str) -> tuple[float, float]:
    """(wall seconds of the first shot, CPU seconds of the whole process) with an empty
    numba cache."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as cache:
        out = subprocess.run([sys.executable, "-c", _FIRST_SHOT.replace("{fn}", fn)], check=True,
                             capture_output=True, text=True, env={**os.environ, "NUMBA_CACHE_DIR": cache})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return float(out.stdout.split()[0]), cpu


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--breaks", type=int, default=30)
    p.add_argument("--games", type=int, default=3, help="random games whose tables are shot from")
    p.add_argument("--three-ball", type=int, default=150)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--compile-time", action="store_true")
    p.add_argument("--steps", type=int, default=0, help="env.step timings per table kind (0: skip)")
    p.add_argument("--decisions", type=int, default=0, help="NewAgent self-play decisions per game (0: skip)")
    p.add_argument("--agent-games", type=int, default=2)
    p.add_argument("--match-games", type=int, default=0, help="whole NewAgent vs BasicAgentPro games (0: skip)")
    p.add_argument("--profile", action="store_true", help="where our loop's time goes, per kind of table")
    p.add_argument("--out")
    a = p.parse_args(argv)
    warm = breaks(1, a.seed + 99)
    interleaved(warm)  # load the compiled code of both from numba's cache
    families = {
        "full-rack breaks": breaks(a.breaks, a.seed),
        "mid-game tables (random games, breaks left out)": [
            s for s in game_tables(a.games, a.seed + 1000) if s[0].shot_count > 0],
        "3-ball tables": layouts(a.three_ball, a.seed + 2000, n_balls=3),
    }
    load0 = os.getloadavg()[0]
    rows = []
    for name, shots in families.items():
        if not shots:
            continue
        wall, cpu, n_events = interleaved(shots)
        rows.append(f"| {name} | {len(shots)} | {n_events / len(shots):.0f} | {cpu[False]:.2f} s | {cpu[True]:.2f} s "
                    f"| **{cpu[False] / cpu[True]:.2f}x** | {wall[False]:.2f} s | {wall[True]:.2f} s "
                    f"| {wall[False] / wall[True]:.2f}x |")
    profiles = {name: profile(shots) for name, shots in families.items() if shots} if a.profile else {}
    consequences = []
    if a.steps:
        for name, shots in (("full rack (the break)", breaks(a.steps, a.seed + 3000)),
                            ("3-ball table", layouts(a.steps, a.seed + 4000, n_balls=3))):
            stock, fast = env_steps(shots, a.seed)
            consequences.append(f"| env steps per second, {name} | {len(stock)} | {1 / np.mean(stock):.1f} "
                                f"| {1 / np.mean(fast):.1f} | {np.mean(stock) / np.mean(fast):.2f}x |")
    if a.decisions:
        dec, cpu, _ = twin_games(("new", "new"), a.agent_games, a.decisions, a.seed + 5000)
        stock, fast = dec[False][0] + dec[False][1], dec[True][0] + dec[True][1]
        consequences.append(f"| NewAgent median decision (s), self-play | {len(stock)} | {np.median(stock):.2f} "
                            f"| {np.median(fast):.2f} | {np.median(stock) / np.median(fast):.2f}x |")
        consequences.append(f"| NewAgent median decision, CPU s, self-play | {len(stock)} | {np.median(cpu[False]):.2f} "
                            f"| {np.median(cpu[True]):.2f} | {np.median(cpu[False]) / np.median(cpu[True]):.2f}x |")
    if a.match_games:
        dec, _, games = twin_games(("new", "basic_pro"), a.match_games, None, a.seed + 6000)
        for seat, name in enumerate(("NewAgent", "BasicAgentPro")):
            st, fa = dec[False][seat], dec[True][seat]
            consequences.append(f"| {name} median decision (s), NewAgent vs BasicAgentPro | {len(st)} "
                                f"| {np.median(st):.2f} | {np.median(fa):.2f} | {np.median(st) / np.median(fa):.2f}x |")
        st, fa = 3600 / np.mean(games[False]), 3600 / np.mean(games[True])
        consequences.append(f"| games per hour, NewAgent vs BasicAgentPro (one process) | {len(games[False])} "
                            f"| {st:.1f} | {fa:.1f} | {fa / st:.2f}x |")
    load1 = os.getloadavg()[0]
    cmd = (f"uv run python benchmarks/pooltool_speedup.py --breaks {a.breaks} --games {a.games} "
           f"--three-ball {a.three_ball} --seed {a.seed}" + (" --compile-time" if a.compile_time else "")
           + (f" --steps {a.steps}" if a.steps else "")
           + (f" --decisions {a.decisions} --agent-games {a.agent_games}" if a.decisions else "")
           + (f" --match-games {a.match_games}" if a.match_games else "") + (" --profile" if a.profile else ""))
    text = [
        "# pooltool 0.6.0 vs pool_marl's compiled event loop (`pool_marl/fast_simulate.py`)", "",
        f"Command: `{cmd}`. Every shot is simulated by both from fresh Systems, alternating "
        f"which goes first, so machine load hits both alike. The machine was shared with other "
        f"jobs (2 cores, load average {load0:.1f} at the start, {load1:.1f} at the end): the "
        f"ratios are the result, not the absolute times; the CPU time of the simulating thread "
        f"is the steadier measure under load, the wall clock is given too. The events of both "
        f"are bit-identical (`tests/pool_marl/test_fast_simulate.py`).", "",
        "| shots | n | events/shot | stock CPU | ours CPU | speed-up (CPU) | stock wall | ours wall "
        "| speed-up (wall) |",
        "|---|---|---|---|---|---|---|---|---|", *rows, ""]
    if profiles:
        keys = list(next(iter(profiles.values())))
        text += [
            "Where our loop's CPU time goes (same shots, ours only; `--profile`). The compiled step "
            "is pooltool's collision-time kernels and `evolve_ball_motion`, recomputing what "
            "pooltool's caches drop (the same entries, for bit-identical times); the resolvers "
            "are pooltool's Python per event (its cushion model's 1-D Stronge solve with scipy's "
            "root finder and our call of it, `make_kiss`, the ball-ball and stick models, "
            "transitions); the rest is "
            "our Python per event and building the ball histories:", "",
            "| shots | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys),
            *[f"| {name} | " + " | ".join(f"{100 * v:.0f} %" for v in shares.values()) + " |"
              for name, shares in profiles.items()], ""]
    if consequences:
        text += [
            "What it changes for the project, measured in the same run, interleaved the same way "
            "(`physics.run_pooltool` switched between stock and ours; both environments, and both "
            "same-seeded NewAgent twins, must produce the same states and actions):", "",
            "| measure | n | stock pooltool | ours | ratio |", "|---|---|---|---|---|", *consequences, ""]
    if a.compile_time:
        stock_wall, stock_cpu = first_shot("pt.simulate")
        fast_wall, fast_cpu = first_shot("fast_simulate.simulate")
        text += [
            "JIT compile time in a fresh environment: a process with an empty numba cache "
            "(`NUMBA_CACHE_DIR` a fresh directory) imports pool_marl and simulates one break; "
            "this compiles the pooltool kernels each path uses (and, for ours, our loop). "
            f"Stock pooltool: {stock_cpu:.0f} s of CPU for the process ({stock_wall:.0f} s wall for "
            f"the first shot under this load); ours: {fast_cpu:.0f} s of CPU ({fast_wall:.0f} s wall). "
            "On an idle core the wall time is about the CPU time. Later processes load the "
            "compiled code from the cache (`cache=True`).", ""]
    print("\n".join(text))
    if a.out:
        Path(a.out).write_text("\n".join(text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
