"""Save the environment's ``rgb_array`` frame after a break (and random shots) as a PNG.

    python -m pool_marl.render --seed 7 --out table.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image

from pool_marl import eight_ball_v0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=7, help="game seed (rack, noise, random shots)")
    p.add_argument("--break", dest="break_", default="8,90,0,0,0", metavar="V0,PHI,THETA,A,B",
                   help="the break shot (default: 8 m/s straight up the table)")
    p.add_argument("--group", choices=["solid", "stripe"], default="stripe",
                   help="player_0's group (default stripe: the rack's apex ball is a stripe)")
    p.add_argument("--shots", type=int, default=1, help="shots to play, the break included")
    p.add_argument("--out", default="table.png", help="PNG to write")
    args = p.parse_args(argv)

    env = eight_ball_v0.env(render_mode="rgb_array")
    env.reset(seed=args.seed, options={"group": args.group})
    rng = np.random.default_rng(args.seed)
    space = env.action_space("player_0")
    for k in range(args.shots):
        if any(env.terminations.values()):
            break
        action = [float(v) for v in args.break_.split(",")] if k == 0 else rng.uniform(space.low, space.high)
        env.step(np.asarray(action, dtype=np.float64))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(env.render()).save(out)
    print(f"table: {out} after {env.unwrapped.table_state.shot_count} shots")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
