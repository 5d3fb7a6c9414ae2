"""CPU time per ball-cushion resolution: stock pooltool 0.6.0's Stronge compliant
resolvers against the compiled ones (``pool_marl.engine.cushion``), interleaved; also
today's loop's call of the stock model (``fast_simulate._resolve_cushion``: the same
arithmetic without the model's debug logging, whose f-strings format arrays).

The inputs are the cushion events of stock simulations of seeded shots (breaks, random
layouts, balls at the jaws). Each round times stock over every case, then the compiled
loop's call, the compiled resolver called from Python one case at a time, then the compiled resolver inside one
compiled loop over the cases (what the compiled event loop pays); the order alternates
between rounds so machine load hits all alike. Every compiled result is checked equal
to stock's first.

    uv run python benchmarks/cushion_speed.py --breaks 6 --layouts 30 --jaws 30 --rounds 5
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks import cushion_cases as cc  # noqa: E402
from benchmarks.shot_sets import breaks, jaws, layouts  # noqa: E402
import pooltool as pt  # noqa: E402
from pool_marl import fast_simulate  # noqa: E402
from pooltool.events import ball_circular_cushion_collision, ball_linear_cushion_collision  # noqa: E402
from pool_marl.engine import cushion  # noqa: E402
from pooltool.objects.ball.datatypes import BallState  # noqa: E402
from pooltool.physics.resolve.ball_cushion.stronge_compliant.model import (  # noqa: E402
    StrongeCompliantCircular,
    StrongeCompliantLinear,
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--breaks", type=int, default=6)
    ap.add_argument("--layouts", type=int, default=30)
    ap.add_argument("--jaws", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    warnings.simplefilter("ignore", RuntimeWarning)

    cases = cc.from_shots(breaks(args.breaks, args.seed) + layouts(args.layouts, args.seed)
                          + jaws(args.jaws, args.seed))
    assert all(c.omega_ratio == cc.OMEGA_RATIO for c in cases)
    arrays = cc.as_arrays(cases)
    out, _ = cc.resolve_arrays(*arrays)
    for k, c in enumerate(cases):  # the compiled results are stock's
        want, got = cc.stock(c), cc.compiled(c)
        assert cc.same(want, got) and cc.same(want, (out[k], want[1])), k
    stock_args = [(c, cc.compiled_args(c)) for c in cases]
    models = {True: StrongeCompliantLinear(omega_ratio=cc.OMEGA_RATIO),
              False: StrongeCompliantCircular(omega_ratio=cc.OMEGA_RATIO)}
    balls = [pt.Ball(id="cue", params=c.params) for c in cases]

    def run_stock():  # as pooltool's Resolver calls it: in place, on a ball set to the case
        for (c, _), ball in zip(stock_args, balls):
            ball.state = BallState(c.rvw.copy(), c.s, 0.0)
            models[c.linear].resolve(ball, c.cushion, inplace=True)

    def run_today():  # today's loop: the model's arithmetic without its debug logging
        for (c, _), ball in zip(stock_args, balls):
            ball.state = BallState(c.rvw.copy(), c.s, 0.0)
            event = (ball_linear_cushion_collision if c.linear else ball_circular_cushion_collision)(ball, c.cushion, 0.0)
            fast_simulate._resolve_cushion(models[c.linear], event, ball, c.cushion)

    def run_compiled():
        for c, a in stock_args:
            (cushion.resolve_linear if c.linear else cushion.resolve_circular)(*a)

    def run_loop():
        cc.resolve_arrays(*arrays)

    runs = {"stock": run_stock, "pool_marl.fast_simulate._resolve_cushion (today's loop)": run_today,
            "compiled, called per case": run_compiled, "compiled, in one compiled loop": run_loop}
    cpu = dict.fromkeys(runs, 0.0)
    for r in range(args.rounds):
        for name in (list(runs) if r % 2 == 0 else list(runs)[::-1]):
            t0 = time.process_time()
            runs[name]()
            cpu[name] += time.process_time() - t0
    n = len(cases) * args.rounds
    n_lin = sum(c.linear for c in cases)
    print(f"{len(cases)} cushion resolutions ({n_lin} linear, {len(cases) - n_lin} circular) "
          f"of {args.breaks} breaks, {args.layouts} layouts, {args.jaws} jaw shots; {args.rounds} rounds, "
          "CPU time, interleaved")
    print("| resolver | µs per resolution | speed-up over stock |")
    print("|---|---:|---:|")
    for name, t in cpu.items():
        print(f"| {name} | {1e6 * t / n:.2f} | {cpu['stock'] / t:.0f}x |")


if __name__ == "__main__":
    main()
