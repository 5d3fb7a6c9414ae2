"""pooltool's default ball-ball collision: ``FrictionalInelastic`` with
``AlciatoreBallBallFriction``, after ``make_kiss`` (the balls set exactly ``2R +
MIN_DIST`` apart), then ``resolve_continually_touching``; on the two balls' states in
place, in scalar operations (3-vectors as tuples, :mod:`pool_marl.engine.vec`): each
entry is computed by the operations pooltool's numpy and numba code apply to it, in its
order.

pooltool's ``_resolve_ball_ball`` rotates the velocities and spins into the line of
centres and back with ``coordinate_rotation``, ``np.dot`` of a 3x3 matrix and a
3-vector, which numba hands to BLAS (``dgemv``): OpenBLAS's kernel for three rows
(Haswell's and Zen's, built with FMA) computes each component as ``0 + fma(a2, x2,
fma(a0, x0, a1 * x1))``. :func:`rotate` writes that out, the same on every CPU; stock
itself differs where its OpenBLAS kernel does (one built without FMA sums unfused)."""

from __future__ import annotations

import math

import numpy as np

import pooltool.constants as const
from pooltool.ptmath.roots.quadratic import solve_complex

from pool_marl.engine import vec
from pool_marl.engine.jit import MIN_DIST, fma, kernel, nontranslating

OK, NO_ROOT, MOMENTUM = 0, 1, 2
"""What :func:`resolve_ball_ball` reports: resolved; ``make_kiss`` found no real root,
or ``resolve_continually_touching``'s momentum check failed (pooltool raises in both)."""


_X = (1.0, 0.0, 0.0)
_MINUS_X = (-1.0, -0.0, -0.0)  # numpy's -unit_x


@kernel
def _along_centres(r1, r2, R, spacer):
    """``_apply_fallback_positioning``: both balls moved along the line of centres."""
    correction = 2 * R - vec.norm(vec.sub(r2, r1)) + spacer
    u = vec.unit(vec.sub(r2, r1))
    return vec.sub(r1, vec.times(correction / 2, u)), vec.add(r2, vec.times(correction / 2, u))


@kernel
def make_kiss(rvw1, s1, rvw2, s2, R):
    """``CoreBallBallCollision.make_kiss`` on the positions in place; False where
    pooltool would raise (no root of the separation equation it keeps)."""
    r1, r2, v1, v2 = vec.row(rvw1, 0), vec.row(rvw2, 0), vec.row(rvw1, 1), vec.row(rvw2, 1)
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
        r1c = vec.add(r1, vec.times(t, v1))
        r2c = vec.add(r2, vec.times(t, v2))
        mid = vec.over(vec.add(r1, r2), 2)
        midc = vec.over(vec.add(r1c, r2c), 2)
        if vec.norm(vec.sub(mid, midc)) > 5 * spacer:
            r1c, r2c = _along_centres(r1, r2, R, spacer)
    vec.put(rvw1, 0, r1c)
    vec.put(rvw2, 0, r2c)
    return True


@kernel
def alciatore_friction(rvw1, R1, rvw2, R2, a, b, c):
    """``AlciatoreBallBallFriction.calculate_friction``: ``a + b exp(-c v_rel)``."""
    n = vec.unit(vec.sub(vec.row(rvw2, 0), vec.row(rvw1, 0)))
    v1c = _tangent_surface_velocity(vec.row(rvw1, 1), vec.row(rvw1, 2), n, R1)
    v2c = _tangent_surface_velocity(vec.row(rvw2, 1), vec.row(rvw2, 2), vec.neg(n), R2)
    return a + b * math.exp(-c * vec.norm(vec.sub(v1c, v2c)))


@kernel
def _tangent_surface_velocity(v, w, d, R):
    """``ptmath.tangent_surface_velocity``."""
    v_t = vec.sub(v, vec.times(vec.dot(v, d), d))
    return vec.add(v_t, vec.cross(w, vec.times(R, d)))


@kernel
def _allclose(x, y, rtol):
    """``np.allclose(x, y, rtol)`` of two 3-vectors (``atol`` 1e-8)."""
    for k in range(3):
        a, b = x[k], y[k]
        if a == b:
            continue
        if not (math.isfinite(b) and abs(a - b) <= 1e-08 + rtol * abs(b)):
            return False
    return True


@kernel
def touch_on(rvw1, rvw2):
    """``resolve_continually_touching`` on the velocities in place: balls moving on
    nearly together (radial speeds within 1 cm/s, headings aligned) get 10 % of the
    chaser's radial speed moved to the chased. The dot products are numpy's for
    3-vectors here: the sum of the products in order, no fused multiply-add. False
    where pooltool's momentum check would fail."""
    r1, r2, v1, v2 = vec.row(rvw1, 0), vec.row(rvw2, 0), vec.row(rvw1, 1), vec.row(rvw2, 1)
    v1_speed, v2_speed = vec.norm(v1), vec.norm(v2)
    if not (v1_speed > 0 and v2_speed > 0):
        return True
    loc = vec.unit(vec.sub(r2, r1))
    v1_loc = vec.dot(v1, loc)
    v2_loc = vec.dot(v2, loc)
    aligned = vec.dot(v1, v2) / (v1_speed * v2_speed) > 0.9
    if abs(v2_loc - v1_loc) < 0.01 and aligned:
        chaser = v1_loc if v1_loc > v2_loc else v2_loc
        stolen = chaser * 0.10
        if v1_loc > v2_loc:
            v1_new, v2_new = v1_loc - stolen, v2_loc + stolen
        else:
            v1_new, v2_new = v1_loc + stolen, v2_loc - stolen
        v1c = vec.add(vec.sub(v1, vec.times(v1_loc, loc)), vec.times(v1_new, loc))
        v2c = vec.add(vec.sub(v2, vec.times(v2_loc, loc)), vec.times(v2_new, loc))
        if not _allclose(vec.add(v1, v2), vec.add(v1c, v2c), 1e-10):
            return False
        vec.put(rvw1, 1, v1c)
        vec.put(rvw2, 1, v2c)
    return True


@kernel
def _row(a0, a1, a2, x0, x1, x2):
    """One component of OpenBLAS's ``dgemv`` of three columns (see the module)."""
    return 0.0 + fma(a2, x2, fma(a0, x0, a1 * x1))


@kernel
def rotate(v, phi):
    """``ptmath.coordinate_rotation(v, phi)`` of a 3-vector (a tuple or an array), bit for
    bit: a tuple."""
    c = np.cos(phi)
    s = np.sin(phi)
    x, y, z = v[0], v[1], v[2]
    return _row(c, -s, 0.0, x, y, z), _row(s, c, 0.0, x, y, z), _row(0.0, 0.0, 1.0, x, y, z)


@kernel
def frictional_inelastic(rvw1, rvw2, R, u_b, e_b):
    """``frictional_inelastic._resolve_ball_ball`` in place, operation for operation,
    with :func:`rotate` and :func:`jit.dot` for its BLAS calls."""
    d = vec.sub(vec.row(rvw2, 0), vec.row(rvw1, 0))
    theta = math.atan2(d[1], d[0]) - math.atan2(0.0, 1.0)  # ptmath.angle(d, unit_x)
    if theta < 0:
        theta = 2 * np.pi + theta
    v1, w1 = rotate(vec.row(rvw1, 1), -theta), rotate(vec.row(rvw1, 2), -theta)
    v2, w2 = rotate(vec.row(rvw2, 1), -theta), rotate(vec.row(rvw2, 2), -theta)

    v1_n_f = 0.5 * ((1.0 - e_b) * v1[0] + (1.0 + e_b) * v2[0])
    v2_n_f = 0.5 * ((1.0 + e_b) * v1[0] + (1.0 - e_b) * v2[0])
    D_v_n_magnitude = abs(v2_n_f - v1_n_f)
    w1_n_f = w1[0]
    w2_n_f = w2[0]
    v1, v2 = (0.0, v1[1], v1[2]), (0.0, v2[1], v2[2])
    w1, w2 = (0.0, w1[1], w1[2]), (0.0, w2[1], w2[2])
    v1_f, w1_f, v2_f, w2_f = v1, w1, v2, w2

    v12_c = vec.sub(vec.surface_velocity(v1, w1, _X, R), vec.surface_velocity(v2, w2, _MINUS_X, R))
    has_relative_velocity = vec.norm(v12_c) > const.EPS
    v12_c_slip = v12_c
    if has_relative_velocity:
        D_v1_t = vec.times(u_b * D_v_n_magnitude, vec.neg(vec.unit(v12_c)))
        D_w1 = vec.times(2.5 / R, vec.cross(_X, D_v1_t))
        v1_f, w1_f = vec.add(v1, D_v1_t), vec.add(w1, D_w1)
        v2_f, w2_f = vec.sub(v2, D_v1_t), vec.add(w2, D_w1)
        v12_c_slip = vec.sub(vec.surface_velocity(v1_f, w1_f, _X, R), vec.surface_velocity(v2_f, w2_f, _MINUS_X, R))

    if not has_relative_velocity or vec.dot(v12_c, v12_c_slip) <= 0:
        D_v1_t = vec.times(-(1.0 / 7.0), vec.add(vec.sub(v1, v2), vec.times(R, vec.cross(vec.add(w1, w2), _X))))
        D_w1 = vec.times(-(5.0 / 14.0), vec.add(vec.add(vec.over(vec.cross(_X, vec.sub(v1, v2)), R), w1), w2))
        v1_f, w1_f = vec.add(v1, D_v1_t), vec.add(w1, D_w1)
        v2_f, w2_f = vec.sub(v2, D_v1_t), vec.add(w2, D_w1)

    v1_f, w1_f = (v1_n_f, v1_f[1], v1_f[2]), (w1_n_f, w1_f[1], w1_f[2])
    v2_f, w2_f = (v2_n_f, v2_f[1], v2_f[2]), (w2_n_f, w2_f[1], w2_f[2])
    v1_f, w1_f = rotate(v1_f, theta), rotate(w1_f, theta)
    v2_f, w2_f = rotate(v2_f, theta), rotate(w2_f, theta)
    vec.put(rvw1, 1, (v1_f[0], v1_f[1], 0.0))
    vec.put(rvw1, 2, w1_f)
    vec.put(rvw2, 1, (v2_f[0], v2_f[1], 0.0))
    vec.put(rvw2, 2, w2_f)


@kernel
def resolve_ball_ball(rvw1, s1, R1, e_b1, rvw2, s2, R2, e_b2, fa, fb, fc):
    """``FrictionalInelastic.resolve`` in place on ``rvw1``, ``rvw2`` (both balls then
    slide): returns :data:`OK`, :data:`NO_ROOT` or :data:`MOMENTUM`."""
    if not make_kiss(rvw1, s1, rvw2, s2, R1):
        return NO_ROOT
    u_b = alciatore_friction(rvw1, R1, rvw2, R2, fa, fb, fc)
    frictional_inelastic(rvw1, rvw2, R1, u_b, (e_b1 + e_b2) / 2)
    if not touch_on(rvw1, rvw2):
        return MOMENTUM
    return OK
