"""pooltool's default ball-ball collision: ``FrictionalInelastic`` with
``AlciatoreBallBallFriction``, after ``make_kiss`` (the balls set exactly ``2R +
MIN_DIST`` apart), then ``resolve_continually_touching``.

pooltool's ``_resolve_ball_ball`` rotates the velocities and spins into the line of
centres and back with ``coordinate_rotation``, ``np.dot`` of a 3x3 matrix and a
3-vector, which numba hands to BLAS (``dgemv``): OpenBLAS's kernel for three rows
(Haswell's and Zen's, built with FMA) computes each component as ``0 + fma(a2, x2,
fma(a0, x0, a1 * x1))``. :func:`rotate` writes that out with scalars (no BLAS, no
allocation), the same on every CPU; stock itself differs where its OpenBLAS kernel
does (one built without FMA sums unfused)."""

from __future__ import annotations

import math

import numpy as np

import pooltool.constants as const
from pooltool.ptmath.roots.quadratic import solve_complex
from pooltool.ptmath.utils import angle, cross, norm3d, surface_velocity, tangent_surface_velocity, unit_vector

from pool_marl.engine.jit import MIN_DIST, dot, fma, kernel, nontranslating

OK, NO_ROOT, MOMENTUM = 0, 1, 2
"""What :func:`resolve_ball_ball` reports: resolved; ``make_kiss`` found no real root,
or ``resolve_continually_touching``'s momentum check failed (pooltool raises in both)."""


@kernel
def _along_centres(r1, r2, R, spacer):
    """``_apply_fallback_positioning``: both balls moved along the line of centres."""
    correction = 2 * R - norm3d(r2 - r1) + spacer
    u = unit_vector(r2 - r1)
    return r1 - correction / 2 * u, r2 + correction / 2 * u


@kernel(inline=True)
def make_kiss(rvw1, s1, rvw2, s2, R):
    """``CoreBallBallCollision.make_kiss`` on the positions in place; False where
    pooltool would raise (no root of the separation equation it keeps)."""
    r1, r2, v1, v2 = rvw1[0].copy(), rvw2[0].copy(), rvw1[1], rvw2[1]
    spacer = MIN_DIST
    if nontranslating(s1) and nontranslating(s2):
        r1c, r2c = _along_centres(r1, r2, R, spacer)
    else:
        Bx = v2[0] - v1[0]
        By = v2[1] - v1[1]
        Bz = v2[2] - v1[2]
        Cx = r2[0] - r1[0]
        Cy = r2[1] - r1[1]
        Cz = r2[2] - r1[2]
        alpha = Bx * Bx + By * By + Bz * Bz
        beta = 2 * Bx * Cx + 2 * By * Cy + 2 * Bz * Cz
        gamma = Cx * Cx + Cy * Cy + Cz * Cz - (2 * R + spacer) * (2 * R + spacer)
        roots = solve_complex(alpha, beta, gamma)
        t = np.nan
        found = False
        for k in range(2):  # the kept root of least magnitude, the first on a tie
            z = roots[k]
            if abs(z.imag) / abs(z.real) < 1e-3:
                x = z.real
                if not found or abs(x) < abs(t):
                    t = x
                found = True
        if not found:
            return False
        r1c = r1 + t * v1
        r2c = r2 + t * v2
        mid = (r1 + r2) / 2
        midc = (r1c + r2c) / 2
        if norm3d(mid - midc) > 5 * spacer:
            r1c, r2c = _along_centres(r1, r2, R, spacer)
    rvw1[0] = r1c
    rvw2[0] = r2c
    return True


@kernel(inline=True)
def alciatore_friction(rvw1, R1, rvw2, R2, a, b, c):
    """``AlciatoreBallBallFriction.calculate_friction``: ``a + b exp(-c v_rel)``."""
    n = unit_vector(rvw2[0] - rvw1[0])
    v1c = tangent_surface_velocity(rvw1, n, R1)
    v2c = tangent_surface_velocity(rvw2, -n, R2)
    return a + b * math.exp(-c * norm3d(v1c - v2c))


@kernel(inline=True)
def _allclose(x, y, rtol):
    """``np.allclose(x, y, rtol)`` of two 3-vectors (``atol`` 1e-8)."""
    for k in range(3):
        a, b = x[k], y[k]
        if a == b:
            continue
        if not (math.isfinite(b) and abs(a - b) <= 1e-08 + rtol * abs(b)):
            return False
    return True


@kernel(inline=True)
def touch_on(rvw1, rvw2):
    """``resolve_continually_touching`` on the velocities in place: balls moving on
    nearly together (radial speeds within 1 cm/s, headings aligned) get 10 % of the
    chaser's radial speed moved to the chased. The dot products are numpy's for
    3-vectors here: the sum of the products in order, no fused multiply-add. False
    where pooltool's momentum check would fail."""
    r1, r2, v1, v2 = rvw1[0], rvw2[0], rvw1[1], rvw2[1]
    v1_speed, v2_speed = norm3d(v1), norm3d(v2)
    if not (v1_speed > 0 and v2_speed > 0):
        return True
    loc = unit_vector(r2 - r1)
    v1_loc = dot(v1, loc)
    v2_loc = dot(v2, loc)
    aligned = dot(v1, v2) / (v1_speed * v2_speed) > 0.9
    if abs(v2_loc - v1_loc) < 0.01 and aligned:
        chaser = v1_loc if v1_loc > v2_loc else v2_loc
        stolen = chaser * 0.10
        if v1_loc > v2_loc:
            v1_new, v2_new = v1_loc - stolen, v2_loc + stolen
        else:
            v1_new, v2_new = v1_loc + stolen, v2_loc - stolen
        v1c = v1 - v1_loc * loc + v1_new * loc
        v2c = v2 - v2_loc * loc + v2_new * loc
        if not _allclose(v1 + v2, v1c + v2c, 1e-10):
            return False
        rvw1[1] = v1c
        rvw2[1] = v2c
    return True


@kernel
def _row(a0, a1, a2, x0, x1, x2):
    """One component of OpenBLAS's ``dgemv`` of three columns (see the module)."""
    return 0.0 + fma(a2, x2, fma(a0, x0, a1 * x1))


@kernel
def rotate(v, phi):
    """``ptmath.coordinate_rotation(v, phi)`` of a 3-vector (a new array), bit for bit."""
    c = np.cos(phi)
    s = np.sin(phi)
    out = np.empty(3)
    out[0] = _row(c, -s, 0.0, v[0], v[1], v[2])
    out[1] = _row(s, c, 0.0, v[0], v[1], v[2])
    out[2] = _row(0.0, 0.0, 1.0, v[0], v[1], v[2])
    return out


_UNIT_X = np.array([1.0, 0.0, 0.0])


@kernel(inline=True)
def frictional_inelastic(rvw1, rvw2, R, u_b, e_b):
    """``frictional_inelastic._resolve_ball_ball`` on copies: ``(rvw1_f, rvw2_f)``,
    operation for operation, with :func:`rotate` and :func:`jit.dot` for its BLAS calls."""
    rvw1 = rvw1.copy()
    rvw2 = rvw2.copy()
    unit_x = _UNIT_X
    theta = angle(rvw2[0] - rvw1[0], unit_x)
    rvw1[1] = rotate(rvw1[1], -theta)
    rvw1[2] = rotate(rvw1[2], -theta)
    rvw2[1] = rotate(rvw2[1], -theta)
    rvw2[2] = rotate(rvw2[2], -theta)

    v1_n_f = 0.5 * ((1.0 - e_b) * rvw1[1][0] + (1.0 + e_b) * rvw2[1][0])
    v2_n_f = 0.5 * ((1.0 + e_b) * rvw1[1][0] + (1.0 - e_b) * rvw2[1][0])
    D_v_n_magnitude = abs(v2_n_f - v1_n_f)
    w1_n_f = rvw1[2][0]
    w2_n_f = rvw2[2][0]
    rvw1[1][0] = 0.0
    rvw2[1][0] = 0.0
    rvw1[2][0] = 0.0
    rvw2[2][0] = 0.0
    rvw1_f = rvw1.copy()
    rvw2_f = rvw2.copy()

    v1_c = surface_velocity(rvw1, unit_x, R)
    v2_c = surface_velocity(rvw2, -unit_x, R)
    v12_c = v1_c - v2_c
    has_relative_velocity = norm3d(v12_c) > const.EPS
    v12_c_slip = v12_c
    if has_relative_velocity:
        v12_c_hat = unit_vector(v12_c)
        D_v1_t = u_b * D_v_n_magnitude * -v12_c_hat
        D_w1 = 2.5 / R * cross(unit_x, D_v1_t)
        rvw1_f[1] = rvw1[1] + D_v1_t
        rvw1_f[2] = rvw1[2] + D_w1
        rvw2_f[1] = rvw2[1] - D_v1_t
        rvw2_f[2] = rvw2[2] + D_w1
        v1_c_slip = surface_velocity(rvw1_f, unit_x, R)
        v2_c_slip = surface_velocity(rvw2_f, -unit_x, R)
        v12_c_slip = v1_c_slip - v2_c_slip

    if not has_relative_velocity or dot(v12_c, v12_c_slip) <= 0:
        D_v1_t = -(1.0 / 7.0) * (rvw1[1] - rvw2[1] + R * cross(rvw1[2] + rvw2[2], unit_x))
        D_w1 = -(5.0 / 14.0) * (cross(unit_x, rvw1[1] - rvw2[1]) / R + rvw1[2] + rvw2[2])
        rvw1_f[1] = rvw1[1] + D_v1_t
        rvw1_f[2] = rvw1[2] + D_w1
        rvw2_f[1] = rvw2[1] - D_v1_t
        rvw2_f[2] = rvw2[2] + D_w1

    rvw1_f[1][0] = v1_n_f
    rvw2_f[1][0] = v2_n_f
    rvw1_f[2][0] = w1_n_f
    rvw2_f[2][0] = w2_n_f
    rvw1_f[1] = rotate(rvw1_f[1], theta)
    rvw1_f[2] = rotate(rvw1_f[2], theta)
    rvw2_f[1] = rotate(rvw2_f[1], theta)
    rvw2_f[2] = rotate(rvw2_f[2], theta)
    rvw1_f[1][2] = 0.0
    rvw2_f[1][2] = 0.0
    return rvw1_f, rvw2_f


@kernel(inline=True)
def resolve_ball_ball(rvw1, s1, R1, e_b1, rvw2, s2, R2, e_b2, fa, fb, fc):
    """``FrictionalInelastic.resolve`` in place on ``rvw1``, ``rvw2`` (both balls then
    slide): returns :data:`OK`, :data:`NO_ROOT` or :data:`MOMENTUM`."""
    if not make_kiss(rvw1, s1, rvw2, s2, R1):
        return NO_ROOT
    u_b = alciatore_friction(rvw1, R1, rvw2, R2, fa, fb, fc)
    new1, new2 = frictional_inelastic(rvw1, rvw2, R1, u_b, (e_b1 + e_b2) / 2)
    rvw1[:] = new1
    rvw2[:] = new2
    if not touch_on(rvw1, rvw2):
        return MOMENTUM
    return OK

