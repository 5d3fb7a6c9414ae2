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

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "pool_marl"))
from test_fast_simulate import breaks, game_tables, layouts  # noqa: E402  (the test's shot sets)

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


def new_agent_decisions(n_games: int, max_decisions: int, seed: int) -> tuple[list[float], list[float]]:
    """Seconds of NewAgent's decisions in self-play games (Table I noise), each decision
    made twice from the same observation by two same-seeded players, one on stock
    pooltool and one on ours, alternating which goes first; their actions must agree."""
    times = {False: [], True: []}
    for g in range(n_games):
        env = eight_ball_v0.env(noise=True)
        env.reset(seed=seed + g)
        twins = {a: {f: agents.make("new", seed=(seed + g) * 10 + i) for f in (False, True)}
                 for i, a in enumerate(env.possible_agents)}
        n = 0
        for agent in env.agent_iter():
            obs, _, term, trunc, _ = env.last()
            if term or trunc or n >= max_decisions:
                break
            acts = {}
            for fast in ((True, False) if n % 2 else (False, True)):
                _using(fast)
                t0 = time.perf_counter()
                acts[fast] = np.asarray(twins[agent][fast].act(obs))
                times[fast].append(time.perf_counter() - t0)
            assert np.array_equal(acts[False], acts[True]), (acts[False], acts[True])
            _using(True)
            env.step(acts[True])
            n += 1
        env.close()
    _using(True)
    return times[False], times[True]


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
    p.add_argument("--decisions", type=int, default=0, help="NewAgent decisions per game (0: skip)")
    p.add_argument("--agent-games", type=int, default=2)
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
        wall, cpu, n_events = interleaved(shots)
        rows.append(f"| {name} | {len(shots)} | {n_events / len(shots):.0f} | {cpu[False]:.2f} s | {cpu[True]:.2f} s "
                    f"| **{cpu[False] / cpu[True]:.2f}x** | {wall[False]:.2f} s | {wall[True]:.2f} s "
                    f"| {wall[False] / wall[True]:.2f}x |")
    consequences = []
    if a.steps:
        for name, shots in (("full rack (the break)", breaks(a.steps, a.seed + 3000)),
                            ("3-ball table", layouts(a.steps, a.seed + 4000, n_balls=3))):
            stock, fast = env_steps(shots, a.seed)
            consequences.append(f"| env steps per second, {name} | {len(stock)} | {1 / np.mean(stock):.1f} "
                                f"| {1 / np.mean(fast):.1f} | {np.mean(stock) / np.mean(fast):.2f}x |")
    if a.decisions:
        stock, fast = new_agent_decisions(a.agent_games, a.decisions, a.seed + 5000)
        consequences.append(f"| NewAgent median decision (s) | {len(stock)} | {np.median(stock):.2f} "
                            f"| {np.median(fast):.2f} | {np.median(stock) / np.median(fast):.2f}x |")
    load1 = os.getloadavg()[0]
    cmd = (f"uv run python benchmarks/pooltool_speedup.py --breaks {a.breaks} --games {a.games} "
           f"--three-ball {a.three_ball} --seed {a.seed}" + (" --compile-time" if a.compile_time else "")
           + (f" --steps {a.steps}" if a.steps else "")
           + (f" --decisions {a.decisions} --agent-games {a.agent_games}" if a.decisions else ""))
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
