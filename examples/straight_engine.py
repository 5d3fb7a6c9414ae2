#!/usr/bin/env python3
"""A pool engine written against the pool-arena engine protocol only (docs/protocol.md).

It imports nothing of pool_marl: the standard library and numpy. Each shot it aims the
cue ball straight at the nearest ball it may hit (its group's, any but the 8 on an open
table, the 8 once its group is cleared), at a fixed speed. Classroom rules only.

    pool-arena match "exec:python examples/straight_engine.py" random --games 4
    pool-arena match "exec:python examples/straight_engine.py --speed 3" basic --games 4
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

PROTOCOL = 1
SOLIDS, STRIPES, EIGHT = range(1, 8), range(9, 16), 8


def aim(observation: list[float], speed: float) -> list[float]:
    """Five numbers (V0, phi, theta, a, b): straight at the nearest legal ball."""
    obs = np.asarray(observation, dtype=np.float64)
    balls = obs[:48].reshape(16, 3)  # x, y, pocketed for cue, 1..15
    group, cleared = int(obs[49]), obs[50] == 1.0
    if cleared:
        targets = [EIGHT]
    elif group == 1:
        targets = list(SOLIDS)
    elif group == 2:
        targets = list(STRIPES)
    else:
        targets = [*SOLIDS, *STRIPES]
    cue = balls[0, :2]
    on_table = [b for b in targets if balls[b, 2] == 0.0] or [b for b in range(1, 16) if balls[b, 2] == 0.0]
    if not on_table:
        return [speed, 90.0, 0.0, 0.0, 0.0]
    target = min(on_table, key=lambda b: float(np.hypot(*(balls[b, :2] - cue))))
    dx, dy = balls[target, :2] - cue
    phi = math.degrees(math.atan2(dy, dx)) % 360.0
    return [speed, phi, 0.0, 0.0, 0.0]


def send(message: dict) -> None:
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=2.5, help="cue speed in m/s (default 2.5)")
    args = ap.parse_args()
    for line in sys.stdin:
        msg = json.loads(line)
        kind = msg["type"]
        if kind == "hello":
            if msg["protocol"] != PROTOCOL:
                print(f"straight_engine speaks protocol {PROTOCOL}, not {msg['protocol']}", file=sys.stderr)
                return 1
            send({"type": "hello", "protocol": PROTOCOL, "name": "straight"})
        elif kind == "new_game":
            if msg["rules"] != "classroom":
                send({"type": "error", "reason": f"straight_engine plays classroom rules, not {msg['rules']}"})
            else:
                send({"type": "ready"})
        elif kind == "act":
            send({"type": "action", "action": aim(msg["observation"], args.speed)})
        elif kind == "quit":
            return 0
        # game_over: nothing to do
    return 0


if __name__ == "__main__":
    sys.exit(main())
