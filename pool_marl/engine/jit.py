"""The one numba decorator of the engine, and the ball states' codes.

Every kernel is compiled ``nopython``, ``nogil`` (a batch call runs shots on threads),
``cache=True`` and with numpy's error model (a float divided by zero gives inf or NaN,
as in pooltool's numpy code, instead of raising)."""

from __future__ import annotations

import math

from llvmlite import ir
from numba import carray, njit, types
from numba.core.extending import intrinsic

import pooltool.constants as const

STATIONARY, SPINNING, SLIDING, ROLLING, POCKETED = (
    const.stationary, const.spinning, const.sliding, const.rolling, const.pocketed)
MIN_DIST = const.MIN_DIST
EPS = const.EPS


def kernel(fn=None, *, inline=False):
    """``fn`` compiled: nopython, no GIL, cached, numpy's float error model.

    ``inline=True`` (``@kernel(inline=True)``, for a kernel with one caller among the
    kernels) compiles it into that caller (numba's IR inlining) instead of as a function
    of its own. numba links every callee's code into each compiled function and
    optimizes and generates machine code for the whole again, so each layer of the call
    tree compiled on its own repeats the work of everything below it; a Python call
    still compiles it on its own.

    numba compiles a kernel once per distinct argument types, and a constant argument
    (``f(x, 0)``) has a type of its own value (``Literal[int](0)``): a kernel called with
    constants is passed ``np.int64(...)`` of them (or compiled into its caller), so that
    it compiles once."""
    if fn is None:
        return lambda f: kernel(f, inline=inline)
    return njit(nogil=True, cache=True, error_model="numpy", inline="always" if inline else "never")(fn)


@intrinsic
def _data(typingctx, arr):
    """The address of ``arr``'s first element, as a typed pointer."""
    sig = types.CPointer(arr.dtype)(arr)

    def codegen(context, builder, signature, args):
        return context.make_array(signature.args[0])(context, builder, args[0]).data

    return sig, codegen


@njit(nogil=True, cache=True, inline="always")
def unowned(arr):
    """``arr`` (C-contiguous) as an array that does not own its memory (no meminfo).

    numba counts the references of an array's memory atomically, on every slice, view
    and array argument; in the event loop these counts were over a third of a shot's
    CPU. Views of an unowned array count nothing. Only for arrays whose owner outlives
    every use of the result: the loop's arguments, which its caller holds."""
    if not arr.flags.c_contiguous:
        raise ValueError("unowned: the array must be C-contiguous")
    return carray(_data(arr), arr.shape)


@kernel
def nontranslating(s):
    """pooltool's ``const.nontranslating``: stationary, spinning or pocketed."""
    return s == STATIONARY or s == SPINNING or s == POCKETED


@kernel(inline=True)
def has_energy(rvw, R, m):
    """``bool(ptmath.get_ball_energy(rvw, R, m))``, by its formula."""
    v, w = rvw[1], rvw[2]
    nv = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    nw = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    lke = m * nv * nv / 2
    rke = (2 / 5 * m * R * R) * nw * nw / 2
    return lke + rke != 0.0


@kernel
def dot(x, y):
    """``np.dot`` of two 3-vectors as OpenBLAS's ``ddot`` sums them (from a zero, first
    to last, each product rounded), so also the sign of a zero sum is numpy's; the
    same on every CPU."""
    return 0.0 + x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@intrinsic
def _libm_pow(typingctx, x, y):
    """The C library's ``pow``, called as such: LLVM may not turn ``pow(x, 2.0)``
    into ``x * x`` (which differs in the last bit now and then)."""
    sig = types.float64(types.float64, types.float64)

    def codegen(context, builder, signature, args):
        fn = builder.module.globals.get("pow")
        if fn is None:
            fn = ir.Function(builder.module, ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 2), name="pow")
        fn.attributes.add("nobuiltin")
        return builder.call(fn, args)

    return sig, codegen


@kernel
def square(x):
    """``x ** 2`` as Python and numpy compute it for a float: the C library's
    ``pow(x, 2.0)``."""
    return _libm_pow(x, 2.0)


@intrinsic
def fma(typingctx, x, y, z):
    """``x * y + z`` rounded once (LLVM's ``llvm.fma``: the CPU's instruction where it
    has one, the C library's exact ``fma`` where not, the same result)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen
