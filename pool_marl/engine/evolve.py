"""pooltool 0.6.0's ball evolution (``physics.evolve.evolve_ball_motion``: sliding,
rolling, spinning), written out in scalar operations.

pooltool rotates vectors with ``np.dot`` of a 3x3 matrix, which numba hands to BLAS;
OpenBLAS picks its kernel by CPU, so the last bits of stock pooltool depend on the
machine. Here the rotations are written out as the fused multiply-adds OpenBLAS's
kernels for x86-64 with FMA (Haswell and later, Zen) perform: a matrix times a vector
sums its products last to first (``fma(a0, x0, fma(a1, x1, a2 * x2))``), a matrix times
a matrix first to last (``fma(a2, b2, fma(a1, b1, a0 * b0))``), each added to a zeroed
output (so that -0.0 comes out as 0.0). The result is the same on
every CPU, and bit-identical to stock where OpenBLAS runs those kernels (this machine;
``tests/pool_marl/test_engine_evolve.py``)."""

from __future__ import annotations

import math

import numpy as np

from pool_marl.engine.jit import EPS, POCKETED, ROLLING, SLIDING, SPINNING, STATIONARY, fma, kernel


@kernel
def angle(x, y):
    """``ptmath.angle((x, y))``: the counter-clockwise angle of (x, y) from the x axis."""
    ang = math.atan2(y, x) - 0.0
    if ang < 0:
        return 2 * np.pi + ang
    return ang


@kernel
def rotate(x, y, z, phi):
    """``ptmath.coordinate_rotation(v, phi)`` of a vector (BLAS's matrix-vector order)."""
    c, s = math.cos(phi), math.sin(phi)
    return (0.0 + fma(c, x, fma(-s, y, 0.0 * z)), 0.0 + fma(s, x, fma(c, y, 0.0 * z)),
            0.0 + fma(0.0, x, fma(0.0, y, 1.0 * z)))


@kernel
def _row(x, y, z, c, s):
    """One row of a matrix rotated by the angle whose cosine and sine are ``c``, ``s``
    (BLAS's matrix-matrix order, see :func:`rotate_rows`)."""
    return (0.0 + fma(0.0, z, fma(-s, y, c * x)), 0.0 + fma(0.0, z, fma(c, y, s * x)),
            0.0 + fma(1.0, z, fma(0.0, y, 0.0 * x)))


@kernel
def rotate_rows(M, phi):
    """``ptmath.coordinate_rotation(M.T, phi).T``: each row of ``M`` rotated (BLAS's
    matrix-matrix order)."""
    c, s = math.cos(phi), math.sin(phi)
    out = np.empty((3, 3))
    for j in range(3):
        out[j, 0], out[j, 1], out[j, 2] = _row(M[j, 0], M[j, 1], M[j, 2], c, s)
    return out


@kernel
def _norm(x, y, z):
    return math.sqrt(x * x + y * y + z * z)


@kernel
def rel_velocity(rvw, i, R):
    """``ptmath.rel_velocity`` of ball ``i``: the contact point's velocity over the cloth."""
    dx, dy, dz = R * 0.0, R * 0.0, R * -1.0
    return (rvw[i, 1, 0] + (rvw[i, 2, 1] * dz - rvw[i, 2, 2] * dy),
            rvw[i, 1, 1] + (rvw[i, 2, 2] * dx - rvw[i, 2, 0] * dz),
            rvw[i, 1, 2] + (rvw[i, 2, 0] * dy - rvw[i, 2, 1] * dx))


# A ball's row of ``rvw`` is read and written in place, number by number: the evolution
# of every ball at every event allocates nothing.

@kernel
def slide_time(rvw, i, R, u_s, g):
    """``ptmath.get_slide_time`` of ball ``i``."""
    if u_s == 0.0:
        return np.inf
    ux, uy, uz = rel_velocity(rvw, i, R)
    return 2 * _norm(ux, uy, uz) / (7 * u_s * g)


@kernel
def roll_time(rvw, i, u_r, g):
    """``ptmath.get_roll_time`` of ball ``i``."""
    if u_r == 0.0:
        return np.inf
    return _norm(rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2]) / (u_r * g)


@kernel
def spin_time(rvw, i, R, u_sp, g):
    """``ptmath.get_spin_time`` of ball ``i``."""
    if u_sp == 0.0:
        return np.inf
    return abs(rvw[i, 2, 2]) * 2 / 5 * R / u_sp / g


@kernel
def _spin_component(wz, R, u_sp, g, t):
    """``_evolve_perpendicular_spin_component``."""
    if t == 0:
        return wz
    if abs(wz) < EPS:
        return wz
    alpha = 5 * u_sp * g / (2 * R)
    if t > abs(wz) / alpha:
        t = abs(wz) / alpha
    sign = 1 if wz > 0 else -1
    return wz - sign * alpha * t


@kernel
def _slide(rvw, i, R, u_s, u_sp, g, t):
    """``_evolve_slide_state`` of ball ``i``, in place (nothing changes when ``t == 0``)."""
    if t == 0:
        return
    phi = angle(rvw[i, 1, 0], rvw[i, 1, 1])
    c, s = math.cos(-phi), math.sin(-phi)
    # B0 = the state's rows rotated by -phi (its row 0 is not used)
    b10, b11, b12 = _row(rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2], c, s)
    b20, b21, b22 = _row(rvw[i, 2, 0], rvw[i, 2, 1], rvw[i, 2, 2], c, s)
    ux, uy, uz = rel_velocity(rvw, i, R)
    n = _norm(ux, uy, uz)
    u0, u1, u2 = rotate(ux / n, uy / n, uz / n, -phi)
    tt = t * t
    B00 = b10 * t - 0.5 * u_s * g * tt * u0
    B01 = -0.5 * u_s * g * tt * u1
    B02 = 0.0
    k = u_s * g * t
    B10 = b10 - k * u0
    B11 = b11 - k * u1
    B12 = b12 - k * u2
    kw = 5 / 2 / R * u_s * g * t
    # cross(u_0, (0, 0, 1)) = (u1 * 1 - u2 * 0, u2 * 0 - u0 * 1, u0 * 0 - u1 * 0)
    B20 = b20 - kw * (u1 * 1.0 - u2 * 0.0)
    B21 = b21 - kw * (u2 * 0.0 - u0 * 1.0)
    B22 = _spin_component(b22, R, u_sp, g, t)
    c, s = math.cos(phi), math.sin(phi)
    T00, T01, T02 = _row(B00, B01, B02, c, s)
    T10, T11, T12 = _row(B10, B11, B12, c, s)
    T20, T21, T22 = _row(B20, B21, B22, c, s)
    rvw[i, 0, 0] = T00 + rvw[i, 0, 0]
    rvw[i, 0, 1] = T01 + rvw[i, 0, 1]
    rvw[i, 0, 2] = T02 + rvw[i, 0, 2]
    rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2] = T10, T11, T12
    rvw[i, 2, 0], rvw[i, 2, 1], rvw[i, 2, 2] = T20, T21, T22


@kernel
def _roll(rvw, i, R, u_r, u_sp, g, t):
    """``_evolve_roll_state`` of ball ``i``, in place (nothing changes when ``t == 0``)."""
    if t == 0:
        return
    v0, v1, v2 = rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2]
    n = _norm(v0, v1, v2)
    a = 0.5 * u_r * g * (t * t)
    b = u_r * g * t
    h0, h1, h2 = v0 / n, v1 / n, v2 / n
    rvw[i, 0, 0] = rvw[i, 0, 0] + v0 * t - a * h0
    rvw[i, 0, 1] = rvw[i, 0, 1] + v1 * t - a * h1
    rvw[i, 0, 2] = rvw[i, 0, 2] + v2 * t - a * h2
    n0, n1, n2 = v0 - b * h0, v1 - b * h1, v2 - b * h2
    rvw[i, 1, 0], rvw[i, 1, 1], rvw[i, 1, 2] = n0, n1, n2
    w0, w1, _ = rotate(n0 / R, n1 / R, n2 / R, np.pi / 2)
    rvw[i, 2, 0], rvw[i, 2, 1] = w0, w1
    rvw[i, 2, 2] = _spin_component(rvw[i, 2, 2], R, u_sp, g, t)


@kernel
def _spin(rvw, i, R, u_sp, g, t):
    """``_evolve_perpendicular_spin_state`` of ball ``i``, in place."""
    rvw[i, 2, 2] = _spin_component(rvw[i, 2, 2], R, u_sp, g, t)


@kernel
def evolve_ball(rvw, i, state, R, u_s, u_sp, u_r, g, t):
    """``evolve_ball_motion`` of ball ``i``: its state ``rvw[i]`` after ``t`` seconds
    (in place); returns its new motion state."""
    if state == STATIONARY or state == POCKETED:
        return state
    if state == SLIDING:
        dt = slide_time(rvw, i, R, u_s, g)
        if t >= dt:
            _slide(rvw, i, R, u_s, u_sp, g, dt)
            state = ROLLING
            t -= dt
        else:
            _slide(rvw, i, R, u_s, u_sp, g, t)
            return SLIDING
    if state == ROLLING:
        dt = roll_time(rvw, i, u_r, g)
        if t >= dt:
            _roll(rvw, i, R, u_r, u_sp, g, dt)
            state = SPINNING
            t -= dt
        else:
            _roll(rvw, i, R, u_r, u_sp, g, t)
            return ROLLING
    if state == SPINNING:
        dt = spin_time(rvw, i, R, u_sp, g)
        if t >= dt:
            _spin(rvw, i, R, u_sp, g, dt)
            return STATIONARY
        _spin(rvw, i, R, u_sp, g, t)
        return SPINNING
    return -1


@kernel
def evolve(state, rvw, R, u_s, u_sp, u_r, g, t):
    """``evolve_ball_motion``: a ball's new ``(rvw, state)`` after ``t`` seconds
    (``rvw`` is not modified)."""
    out = np.empty((1, 3, 3))
    out[0] = rvw
    new = evolve_ball(out, 0, state, R, u_s, u_sp, u_r, g, t)
    return out[0], new
