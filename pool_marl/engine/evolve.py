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
def rotate_rows(M, phi):
    """``ptmath.coordinate_rotation(M.T, phi).T``: each row of ``M`` rotated (BLAS's
    matrix-matrix order)."""
    c, s = math.cos(phi), math.sin(phi)
    out = np.empty((3, 3))
    for j in range(3):
        x, y, z = M[j, 0], M[j, 1], M[j, 2]
        out[j, 0] = 0.0 + fma(0.0, z, fma(-s, y, c * x))
        out[j, 1] = 0.0 + fma(0.0, z, fma(c, y, s * x))
        out[j, 2] = 0.0 + fma(1.0, z, fma(0.0, y, 0.0 * x))
    return out


@kernel
def _norm(x, y, z):
    return math.sqrt(x * x + y * y + z * z)


@kernel
def rel_velocity(rvw, R):
    """``ptmath.rel_velocity``: the contact point's velocity over the cloth."""
    v, w = rvw[1], rvw[2]
    dx, dy, dz = R * 0.0, R * 0.0, R * -1.0
    return (v[0] + (w[1] * dz - w[2] * dy), v[1] + (w[2] * dx - w[0] * dz), v[2] + (w[0] * dy - w[1] * dx))


@kernel(inline=True)
def slide_time(rvw, R, u_s, g):
    """``ptmath.get_slide_time``."""
    if u_s == 0.0:
        return np.inf
    ux, uy, uz = rel_velocity(rvw, R)
    return 2 * _norm(ux, uy, uz) / (7 * u_s * g)


@kernel(inline=True)
def roll_time(rvw, u_r, g):
    """``ptmath.get_roll_time``."""
    if u_r == 0.0:
        return np.inf
    v = rvw[1]
    return _norm(v[0], v[1], v[2]) / (u_r * g)


@kernel(inline=True)
def spin_time(rvw, R, u_sp, g):
    """``ptmath.get_spin_time``."""
    if u_sp == 0.0:
        return np.inf
    return abs(rvw[2, 2]) * 2 / 5 * R / u_sp / g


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
def _slide(rvw, R, u_s, u_sp, g, t):
    """``_evolve_slide_state`` (a new array, or ``rvw`` itself when ``t == 0``)."""
    if t == 0:
        return rvw
    phi = angle(rvw[1, 0], rvw[1, 1])
    B0 = rotate_rows(rvw, -phi)
    ux, uy, uz = rel_velocity(rvw, R)
    n = _norm(ux, uy, uz)
    u0, u1, u2 = rotate(ux / n, uy / n, uz / n, -phi)
    B = np.empty((3, 3))
    tt = t * t
    B[0, 0] = B0[1, 0] * t - 0.5 * u_s * g * tt * u0
    B[0, 1] = -0.5 * u_s * g * tt * u1
    B[0, 2] = 0
    k = u_s * g * t
    B[1, 0] = B0[1, 0] - k * u0
    B[1, 1] = B0[1, 1] - k * u1
    B[1, 2] = B0[1, 2] - k * u2
    kw = 5 / 2 / R * u_s * g * t
    # cross(u_0, (0, 0, 1)) = (u1 * 1 - u2 * 0, u2 * 0 - u0 * 1, u0 * 0 - u1 * 0)
    B[2, 0] = B0[2, 0] - kw * (u1 * 1.0 - u2 * 0.0)
    B[2, 1] = B0[2, 1] - kw * (u2 * 0.0 - u0 * 1.0)
    B[2, 2] = B0[2, 2] - kw * (u0 * 0.0 - u1 * 0.0)
    B[2, 2] = B0[2, 2]
    B[2, 2] = _spin_component(B[2, 2], R, u_sp, g, t)
    T = rotate_rows(B, phi)
    T[0, 0] += rvw[0, 0]
    T[0, 1] += rvw[0, 1]
    T[0, 2] += rvw[0, 2]
    return T


@kernel
def _roll(rvw, R, u_r, u_sp, g, t):
    """``_evolve_roll_state`` (a new array, or ``rvw`` itself when ``t == 0``)."""
    if t == 0:
        return rvw
    r0, v0 = rvw[0], rvw[1]
    n = _norm(v0[0], v0[1], v0[2])
    out = np.empty((3, 3))
    a = 0.5 * u_r * g * (t * t)
    b = u_r * g * t
    for k in range(3):
        h = v0[k] / n
        out[0, k] = r0[k] + v0[k] * t - a * h
        out[1, k] = v0[k] - b * h
    w0, w1, w2 = rotate(out[1, 0] / R, out[1, 1] / R, out[1, 2] / R, np.pi / 2)
    out[2, 0], out[2, 1] = w0, w1
    out[2, 2] = _spin_component(rvw[2, 2], R, u_sp, g, t)
    return out


@kernel
def _spin(rvw, R, u_sp, g, t):
    """``_evolve_perpendicular_spin_state`` (on ``rvw`` in place)."""
    rvw[2, 2] = _spin_component(rvw[2, 2], R, u_sp, g, t)
    return rvw


@kernel(inline=True)
def evolve(state, rvw, R, u_s, u_sp, u_r, g, t):
    """``evolve_ball_motion``: the ball's new ``(rvw, state)`` after ``t`` seconds
    (``rvw`` is not modified)."""
    rvw = rvw.copy()
    if state == STATIONARY or state == POCKETED:
        return rvw, state
    if state == SLIDING:
        dt = slide_time(rvw, R, u_s, g)
        if t >= dt:
            rvw = _slide(rvw, R, u_s, u_sp, g, dt)
            state = ROLLING
            t -= dt
        else:
            return _slide(rvw, R, u_s, u_sp, g, t), SLIDING
    if state == ROLLING:
        dt = roll_time(rvw, u_r, g)
        if t >= dt:
            rvw = _roll(rvw, R, u_r, u_sp, g, dt)
            state = SPINNING
            t -= dt
        else:
            return _roll(rvw, R, u_r, u_sp, g, t), ROLLING
    if state == SPINNING:
        dt = spin_time(rvw, R, u_sp, g)
        if t >= dt:
            return _spin(rvw, R, u_sp, g, dt), STATIONARY
        return _spin(rvw, R, u_sp, g, t), SPINNING
    return rvw, -1
