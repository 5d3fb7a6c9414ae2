"""3-vectors as tuples of their entries, for the resolvers written in scalars: each
function computes every entry by the operations pooltool's numpy expression or numba
kernel of that name applies to it, in its order (``a + b``, ``k * a``, ``a / k``,
``-a``, ``ptmath.cross``, ``norm3d``, ``unit_vector``, ``surface_velocity``, ``np.dot``
of 3-vectors as :func:`jit.dot` sums it). No array is built, so nothing is allocated
or reference-counted, and each compiles to a few instructions."""

from __future__ import annotations

import math

from pool_marl.engine.jit import kernel


@kernel
def row(rvw, r):
    """Row ``r`` of a ball's state (0: position, 1: velocity, 2: spin). Every call names
    its row as a constant, so numba compiles this (and :func:`put`) once per row: three
    one-line functions, where ``np.int64(r)`` at each call would only add noise."""
    return rvw[r, 0], rvw[r, 1], rvw[r, 2]


@kernel
def put(rvw, r, x):
    """``rvw[r] = x``."""
    rvw[r, 0], rvw[r, 1], rvw[r, 2] = x[0], x[1], x[2]


@kernel
def of(a):
    """A 3-vector array's entries."""
    return a[0], a[1], a[2]


@kernel
def add(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


@kernel
def sub(a, b):
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@kernel
def times(k, a):
    """``k * a``."""
    return k * a[0], k * a[1], k * a[2]


@kernel
def over(a, k):
    """``a / k``."""
    return a[0] / k, a[1] / k, a[2] / k


@kernel
def neg(a):
    return -a[0], -a[1], -a[2]


@kernel
def cross(u, v):
    """``ptmath.cross``."""
    return u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]


@kernel
def norm(a):
    """``ptmath.norm3d``."""
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


@kernel
def unit(a):
    """``ptmath.unit_vector``."""
    return over(a, norm(a))


@kernel
def dot(a, b):
    """``np.dot`` of 3-vectors (:func:`jit.dot`), and numba's ``np.sum(a * b)``: the
    products summed from a zero, first to last."""
    return 0.0 + a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def surface_velocity(v, w, d, R):
    """``ptmath.surface_velocity`` of a ball moving at ``v`` and spinning at ``w``, at
    the point of its surface in the direction ``d``."""
    return add(v, cross(w, times(R, d)))
