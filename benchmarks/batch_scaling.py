"""The batch call on 1 thread vs 2, and the planners' decision time before/after it.

Shots: 64 of each set (full-rack breaks, mid-game tables of random games, 3-ball
tables; ``shot_sets.py``) through ``pool_marl.batch.simulate_batch``, one batch a set,
on 1 and 2 threads, and through the serial loop (one ``simulate_and_judge`` a shot),
in turn (the order reversed every other round), ``--rounds`` times; wall time and the process's
CPU time (every thread), and the outcomes checked equal. The speed-up is the ratio of
the summed wall times, and also the median of the rounds' own ratios (each round's pair
of batches a few milliseconds apart: the machine's speed drifting between rounds
cancels out); against the serial loop too. One more pass on 1 thread times the
compiled loop itself (``engine.loop.run_tables``, CPU time of the thread) against the whole
batch: the rest is Python (preparing, building the arrays, reading the log, judging),
which holds the GIL: one thread's Python runs while another's compiled loop does, so
on 2 idle cores 2 threads give at most min(2, 1 / Python share, 1 / the longest shot's
share) (the Python of all shots in turn; a shot is never split between threads).
Before each round, the compiled loop alone (the set in one call, no Python per shot)
runs on 1 new thread and then on each of 2 at once: the median of its ratios says what
two threads gave this set's shots on this machine meanwhile (2.00x on two idle cores),
the ceiling of the batch call's speed-up.

Decisions: NewAgent and the champion on the same mid-game positions, a fresh player
seeded per position, each configuration in its own process: the agents of git ``--before``
(the one-shot-at-a-time look-ahead; with ``--whole-tree`` its pool_marl too, e.g. the
commit before the compiled engine: ``--before accb038 --whole-tree``) and this tree's on
1 and 2 threads; the actions must be identical; median decision time of each.

    uv run python benchmarks/batch_scaling.py --out benchmarks/results/batch_scaling.md
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path


from timing import report

ROOT = Path(__file__).resolve().parents[1]


def shot_sets(seed: int, n: int) -> dict:
    from shot_sets import breaks, game_tables, layouts

    mid = [s for s in game_tables(8, seed + 1000) if s[0].shot_count > 0]
    return {"full-rack breaks": breaks(n, seed), "mid-game tables": mid[:n],
            "3-ball tables": layouts(n, seed + 2000, n_balls=3)}


def run_batch(shots, threads: int | None):
    """The shots in one batch call on ``threads`` threads (None: the serial loop, one
    ``simulate_and_judge`` a shot); their outcomes, wall and CPU seconds."""
    from pool_marl import simulate_and_judge
    from pool_marl.batch import simulate_batch

    states, actions = [s for s, _, _ in shots], [a for _, a, _ in shots]
    t0, c0 = time.perf_counter(), time.process_time()
    if threads is None:
        out = [simulate_and_judge(s, x, rules="classroom") for s, x in zip(states, actions)]
    else:
        out = simulate_batch(states, actions, rules="classroom", threads=threads)
    return out, time.perf_counter() - t0, time.process_time() - c0


def compiled_share(shots) -> tuple[float, float]:
    """The share of a batch's CPU time on 1 thread in the compiled loop
    (``engine.loop.run_tables``), and the longest shot's loop (timed alone, in the serial
    loop's one call a shot) against that batch's CPU time."""
    import pool_marl.engine.loop as L

    run, spent = L.run_tables, []

    def timed(*a):
        t = time.thread_time()
        try:
            return run(*a)
        finally:
            spent.append(time.thread_time() - t)

    L.run_tables = timed
    try:
        t = time.thread_time()
        run_batch(shots, 1)
        total = time.thread_time() - t
        share = sum(spent) / total
        spent.clear()
        run_batch(shots, None)
    finally:
        L.run_tables = run
    return share, max(spent) / total


def machine_pair(shots) -> float:
    """What two threads give on this machine right now for the compiled loop alone, on
    these shots without Python per shot or the GIL in the way: the whole set in one
    ``physics.compiled_logs`` call on one new thread, then on each of two at the same
    time; the ratio of the work done per second (2 on two idle cores; less where a
    virtual machine's cores are shared, or where one thread alone runs faster than two
    together)."""
    import threading

    from pool_marl.physics import MAX_EVENTS, compiled_logs

    states, played = [s for s, _, _ in shots], [x for _, x, _ in shots]

    def on(k: int) -> float:
        threads = [threading.Thread(target=compiled_logs, args=(states, played, MAX_EVENTS)) for _ in range(k)]
        t = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        return time.perf_counter() - t

    return 2 * on(1) / on(2)


def shots_table(a) -> list[str]:
    sets = shot_sets(a.seed, a.shots)
    run_batch(sets["3-ball tables"][:4], 2)  # warm: the JIT cache loaded, the pool started
    lines = [f"### The batch call, {a.shots} shots a set, {a.rounds} rounds (the serial loop, 1 and 2 threads, "
             "in turn)", "",
             "| set | shots | serial loop wall s | 1 thread wall s | 2 threads wall s | speed-up (wall) "
             "| median of the rounds' speed-ups | 2 threads against the serial loop (median) "
             "| CPU s 1 / 2 | cores used (CPU / wall, 2 threads) | compiled loop share of the CPU (1 thread) "
             "| longest shot's share | bound on 2 idle cores | the compiled loop alone on 2 threads meanwhile |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, shots in sets.items():
        wall, cpu = {None: [], 1: [], 2: []}, {None: [], 1: [], 2: []}
        ref = None
        machine = []
        for r in range(a.rounds):
            machine.append(machine_pair(shots))
            for t in ((None, 1, 2) if r % 2 == 0 else (2, 1, None)):
                out, w, c = run_batch(shots, t)
                wall[t].append(w)
                cpu[t].append(c)
                if ref is None:
                    ref = out
                elif out != ref:
                    raise SystemExit(f"{name}: outcomes differ between thread counts")
        share, longest = compiled_share(shots)
        w1, w2 = sum(wall[1]), sum(wall[2])
        paired = statistics.median(x / y for x, y in zip(wall[1], wall[2]))
        serial = statistics.median(x / y for x, y in zip(wall[None], wall[2]))
        lines.append(f"| {name} | {len(shots)} | {sum(wall[None]) / a.rounds:.4f} | {w1 / a.rounds:.4f} | "
                     f"{w2 / a.rounds:.4f} | {w1 / w2:.2f}x | {paired:.2f}x | {serial:.2f}x | "
                     f"{sum(cpu[1]) / a.rounds:.4f} / {sum(cpu[2]) / a.rounds:.4f} | {sum(cpu[2]) / w2:.2f} | "
                     f"{share:.0%} | {longest:.0%} | {min(2, 1 / (1 - share), 1 / longest):.2f}x | "
                     f"{statistics.median(machine):.2f}x |")
    return lines


DECIDE = """
import json, sys, time
sys.path.insert(0, {agents_root!r})
import numpy as np
import agents
from pool_marl import decode_observation
names, threads, rules = {names!r}, {threads!r}, {rules!r}
positions = [np.array(p) for p in json.loads(open({positions!r}).read())]
out = {{}}
for name in names:
    kw = {{}} if threads is None else {{"threads": threads}}
    rows = []
    for k, obs in enumerate(positions):
        player = agents.make(name, seed=1000 + k, rules=rules, **kw)
        t, c = time.perf_counter(), time.process_time()
        a = player.act(obs)
        dt, dc = time.perf_counter() - t, time.process_time() - c
        rows.append(((dt, dc), np.asarray(a, dtype=float).tolist() if isinstance(a, (np.ndarray, list)) else repr(a)))
    out[name] = rows
print(json.dumps(out))
"""


def positions(seed: int, n: int, rules: str) -> list[list[float]]:
    """Observations of the shooter at mid-game tables of random games under ``rules``
    (under the standard rules ball in hand among them, where a game had it)."""
    from pool_marl import encode_observation

    from shot_sets import sampled_games

    tables = [s for s, _ in sampled_games(rules, 12, seed + 3000) if s.shot_count > 0 and s.pocketed[1:].sum() >= 2]
    step = max(1, len(tables) // n)
    return [encode_observation(s, s.shooter, extended=rules == "standard").tolist() for s in tables[::step][:n]]


def decide(agents_root: Path, names: list[str], threads: int | None, rules: str, pos_file: Path) -> dict:
    code = DECIDE.format(agents_root=str(agents_root), names=names, threads=threads, rules=rules,
                         positions=str(pos_file))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    if res.returncode:
        raise SystemExit(res.stderr)
    return json.loads(res.stdout.strip().splitlines()[-1])


def decisions_table(a, rules: str) -> list[str]:
    names = ["new", "champion"]
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "before"
        old.mkdir()
        parts = ["agents", "pool_marl"] if a.whole_tree else ["agents"]
        archive = subprocess.run(["git", "archive", a.before, *parts], cwd=ROOT, capture_output=True, check=True)
        with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as t:
            t.extractall(old, filter="data")
        pos_file = Path(tmp) / "positions.json"
        pos_file.write_text(json.dumps(positions(a.seed, a.positions, rules)))
        configs = {f"before ({a.before})": (old, None), "1 thread": (ROOT, 1), "2 threads": (ROOT, 2)}
        times: dict = {c: {n: [] for n in names} for c in configs}
        actions: dict = {}
        order = list(configs)
        for r in range(a.decision_rounds):
            for c in (order if r % 2 == 0 else order[::-1]):
                res = decide(configs[c][0], names, configs[c][1], rules, pos_file)
                for n in names:
                    times[c][n].append([t for t, _ in res[n]])
                    acts = [x for _, x in res[n]]
                    if actions.setdefault(n, acts) != acts:
                        raise SystemExit(f"{n} ({rules}): {c} decides differently")
    lines = [f"### Median decision time, {rules} rules, {a.positions} mid-game positions, {a.decision_rounds} "
             "rounds (a position's fastest round; wall s / CPU s of every thread; actions identical in every "
             "configuration)", "",
             "| player | " + " | ".join(configs) + " | before / 2 threads (wall) |",
             "|---|" + "---:|" * (len(configs) + 1)]
    first = next(iter(configs))
    for n in names:
        med = {c: [statistics.median(min(t[k] for t in ts) for ts in zip(*times[c][n])) for k in (0, 1)]
               for c in configs}
        lines.append(f"| {n} | " + " | ".join(f"{med[c][0]:.3f} / {med[c][1]:.3f}" for c in configs)
                     + f" | {med[first][0] / med['2 threads'][0]:.2f}x |")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--shots", type=int, default=64)
    p.add_argument("--rounds", type=int, default=25, help="rounds of 1 and 2 threads, alternating, per set")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--positions", type=int, default=12)
    p.add_argument("--decision-rounds", type=int, default=2)
    p.add_argument("--before", default="f2ba1b5",
                   help="git ref of the agents before the batch call (default: the last commit before it)")
    p.add_argument("--rules", nargs="+", default=["classroom", "standard"], help="rulesets of the decisions")
    p.add_argument("--skip-decisions", action="store_true")
    p.add_argument("--skip-shots", action="store_true", help="only the decisions")
    p.add_argument("--whole-tree", action="store_true",
                   help="--before's pool_marl too, not only its agents (e.g. the engine's parent commit)")
    p.add_argument("--out")
    a = p.parse_args(argv)
    load = os.getloadavg()
    lines = ["# The batch call: 1 thread vs 2", "",
             f"`uv run python benchmarks/batch_scaling.py {' '.join(sys.argv[1:] if argv is None else argv)}`", "",
             f"{os.cpu_count()} CPUs, load average at the start {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} "
             "(1 / 5 / 15 min).", ""]
    lines += [] if a.skip_shots else shots_table(a)
    for rules in [] if a.skip_decisions else a.rules:
        lines += [""] + decisions_table(a, rules)
    load = os.getloadavg()
    lines += ["", f"Load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}."]
    return report(lines, a.out)


if __name__ == "__main__":
    sys.exit(main())
