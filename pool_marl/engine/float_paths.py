"""Whether stock pooltool's float paths round on this machine as the compiled engine
writes them out.

The engine is bit-identical to stock pooltool 0.6.0 where stock's floats come out as the
engine computes them. Where stock hands a product to OpenBLAS (numba's ``np.dot`` of a
rotation matrix and a vector or a matrix, numba's and numpy's ``np.dot`` of 3-vectors),
the engine writes out the sums of OpenBLAS's x86-64 kernels with FMA (Haswell, Zen);
where stock's strike calls numpy's ``sin``, ``cos``, ``arctan2``, which numpy dispatches
per CPU, the engine calls the C library's. An OpenBLAS running another kernel (a CPU
without FMA, ``OPENBLAS_CORETYPE=Prescott``) or numpy's AVX-512 trigonometry gives stock
other last bits there; the engine's floats stay the same. :func:`stock_agrees` checks
each of those paths on a fixed seeded sample (about 0.1 s); the tests comparing the
engine with stock skip with its reason where one differs.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from pooltool.ptmath.utils import angle, coordinate_rotation, decompose_normal_tangent

from pool_marl.engine import ball_ball, evolve, jit

_N = 2000


def _paths():
    """(stock's path, the engine's form, stock's function, the engine's, inputs) for
    every float path on which stock and the engine compute differently."""
    rng = np.random.default_rng(19)
    v = rng.normal(size=(_N, 3)) * 10.0 ** rng.uniform(-3, 1, (_N, 1))
    w = rng.normal(size=(_N, 3))
    v[:10], w[:10] = -0.0, 1.0  # a zero sum's sign
    m = rng.normal(size=(_N, 3, 3))
    phi = rng.uniform(-7, 7, _N).tolist()
    theta = (rng.uniform(0, 90, _N) * (np.pi / 180)).tolist()  # cue elevations, in radians as stock's
    squirt = list(zip(rng.uniform(-1.25, 1.25, _N).tolist(), rng.uniform(1, 4, _N).tolist()))
    unit = rng.uniform(0, 1, _N).tolist()
    gemv = "numba's np.dot of a 3x3 matrix and a 3-vector (ptmath.coordinate_rotation)"
    return (
        (gemv, "ball_ball.rotate", coordinate_rotation, ball_ball.rotate, list(zip(v, phi))),
        (gemv, "evolve.rotate", coordinate_rotation, lambda x, p: evolve.rotate(x[0], x[1], x[2], p),
         list(zip(v, phi))),
        ("numba's np.dot of two 3x3 matrices (ptmath.coordinate_rotation(M.T, phi).T)", "evolve.rotate_rows",
         lambda x, p: coordinate_rotation(x.T, p).T, evolve.rotate_rows, list(zip(m, phi))),
        ("numpy's np.dot of 3-vectors", "jit.dot", np.dot, jit.dot, list(zip(v, w))),
        ("numba's np.dot of 3-vectors (ptmath.decompose_normal_tangent)", "jit.dot",
         lambda x, y: decompose_normal_tangent(y, x)[0], jit.dot, list(zip(v, w))),
        ("numba's np.arctan2 (ptmath.angle)", "evolve.angle", angle, lambda x: evolve.angle(x[0], x[1]),
         [(x,) for x in v]),
        ("numpy's sin", "math.sin", np.sin, math.sin, [(x,) for x in theta]),
        ("numpy's cos", "math.cos", np.cos, math.cos, [(x,) for x in theta]),
        ("numpy's arctan2", "math.atan2", np.arctan2, math.atan2, squirt),
        ("numpy's sqrt", "math.sqrt", np.sqrt, math.sqrt, [(x,) for x in unit]),
        ("numpy's float64 x**2", "jit.square", lambda x: np.float64(x) ** 2, jit.square, [(x,) for x in theta]),
    )


def _bits(x) -> bytes:
    return np.asarray(x, dtype=np.float64).tobytes()


def _show(args) -> str:
    return ", ".join(repr(a.tolist() if isinstance(a, np.ndarray) else a) for a in args)


@functools.cache
def stock_agrees() -> str | None:
    """None where every float path of stock pooltool's that the engine writes out gives
    the engine's bits on this machine; else one line naming the first path that differs
    and an input where it does."""
    for stock_path, form, stock, ours, inputs in _paths():
        for args in inputs:
            if _bits(stock(*args)) != _bits(ours(*args)):
                return f"{stock_path} does not round as the engine's {form}, e.g. at ({_show(args)})"
    return None
