"""What the referee adds to a decision: the protocol's round trip (encode, pipe, decode).

    uv run python benchmarks/referee_overhead.py [--decisions 3000]

Times ``RemotePlayer.act`` on a real observation against (1) a constant engine (this
file run with ``--engine``: stdlib only, it answers the same action at once), so the
time is the round trip alone; (2) ``random`` hosted by ``evaluation.player_host``
(the round trip plus RandomAgent's own act), next to (3) the same RandomAgent called
in this process. Interleaved in rounds so machine load hits all alike. Also times the
start and end of a player process (once a game per player).
"""

from __future__ import annotations

import argparse
import json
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--decisions", type=int, default=3000)
    ap.add_argument("--engine", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.engine:
        engine()
        return

    import agents
    from evaluation.remote import RemotePlayer
    from evaluation.runner import host_command
    from evaluation.config import PlayerSpec
    from evaluation.sandbox import Isolation, namespaces_error
    from pool_marl import eight_ball_v0
    from evaluation.settings import GameSettings

    settings = GameSettings()
    env = eight_ball_v0.env()
    env.reset(seed=1)
    obs = env.observe("player_0")
    iso = Isolation("auto")
    t0 = time.perf_counter()
    const = RemotePlayer([sys.executable, __file__, "--engine"], 0, settings, iso, "constant")
    const.start()
    const.reset(1)
    start_const = time.perf_counter() - t0
    t0 = time.perf_counter()
    hosted = RemotePlayer(host_command(PlayerSpec("random"), "classroom"), 0, settings, iso, "random")
    hosted.start()
    hosted.reset(1)
    start_hosted = time.perf_counter() - t0
    local = agents.make("random")
    local.reset(1)
    times: dict[str, list[float]] = {"constant engine (round trip)": [], "random, hosted": [], "random, in process": []}
    for _ in range(args.decisions):
        for name, p in (("constant engine (round trip)", const), ("random, hosted", hosted),
                        ("random, in process", local)):
            t = time.perf_counter()
            p.act(obs)
            times[name].append(time.perf_counter() - t)
    t0 = time.perf_counter()
    const.close()
    end_const = time.perf_counter() - t0
    hosted.close()
    print(f"isolation: {'namespaces' if iso.uses_namespaces() else 'process'}"
          f"{'' if namespaces_error() is None else f' ({namespaces_error()})'}; {args.decisions} decisions each\n")
    print("| player | median (µs) | mean (µs) | 99th percentile (µs) |")
    print("|---|---|---|---|")
    for name, ts in times.items():
        ts = sorted(ts)
        print(f"| {name} | {1e6 * statistics.median(ts):.0f} | {1e6 * statistics.fmean(ts):.0f} | "
              f"{1e6 * ts[int(0.99 * len(ts))]:.0f} |")
    print(f"\nstart (spawn, hello, new_game): constant engine {start_const:.3f} s, hosted random {start_hosted:.2f} s; "
          f"end (quit, kill, reap): {end_const:.3f} s")


if __name__ == "__main__":
    main()
