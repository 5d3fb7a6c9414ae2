"""Stock pooltool vs pool_marl's bookkeeping speed-up, interleaved shot by shot.

Each shot is simulated twice in alternating order (stock, patched / patched, stock), so
machine load hits both alike; reports total time and the ratio, for full-rack breaks and
for the shots of random games.

    uv run python benchmarks/pooltool_speedup.py --breaks 30 --games 3
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

import pooltool as pt
from pool_marl import pooltool_speedups as speed
from pool_marl.physics import build_system

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "pool_marl"))
from test_pooltool_speedups import _breaks, _game_shots  # noqa: E402  (the test's shot sets)


def _time(shots):
    t = {True: 0.0, False: 0.0}
    for k, (state, action) in enumerate(shots):
        for patched in ((True, False) if k % 2 else (False, True)):
            (speed.install if patched else speed.uninstall)()
            system = build_system(state, action)
            t0 = time.perf_counter()
            pt.simulate(system, inplace=True, max_events=5000)
            t[patched] += time.perf_counter() - t0
    speed.install()
    return t[False], t[True]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--breaks", type=int, default=30)
    p.add_argument("--games", type=int, default=3)
    p.add_argument("--out")
    a = p.parse_args(argv)
    rows = []
    for name, shots in (("full-rack breaks", _breaks(a.breaks, 7)), ("random-game shots", _game_shots(a.games, 70))):
        stock, patched = _time(shots)
        rows.append(f"| {name} | {len(shots)} | {stock:.2f} s | {patched:.2f} s | {stock / patched:.2f}x |")
    text = "\n".join([
        "# pooltool bookkeeping speed-up (CollisionCache.invalidate)", "",
        f"Command: `uv run python benchmarks/pooltool_speedup.py --breaks {a.breaks} --games {a.games}`; "
        f"load average {os.getloadavg()[0]:.2f}, interleaved so load hits both alike.", "",
        "| shots | n | stock pooltool | patched | speed-up |", "|---|---|---|---|---|", *rows, ""])
    print(text)
    if a.out:
        open(a.out, "w").write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
