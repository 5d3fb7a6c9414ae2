"""Play one seeded game between two random players and print it shot by shot.

    python -m pool_marl.play --seed 7
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pool_marl import eight_ball_v0
from pool_marl.text import describe_shot


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=7, help="game seed (rack, noise, players)")
    p.add_argument("--group", choices=["solid", "stripe"], default="solid",
                   help="player_0's group")
    p.add_argument("--no-noise", action="store_true", help="switch execution noise off")
    args = p.parse_args(argv)

    env = eight_ball_v0.env(noise=not args.no_noise)
    env.reset(seed=args.seed, options={"group": args.group})
    players = {a: np.random.default_rng([args.seed, i]) for i, a in enumerate(env.possible_agents)}
    space = env.action_space("player_0")
    print(f"8-ball, classroom rules, seed {args.seed}, player_0 ({args.group}) breaks")
    t0 = time.perf_counter()
    for agent in env.agent_iter():
        _, reward, term, trunc, info = env.last()
        if term or trunc:
            env.step(None)
            continue
        env.step(players[agent].uniform(space.low, space.high))
        print(describe_shot(env.unwrapped.last_outcome))
    o = env.unwrapped.last_outcome
    result = "draw" if o.winner is None else f"player_{o.winner} wins"
    print(f"result: {result} ({o.end}) after {o.next_state.shot_count} shots, "
          f"{time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
