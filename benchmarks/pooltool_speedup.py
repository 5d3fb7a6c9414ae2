"""Stock pooltool 0.6.0 vs pool_marl's compiled shot (:mod:`pool_marl.engine`),
interleaved shot by shot.

Each shot is simulated by both from the same table, in alternating order (stock
first, then ours; ours first, then stock; ...), so machine load hits both alike; the
time is the CPU time of the simulating thread, from the table and the strike to the
simulated result: stock builds a ``System`` and simulates it; ours is the shot path's
call (``physics.compiled_logs``: the compiled loop's arrays from the table's, the loop,
its event log; what every shot whose System is not kept runs). Reports per kind of table (full-rack breaks, shots from
the tables of random games with their breaks left out, 3-ball tables) the speed-up,
events per second, and the cost per event against the floor: the collision-time kernels
the compiled loop solved for those shots, each timed alone in a compiled loop over the
shots' own ball states. ``--steps`` times ``env.step`` all in on both engines;
``--compile-time`` the first shot with an empty numba cache and a warm start, each in
its own process; ``--alone N`` ours alone on each set (no stock shot between ours, the
best of ``N`` passes), to compare trees of pool_marl with each other.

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
from numba import njit

import pool_marl.physics as physics
import pooltool as pt
from pool_marl import eight_ball_v0
from pool_marl.engine import shot as engine
from pool_marl.engine import collision_time
from pool_marl.engine.search import G_, R_, UR_, US_
from pool_marl.physics import build_system

from shot_sets import breaks, game_tables, layouts  # the bit-identity test's shot sets

_FIRST_SHOT = """
import time
import numpy as np
from pool_marl import Action, physics, rack
physics.simulate(rack(np.random.default_rng(0)), Action(6.0, 90.0), engine="{engine}")
print(time.process_time())
"""
"""A process's first shot; it prints its CPU seconds since the process started."""


def interleaved(shots) -> tuple[dict, int, np.ndarray, list]:
    """CPU seconds of stock and of ours over ``shots``, the number of events (null
    markers left out), the collision-time kernels ours solved (ball-ball, linear,
    circular, pocket) and our logs."""
    cpu = {False: 0.0, True: 0.0}
    n_events = 0
    calls = np.zeros(4, dtype=np.int64)
    logs = []
    for k, (state, action, max_events) in enumerate(shots):
        for fast in ((True, False) if k % 2 else (False, True)):
            c0 = time.thread_time()
            if fast:
                log = physics.compiled_logs([state], [action], max_events)[0]
            else:
                system = build_system(state, action)
                pt.simulate(system, inplace=True, max_events=max_events)
            cpu[fast] += time.thread_time() - c0
            if not fast:
                n_events += len(system.events) - 2
        if isinstance(log, str):  # handed to stock: what the shot path then runs
            c0 = time.thread_time()
            engine.stock_in_place(build_system(state, action), max_events, log)
            cpu[True] += time.thread_time() - c0
        else:
            calls += log.kernel_calls
            logs.append(log)
    return cpu, n_events, calls, logs


@njit(cache=True)
def _pairs(rvw, s, P, reps):
    """The ball-ball kernel on each state against the next, ``reps`` times (a checksum
    comes back, so that nothing is optimised away)."""
    x = 0.0
    n = rvw.shape[0]
    for _ in range(reps):
        for i in range(n):
            j = (i + 1) % n
            mi = P[US_] if s[i] == 2 else P[UR_]
            mj = P[US_] if s[j] == 2 else P[UR_]
            x += collision_time.ball_ball(rvw, i, rvw, j, s[i], s[j], mi, mj, P[G_], P[G_], P[R_])
    return x


@njit(cache=True)
def _objects(rvw, s, P, G, nl, nc, lo, hi, reps):
    """The table-object kernels of objects ``lo`` to ``hi`` on each state."""
    x = 0.0
    E = np.empty((1, 3, 3))
    for _ in range(reps):
        for i in range(rvw.shape[0]):
            mu = P[US_] if s[i] == 2 else P[UR_]
            for k in range(lo, hi):
                if k < nl:
                    x += collision_time.linear(rvw, i, s[i], G[k, 0], G[k, 1], G[k, 2], G[k, 3:6], G[k, 6:9],
                                               int(G[k, 9]), mu, P[G_], P[R_], E)
                elif k < nl + nc:
                    x += collision_time.circular(rvw, i, s[i], G[k, 0], G[k, 1], G[k, 2], mu, P[G_], P[R_])
                else:
                    x += collision_time.pocket(rvw, i, s[i], G[k, 0], G[k, 1], G[k, 2], mu, P[G_], P[R_])
    return x


def kernel_costs(logs) -> np.ndarray:
    """Seconds per call of each collision-time kernel (ball-ball, linear, circular,
    pocket) on the moving balls' states of these logs, in compiled loops."""
    from pool_marl.engine import loop as L

    states = [(log.LF[k, L.RVW_A0:L.RVW_A0 + 9].reshape(3, 3), log.LI[k, L.S_A0])
              for log in logs for k in range(log.n_events) if log.LI[k, L.S_A0] in (2, 3)]
    rng = np.random.default_rng(0)
    pick = rng.choice(len(states), size=min(400, len(states)), replace=False)
    rvw = np.array([states[i][0] for i in pick])
    s = np.array([states[i][1] for i in pick], dtype=np.int64)
    b = pt.Ball.create("x").params
    P = np.array([b.R, b.m, b.u_s, b.u_sp, b.u_r, b.g, b.e_b, b.f_c, b.e_c])
    G, cnt, _ = engine._geometry(build_system(_any_state()).table)
    nl, nc, npk = (int(x) for x in cnt)
    _pairs(rvw[:2], s[:2], P, 1)
    for lo, hi in ((0, nl), (nl, nl + nc), (nl + nc, nl + nc + npk)):
        _objects(rvw[:2], s[:2], P, G, nl, nc, lo, hi, 1)
    reps = 20
    c0 = time.thread_time()
    _pairs(rvw, s, P, reps)
    costs = [(time.thread_time() - c0) / (reps * len(rvw))]
    for lo, hi in ((0, nl), (nl, nl + nc), (nl + nc, nl + nc + npk)):
        c0 = time.thread_time()
        _objects(rvw, s, P, G, nl, nc, lo, hi, reps)
        costs.append((time.thread_time() - c0) / (reps * len(rvw) * (hi - lo)))
    return np.array(costs)


def _any_state():
    from pool_marl import TableState

    return TableState.from_layout({"cue": (0.5, 0.5)})


def env_steps(shots, seed: int) -> dict:
    """CPU seconds of ``env.step`` from each shot's table (reset to it), stock and ours
    (``physics.ENGINE`` switched), alternating which goes first; the two environments
    must end in the same state."""
    envs = {False: eight_ball_v0.env(), True: eight_ball_v0.env()}
    cpu = {False: 0.0, True: 0.0}
    for k, (state, action, _) in enumerate(shots):
        layout = {b: state.position(b) for b in state.balls_on_table()}
        for fast in ((True, False) if k % 2 else (False, True)):
            env = envs[fast]
            env.reset(seed=seed + k, options={"layout": layout})
            physics.ENGINE = "compiled" if fast else "stock"
            c0 = time.thread_time()
            env.step(action.to_array())
            cpu[fast] += time.thread_time() - c0
        assert envs[False].unwrapped.table_state == envs[True].unwrapped.table_state
    physics.ENGINE = "compiled"
    return cpu


def alone(shots, passes: int) -> float:
    """CPU seconds per shot of ours alone over ``shots``: the best of ``passes`` passes."""
    best = np.inf
    for _ in range(passes):
        c0 = time.thread_time()
        for state, action, max_events in shots:
            physics.compiled_logs([state], [action], max_events)
        best = min(best, time.thread_time() - c0)
    return best / len(shots)


def process_cpu(engine_name: str, cold: bool) -> tuple[float, float]:
    """CPU seconds of a process that imports pool_marl and simulates one break, with an
    empty numba cache (``cold``) or this environment's: until the break is simulated,
    and the whole process (its exit included)."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run([sys.executable, "-c", _FIRST_SHOT.replace("{engine}", engine_name)], check=True,
                             capture_output=True, text=True, env=env).stdout
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return float(out.split()[-1]), (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--breaks", type=int, default=30)
    p.add_argument("--games", type=int, default=3, help="random games whose tables are shot from")
    p.add_argument("--three-ball", type=int, default=150)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=0, help="env.step timings on 3-ball tables (0: skip)")
    p.add_argument("--compile-time", action="store_true")
    p.add_argument("--alone", type=int, default=0, metavar="N",
                   help="also time ours alone on each set, the best of N passes (0: skip)")
    p.add_argument("--out")
    a = p.parse_args(argv)
    interleaved(breaks(1, a.seed + 99))  # load the compiled code of both from numba's cache
    families = {
        "full-rack breaks": breaks(a.breaks, a.seed),
        "mid-game tables (random games, breaks left out)": [
            s for s in game_tables(a.games, a.seed + 1000) if s[0].shot_count > 0],
        "3-ball tables": layouts(a.three_ball, a.seed + 2000, n_balls=3),
    }
    load0 = os.getloadavg()[0]
    stock0 = engine.STATS["stock"]
    rows, floor_rows, alone_rows = [], [], []
    for name, shots in families.items():
        cpu, n_events, calls, logs = interleaved(shots)
        costs = kernel_costs(logs)
        floor = float(calls @ costs)
        rows.append(f"| {name} | {len(shots)} | {n_events / len(shots):.0f} | {cpu[False]:.2f} s | {cpu[True]:.3f} s "
                    f"| **{cpu[False] / cpu[True]:.1f}x** | {n_events / cpu[False]:,.0f} | {n_events / cpu[True]:,.0f} |")
        floor_rows.append(f"| {name} | {1e6 * cpu[False] / n_events:.0f} | {1e6 * cpu[True] / n_events:.1f} "
                          f"| {1e6 * floor / n_events:.1f} | {calls.sum() / n_events:.1f} "
                          f"| {' / '.join(f'{1e6 * c:.2f}' for c in costs)} |")
        if a.alone:
            alone_rows.append(f"| {name} | {len(shots)} | {1e6 * alone(shots, a.alone):.0f} |")
    handed = engine.STATS["stock"] - stock0
    consequences = []
    if a.steps:
        cpu = env_steps(layouts(a.steps, a.seed + 4000, n_balls=3), a.seed)
        consequences.append(f"| `env.step` all in, 3-ball tables | {a.steps} | {a.steps / cpu[False]:.0f} "
                            f"| {a.steps / cpu[True]:.0f} | **{cpu[False] / cpu[True]:.1f}x** |")
    load1 = os.getloadavg()[0]
    cmd = (f"uv run python benchmarks/pooltool_speedup.py --breaks {a.breaks} --games {a.games} "
           f"--three-ball {a.three_ball} --seed {a.seed}" + (f" --steps {a.steps}" if a.steps else "")
           + (" --compile-time" if a.compile_time else "") + (f" --alone {a.alone}" if a.alone else ""))
    text = [
        "# pooltool 0.6.0 vs pool_marl's compiled shot (`pool_marl/engine/`)", "",
        f"Command: `{cmd}`. Every shot is simulated by both from the same table and strike, "
        f"alternating which goes first, so machine load hits both alike; times are the CPU time "
        f"of the simulating thread, from the table to the simulated result (stock: a System built "
        f"and simulated; ours: the compiled loop's arrays built from the table, the loop and its "
        f"event log, no System). The machine was shared with other jobs (2 cores, load average "
        f"{load0:.1f} at the start, {load1:.1f} at the end): the ratios are the result, not "
        f"the absolute times. The events of both are bit-identical (`tests/pool_marl/test_engine.py`). "
        f"Shots handed to stock pooltool in this run: {handed}.", "",
        "| shots | n | events/shot | stock CPU | ours CPU | speed-up | stock events/s | ours events/s |",
        "|---|---|---|---|---|---|---|---|", *rows, "",
        "Cost per event against the floor: the collision-time kernels the compiled loop solved "
        "for these shots (pooltool's `solve.*` as `pool_marl/engine/collision_time.py` writes them "
        "out, which every entry of its caches needs), each "
        "timed alone in a compiled loop over moving ball states of the same shots, times how often "
        "ours called it:", "",
        "| shots | stock µs/event | ours µs/event | kernels alone µs/event | kernels per event "
        "| µs per call (ball-ball / linear / circular / pocket) |",
        "|---|---|---|---|---|---|", *floor_rows, ""]
    if alone_rows:
        text += [f"Ours alone (no stock shot between ours), CPU µs a shot, the best of {a.alone} passes over each "
                 "set:", "", "| shots | n | ours alone µs/shot |", "|---|---|---|", *alone_rows, ""]
    if consequences:
        text += ["`env.step` (prepare, simulate, judge, observation), CPU time, interleaved the same way "
                 "(`physics.ENGINE` switched; both environments must end in the same state):", "",
                 "| measure | n | stock steps/s | ours steps/s | ratio |", "|---|---|---|---|---|",
                 *consequences, ""]
    if a.compile_time:
        stock_cold, ours_cold = process_cpu("stock", True), process_cpu("compiled", True)
        ours_warm = process_cpu("compiled", False)
        text += [
            "A fresh process that imports pool_marl and simulates one break, CPU seconds from the "
            "process's start until the break is simulated (and of the whole process, its exit "
            "included): with an empty numba cache (`NUMBA_CACHE_DIR` a fresh directory), stock "
            f"pooltool {stock_cold[0]:.0f} s ({stock_cold[1]:.0f} s), ours {ours_cold[0]:.0f} s "
            f"({ours_cold[1]:.0f} s): this compiles the pooltool kernels each path uses and, for ours, "
            f"the compiled loop; with the cache warm, ours {ours_warm[0]:.1f} s ({ours_warm[1]:.1f} s), "
            "imports included.", ""]
    print("\n".join(text))
    if a.out:
        Path(a.out).write_text("\n".join(text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
