"""What the referee adds when players run isolated: per decision, per game, per match.

    uv run python benchmarks/referee_overhead.py [--decisions 3000] [--starts 10] [--games 4]

1. The round trip of a decision: ``RemotePlayer.act`` on a real observation against a
   constant engine (this file run with ``--engine``: stdlib only, it answers at once),
   and against ``random`` hosted by ``evaluation.player_host``, next to the same
   RandomAgent called in this process (interleaved, so machine load hits all alike).
2. The fixed cost of a game per player: starting its process (spawn or fork, ``hello``,
   ``new_game``) and ending it (``game_over``, ``quit``, every process reaped), for
   ``new`` and ``basic_pro`` forked from the zygote (``auto``, where namespaces exist)
   and, twice, started as a fresh program (``process``, an import of pooltool each).
3. NewAgent vs BasicAgentPro, the same seeds, each game played isolated (``auto``) and
   in this process (``none``), interleaved (the order alternates), records compared.

The overhead of isolation in a game is its fixed cost (2) for both players plus its
decisions times the round trip (1); (3) measures the whole, which machine load makes
noisy to a few per cent on a shared machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time


def engine() -> None:
    """The constant engine: the protocol's answers, nothing else."""
    for line in sys.stdin:
        t = json.loads(line)["type"]
        if t == "hello":
            out = {"type": "hello", "protocol": 1, "name": "constant"}
        elif t == "new_game":
            out = {"type": "ready"}
        elif t == "act":
            out = {"type": "action", "action": [2.0, 90.0, 0.0, 0.0, 0.0]}
        elif t == "quit":
            return
        else:
            continue
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


def _row(name: str, ts: list[float], unit: float = 1e6) -> str:
    ts = sorted(ts)
    return (f"| {name} | {len(ts)} | {unit * statistics.median(ts):.0f} | {unit * statistics.fmean(ts):.0f} | "
            f"{unit * ts[int(0.99 * len(ts))]:.0f} |")


def round_trips(n: int) -> dict[str, list[float]]:
    import agents
    from evaluation.config import PlayerSpec
    from evaluation.remote import RemotePlayer
    from evaluation.runner import host_command
    from evaluation.sandbox import Isolation
    from pool_marl import eight_ball_v0
    from evaluation.settings import GameSettings

    settings = GameSettings()
    env = eight_ball_v0.env()
    env.reset(seed=1)
    obs = env.observe("player_0")
    iso = Isolation("auto")
    const = RemotePlayer([sys.executable, __file__, "--engine"], 0, settings, iso, "constant")
    hosted = RemotePlayer(host_command(PlayerSpec("random"), "classroom"), 0, settings, iso, "random")
    for p in (const, hosted):
        p.start()
        p.reset(1)
    local = agents.make("random")
    local.reset(1)
    times: dict[str, list[float]] = {"constant engine (round trip)": [], "random, hosted": [], "random, in process": []}
    for _ in range(n):
        for name, p in zip(times, (const, hosted, local)):
            t = time.perf_counter()
            p.act(obs)
            times[name].append(time.perf_counter() - t)
    const.close()
    hosted.close()
    return times


def starts(n: int, fresh: int) -> tuple[dict[str, list[float]], float]:
    """Start + end times of hosted players (ms lists by row) and the zygote's own start."""
    from evaluation.config import PlayerSpec
    from evaluation.remote import RemotePlayer
    from evaluation.runner import host_command
    from evaluation.sandbox import Isolation
    from evaluation.settings import GameSettings

    settings = GameSettings()
    rows: dict[str, list[float]] = {}
    first = None

    def one(spec: str, iso: Isolation) -> tuple[float, float]:
        p = RemotePlayer(host_command(PlayerSpec(spec), "classroom"), 0, settings, iso, spec)
        t0 = time.perf_counter()
        p.start()
        p.reset(1)
        t1 = time.perf_counter()
        p.close()
        return t1 - t0, time.perf_counter() - t1

    auto = Isolation("auto")
    first = sum(one("random", auto))  # starts the zygote (its imports, once per worker)
    for i in range(n):
        for spec in ("new", "basic_pro"):
            s, e = one(spec, auto)
            rows.setdefault(f"{spec}, forked from the zygote: start", []).append(s)
            rows.setdefault(f"{spec}, forked from the zygote: end", []).append(e)
            if i < fresh:
                s, e = one(spec, Isolation("process"))
                rows.setdefault(f"{spec}, a fresh program (`process`): start", []).append(s)
                rows.setdefault(f"{spec}, a fresh program (`process`): end", []).append(e)
    return rows, first


def match(games: int, seed: int) -> list[dict]:
    """Per game: seed, isolated and in-process wall time, decisions, same record?"""
    from evaluation.config import GameTask, PlayerSpec
    from evaluation.runner import run_task
    from evaluation.sandbox import Isolation
    from evaluation.settings import GameSettings

    def strip(record) -> dict:
        r = record.to_dict()
        r["meta"].pop("timing", None)
        for s in r["shots"]:
            s.pop("decision_time", None)
        return r

    out = []
    for g in range(games):
        walls: dict[str, float] = {}
        recs: dict[str, dict] = {}
        modes = ("auto", "none") if g % 2 == 0 else ("none", "auto")
        for mode in modes:
            task = GameTask(key="bench", index=g, seed=seed + g, players=(PlayerSpec("new"), PlayerSpec("basic_pro")),
                            group="solid" if g % 4 < 2 else "stripe", settings=GameSettings(decision_timeout=None),
                            isolation=Isolation(mode))
            t0 = time.perf_counter()
            recs[mode] = run_task(task)
            walls[mode] = time.perf_counter() - t0
        out.append({"seed": seed + g, "isolated_s": walls["auto"], "in_process_s": walls["none"],
                    "decisions": len(recs["none"].shots), "same": strip(recs["auto"]) == strip(recs["none"]),
                    "decision_s": sum(s.decision_time for s in recs["none"].shots)})
        print(f"game {g}: {out[-1]}", file=sys.stderr, flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--decisions", type=int, default=3000)
    ap.add_argument("--starts", type=int, default=10, help="games' starts and ends timed per hosted player")
    ap.add_argument("--fresh", type=int, default=2, help="of which also as a fresh program")
    ap.add_argument("--games", type=int, default=4, help="NewAgent vs BasicAgentPro games, each played twice")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--engine", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.engine:
        engine()
        return
    from evaluation.sandbox import namespaces_error

    load0 = os.getloadavg()
    t_all = time.perf_counter()
    print(f"isolation auto: {'namespaces' if namespaces_error() is None else f'process ({namespaces_error()})'}; "
          f"load average (1, 5, 15 min) before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}\n")
    print("## The round trip of a decision\n")
    print("| player | decisions | median (µs) | mean (µs) | 99th percentile (µs) |")
    print("|---|---|---|---|---|")
    trips = round_trips(args.decisions)
    for name, ts in trips.items():
        print(_row(name, ts))
    print("\n## The fixed cost of a game, per player\n")
    rows, first = starts(args.starts, args.fresh)
    print(f"The zygote's own start (its imports; once per worker, with the first player's start and end): "
          f"{first:.2f} s\n")
    print("| player | games | median (ms) | mean (ms) | max (ms) |")
    print("|---|---|---|---|---|")
    for name, ts in rows.items():
        print(f"| {name} | {len(ts)} | {1e3 * statistics.median(ts):.0f} | {1e3 * statistics.fmean(ts):.0f} | "
              f"{1e3 * max(ts):.0f} |")
    fixed = sum(statistics.median(rows[f"{s}, forked from the zygote: {k}"]) for s in ("new", "basic_pro")
                for k in ("start", "end"))
    trip = statistics.median(trips["constant engine (round trip)"])
    if args.games:
        print("\n## NewAgent vs BasicAgentPro, each game isolated and in this process\n")
        games = match(args.games, args.seed)
        print("| seed | decisions | isolated (s) | in process (s) | difference | same record |")
        print("|---|---|---|---|---|---|")
        for g in games:
            print(f"| {g['seed']} | {g['decisions']} | {g['isolated_s']:.1f} | {g['in_process_s']:.1f} | "
                  f"{100 * (g['isolated_s'] / g['in_process_s'] - 1):+.1f} % | {'yes' if g['same'] else 'NO'} |")
        iso, inp = sum(g["isolated_s"] for g in games), sum(g["in_process_s"] for g in games)
        n = sum(g["decisions"] for g in games)
        bound = len(games) * fixed + n * trip
        print(f"\nTotal: isolated {iso:.1f} s, in process {inp:.1f} s: {100 * (iso / inp - 1):+.1f} % "
              f"(machine load moves this by a few per cent either way).\n"
              f"Computed overhead: {len(games)} games x {1e3 * fixed:.0f} ms (start and end of both players, "
              f"medians above) + {n} decisions x {1e6 * trip:.0f} µs (round trip) = {bound:.2f} s, "
              f"{100 * bound / inp:.2f} % of the in-process wall time ({inp / len(games):.1f} s a game).")
    load1 = os.getloadavg()
    print(f"\nLoad average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}; total {time.perf_counter() - t_all:.0f} s.")


if __name__ == "__main__":
    main()
