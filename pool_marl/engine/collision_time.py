"""pooltool 0.6.0's collision-time kernels (``evolution.event_based.solve``: ball-ball,
ball and linear cushion, circular cushion, pocket), written out in scalar operations.

pooltool's build arrays for every intermediate vector (the slip direction, the rotation
matrix and its ``np.dot``, the ball evolved to each root of the linear cushion) and
rotate through BLAS; these compute the same numbers from the state's entries, rotate as
:mod:`pool_marl.engine.evolve` does (the fused multiply-adds of OpenBLAS's x86-64
kernels) and allocate nothing but the quartic's roots. The quartic and quadratic
solvers are pooltool's own (``ptmath.roots``). Bit-identical to stock where its
evolution is (``tests/pool_marl/test_engine_collision_time.py``)."""

from __future__ import annotations

import math

import numpy as np
from pooltool.ptmath.roots import quadratic, quartic
from pooltool.ptmath.roots.core import get_real_positive_smallest_root

from pool_marl.engine import vec
from pool_marl.engine.evolve import angle, evolve_ball, rel_velocity, rotate
from pool_marl.engine.jit import EPS, ROLLING, kernel, nontranslating

# A ball's state is given as ``(rvw, i)``: the row ``rvw[i]`` of an array of states.

@kernel
def _motion(rvw, i, s, mu, g, R):
    """The path ``(ax, ay, bx, by)`` of ball ``i``'s centre, ``c + b t + a t^2`` (``get_u``
    and the coefficients every kernel of ``solve`` starts with)."""
    r = rvw[i]
    phi = angle(r[1, 0], r[1, 1])
    v = vec.norm(vec.row(r, 1))
    if s == ROLLING:
        u0, u1 = 1.0, 0.0
    else:
        rel = rel_velocity(rvw, i, R)
        if rel[0] == 0 and rel[1] == 0 and rel[2] == 0:
            u0, u1 = 1.0, 0.0
        else:
            ux, uy, uz = vec.unit(rel)
            u0, u1, _ = rotate(ux, uy, uz, -phi)
    K = -0.5 * mu * g
    cos_phi = math.cos(phi)
    sin_phi = math.sin(phi)
    return K * (u0 * cos_phi - u1 * sin_phi), K * (u0 * sin_phi + u1 * cos_phi), v * cos_phi, v * sin_phi


@kernel
def ball_ball(rvw1, i1, rvw2, i2, s1, s2, mu1, mu2, g1, g2, R):
    """``solve.ball_ball_collision_time`` of the balls in the states ``rvw1[i1]``, ``rvw2[i2]``."""
    c1x, c1y = rvw1[i1, 0, 0], rvw1[i1, 0, 1]
    c2x, c2y = rvw2[i2, 0, 0], rvw2[i2, 0, 1]
    if nontranslating(s1):
        a1x, a1y, b1x, b1y = 0.0, 0.0, 0.0, 0.0
    else:
        a1x, a1y, b1x, b1y = _motion(rvw1, i1, s1, mu1, g1, R)
    if nontranslating(s2):
        a2x, a2y, b2x, b2y = 0.0, 0.0, 0.0, 0.0
    else:
        a2x, a2y, b2x, b2y = _motion(rvw2, i2, s2, mu2, g2, R)
    Ax, Ay = a2x - a1x, a2y - a1y
    Bx, By = b2x - b1x, b2y - b1y
    Cx, Cy = c2x - c1x, c2y - c1y
    a = Ax * Ax + Ay * Ay
    b = 2 * Ax * Bx + 2 * Ay * By
    c = Bx * Bx + 2 * Ax * Cx + 2 * Ay * Cy + By * By
    d = 2 * Bx * Cx + 2 * By * Cy
    e = Cx * Cx + Cy * Cy - 4 * R * R
    return get_real_positive_smallest_root(quartic.solve(a, b, c, d, e))


@kernel
def _on_segment(rvw, i, s, p1, p2, mu, g, R, root, E):
    """Whether ball ``i``, evolved ``root`` seconds (in the scratch state ``E[0]``), is
    level with the segment ``p1``-``p2`` (its centre projects onto it)."""
    for a in range(3):
        for b in range(3):
            E[0, a, b] = rvw[i, a, b]
    # pooltool evolves with u_s = u_r = mu and u_sp = 1 (the integer: the same floats)
    evolve_ball(E, np.int64(0), s, R, mu, 1.0, mu, g, root)  # not a literal 0: see jit.kernel
    p1, d = vec.of(p1), vec.sub(vec.of(p2), vec.of(p1))
    s_score = -vec.dot(vec.sub(p1, vec.row(E[0], 0)), d) / vec.dot(d, d)
    return 0 <= s_score <= 1


@kernel
def linear(rvw, i, s, lx, ly, l0, p1, p2, direction, mu, g, R, E):
    """``solve.ball_linear_cushion_collision_time`` (``E``: a scratch state, ``(1, 3, 3)``)."""
    if nontranslating(s):
        return np.inf
    ax, ay, bx, by = _motion(rvw, i, s, mu, g, R)
    cx, cy = rvw[i, 0, 0], rvw[i, 0, 1]
    A = lx * ax + ly * ay
    B = lx * bx + ly * by
    min_time = np.inf
    for side in range(2):
        if (side == 0 and direction == 1) or (side == 1 and direction == 0):
            continue
        if side == 0:
            C = l0 + lx * cx + ly * cy + R * np.sqrt(lx * lx + ly * ly)
        else:
            C = l0 + lx * cx + ly * cy - R * np.sqrt(lx * lx + ly * ly)
        root1, root2 = quadratic.solve(A, B, C)
        for root in (root1, root2):
            if math.isnan(root) or root <= EPS:
                continue
            if not _on_segment(rvw, i, s, p1, p2, mu, g, R, root, E):
                continue
            if root < min_time:
                min_time = root
    return min_time


@kernel
def _round_coeffs(rvw, i, s, a, b, mu, g, R):
    """The quartic of ball ``i``'s centre meeting a circle about ``(a, b)`` (``ball_circular_cushion_collision_coeffs``, ``ball_pocket_collision_coeffs``:
    all but the constant term, and the centre)."""
    ax, ay, bx, by = _motion(rvw, i, s, mu, g, R)
    cx, cy = rvw[i, 0, 0], rvw[i, 0, 1]
    A = 0.5 * (ax * ax + ay * ay)
    B = ax * bx + ay * by
    C = ax * (cx - a) + ay * (cy - b) + 0.5 * (bx * bx + by * by)
    D = bx * (cx - a) + by * (cy - b)
    return A, B, C, D, cx, cy


@kernel
def circular(rvw, i, s, a, b, radius, mu, g, R):
    """``solve.ball_circular_cushion_collision_time`` (inf for a ball at rest, as
    pooltool's quartic of infinite coefficients gives)."""
    if nontranslating(s):
        return np.inf
    A, B, C, D, cx, cy = _round_coeffs(rvw, i, s, a, b, mu, g, R)
    E = 0.5 * (a * a + b * b + cx * cx + cy * cy - (radius + R) * (radius + R)) - (cx * a + cy * b)
    return get_real_positive_smallest_root(quartic.solve(A, B, C, D, E))


@kernel
def pocket(rvw, i, s, a, b, radius, mu, g, R):
    """``solve.ball_pocket_collision_time`` (inf for a ball at rest)."""
    if nontranslating(s):
        return np.inf
    A, B, C, D, cx, cy = _round_coeffs(rvw, i, s, a, b, mu, g, R)
    E = 0.5 * (a * a + b * b + cx * cx + cy * cy - radius * radius) - (cx * a + cy * b)
    return get_real_positive_smallest_root(quartic.solve(A, B, C, D, E))
