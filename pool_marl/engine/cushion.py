"""The ball-cushion resolver of pooltool 0.6.0's default engine, compiled.

pooltool resolves a ball-cushion event with ``StrongeCompliantLinear`` /
``StrongeCompliantCircular`` (``omega_ratio=1.8`` in the default resolver): ``make_kiss``
moves the ball back along its velocity until it nearly touches the cushion, then the
1-D Stronge compliant frictional inelastic collision (its slip times found by scipy's
``toms748``) gives the new velocity and spin. This module does the same floating-point
operations in the same order, in numba, so the new state is bit-identical:

``resolve_linear(rvw, s, R, m, f_c, e_c, p1, p2, omega_ratio) -> (rvw_out, s_out, code)``
    A ball against a linear cushion segment from ``p1`` to ``p2`` (3-vectors, as
    ``LinearCushionSegment.p1/p2``).
``resolve_circular(rvw, s, R, m, f_c, e_c, center, radius, omega_ratio) -> (rvw_out, s_out, code)``
    A ball against a circular cushion segment (``CircularCushionSegment.center/radius``).

``rvw`` is the ball's (3, 3) float64 state before the event (left untouched), ``s`` its
motion state, ``R, m, f_c, e_c`` its ``BallParams``. ``rvw_out`` is a new array, ``s_out``
is ``sliding`` (the state's time is the event's: the caller sets it). ``code`` is
``OK``, or ``FALLBACK`` where stock pooltool raises (its assertions: a ball leaving the
cushion, a slip time outside its bracket, the model's final ``np.allclose`` check;
``toms748`` meeting a NaN, a sign error or 100 iterations; ``make_kiss`` finding no
real root): the caller then hands the event to stock pooltool, whose error is its own.
Then ``rvw_out`` and ``s_out`` are meaningless.

What makes it exact: pooltool's numba kernels ``solve_complex`` and the Stronge closed
forms are called as they are; ``cross``, ``norm3d``, ``unit_vector`` and
``surface_velocity``, the Python parts (``make_kiss``, the model, the 1-D solve,
``toms748``) and the kernels that call BLAS are written out with the same operations in
the same order, the vectors as tuples (:mod:`pool_marl.engine.vec`: no arrays to
allocate).
``np.dot`` of 3-vectors is OpenBLAS's ``ddot``, which on this machine's kernels
(Haswell, and Zen and Sandybridge forced with ``OPENBLAS_CORETYPE``) sums the products
first to last from a zero, unfused; ``jit.dot`` does that, the same on every CPU (an
OpenBLAS built for another kernel, e.g. forced to Prescott, sums otherwise: there stock
would differ from this module in the last bit of some dot products). Python's and numpy's scalar
``x**2`` call libm's ``pow``, which differs from ``x*x`` in the last bit for about one
value in a thousand; LLVM rewrites ``pow(x, 2.0)`` as ``x*x``, so ``jit.square`` calls
libm's ``pow`` as such (marked ``nobuiltin``). ``math.sin/cos/acos/sqrt`` are libm's, as in Python.
No numpy vector math (``np.sin``, ``np.exp``, ...) is on the path.

Nothing found so far is out of reach: ``tests/pool_marl/test_engine_cushion.py`` finds
every captured and adversarial case equal, and ``FALLBACK`` exactly where stock raises.
Besides ``ddot`` above, the floats depend on what stock's depend on, in the same
process: glibc's ``pow``, ``sin``, ``cos`` and ``acos`` (which pick FMA variants on CPUs
that have FMA). Numba's code itself gives the same bytes built for the generic x86-64
target as for the host (tested).
"""

from __future__ import annotations

import math

import numpy as np
from pooltool.constants import MIN_DIST, sliding
from pooltool.physics.resolve import stronge_compliant as _sc
from pooltool.ptmath.roots.quadratic import solve_complex

from pool_marl.engine import vec
from pool_marl.engine.jit import kernel, nontranslating, square

OK = 0
FALLBACK = 1

_EPS = 2.220446049250313e-16  # np.finfo(float).eps
_XTOL = 2e-12  # scipy.optimize toms748's defaults: xtol, rtol, maxiter
_RTOL = 4 * _EPS
_MAXITER = 100
_BETA_T = 3.5  # sphere on a half-space, as in pooltool's model
_BETA_N = 1.0
_K_N = 1e3

# The two functions whose root is a slip time (passed as np.int64: see jit.kernel).
_INITIAL_STICK = 0
_STICK = 1

_jit = kernel


@_jit
def _isclose(x, y, rtol, atol):
    """``np.isclose`` of two finite-or-not floats."""
    return (abs(x - y) <= atol + rtol * abs(y) and math.isfinite(y)) or x == y


@_jit
def _sign(x):
    if x > 0:
        return 1.0
    if x < 0:
        return -1.0
    return x


# ---------------------------------------------------------------- the slip-time root


@_jit
def _slip_f(kind, p, t):
    """The function ``slip_time_for_initial_stick`` (``kind == _INITIAL_STICK``) or
    ``slip_time_for_stick`` gives ``toms748``; ``p`` holds its closure's values."""
    if kind == _INITIAL_STICK:
        v_t_0_by_v_n_0, omega_t, omega_n, mu, e_n, eta_squared = p[0], p[1], p[2], p[3], p[4], p[5]
        return abs(-v_t_0_by_v_n_0 * math.sin(omega_t * t)) - (
            mu * eta_squared * omega_t / omega_n * math.sin(_sc.phase_angle_restitution(t, omega_n, e_n))
        )
    omega_n, mu, v_n_0, u_t_stick, omega_t, t_stick, v_t_stick, eta_squared, e_n = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]
    )
    return abs(
        omega_n
        / (mu * v_n_0)
        * (
            u_t_stick * math.cos(omega_t * (t - t_stick))
            - v_t_stick / omega_t * math.sin(omega_t * (t - t_stick))
        )
    ) - eta_squared * math.sin(_sc.phase_angle_restitution(t, omega_n, e_n))


@_jit
def _bracket(a, b, fa, fb, c, fc):
    """scipy's ``_update_bracket``: the new bracket and the discarded end point."""
    if _sign(fa) * _sign(fc) > 0:
        return c, b, fc, fb, a, fa
    return a, c, fa, fc, b, fb


@_jit(inline=True)
def _secant(a, b, fa, fb):
    if fa == fb:
        return np.nan
    if abs(fb) > abs(fa):
        return (-fa / fb * b + a) / (1 - fa / fb)
    return (-fb / fa * a + b) / (1 - fb / fa)


@_jit(inline=True)
def _notclose(fa, fb, fd, fe):
    """scipy's ``_notclose`` with ``rtol=0, atol=32 eps`` of four finite values."""
    atol = 32 * _EPS
    if fa == 0 or fb == 0 or fd == 0 or fe == 0:
        return False
    f = (fa, fb, fd, fe)
    for i in range(3):
        for j in range(i + 1, 4):
            if _isclose(f[i], f[j], 0.0, atol):
                return False
    return True


@_jit(inline=True)
def _inverse_poly_zero(a, b, d, e, fa, fb, fd, fe):
    """scipy's ``_inverse_poly_zero``: Neville's algorithm through (fa, a), (fb, b),
    (fd, d), (fe, e) at 0, its arrays written out element by element."""
    x = np.array([fa, fb, fd, fe])
    Q = np.zeros((4, 4))
    D = np.zeros((4, 4))
    Q[0, 0], Q[1, 0], Q[2, 0], Q[3, 0] = a, b, d, e
    D[0, 0], D[1, 0], D[2, 0], D[3, 0] = a, b, d, e
    for k in range(1, 4):
        for j in range(4 - k):
            alpha = D[k + j, k - 1] - Q[k - 1 + j, k - 1]
            diffik = x[j] - x[k + j]
            Q[k + j, k] = (x[k + j] - 0.0) / diffik * alpha
            D[k + j, k] = (x[j] - 0.0) / diffik * alpha
    total = 0.0  # numpy's sum of three: from 0.0, left to right
    total += Q[3, 1]
    total += Q[3, 2]
    total += Q[3, 3]
    return total + Q[3, 0]


@_jit(inline=True)
def _newton_quadratic(a, b, fa, fb, d, fd, k):
    """scipy's ``_newton_quadratic``."""
    B = (fb - fa) / (b - a)
    row1 = (fd - fb) / (d - b)
    A = (row1 - B) / (d - a)
    if A == 0:
        return a - fa / B
    r = a if _sign(A) * _sign(fa) > 0 else b
    for _ in range(k):
        r1 = r - ((A * (r - b) + B) * (r - a) + fa) / (B + A * (2 * r - a - b))
        if not (a < r1 < b):
            if a < r < b:
                return r
            return (a + b) / 2.0
        r = r1
    return r


@_jit
def _toms748(kind, p, a, b):
    """``scipy.optimize.toms748(f, a, b)`` with its defaults (k=1, xtol=2e-12,
    rtol=4 eps, maxiter=100): ``(root, ok)``; ``ok`` is False where scipy raises."""
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        return np.nan, False
    fa = _slip_f(kind, p, a)
    if not math.isfinite(fa):
        return np.nan, False
    if fa == 0:
        return a, True
    fb = _slip_f(kind, p, b)
    if not math.isfinite(fb):
        return np.nan, False
    if fb == 0:
        return b, True
    if _sign(fb) * _sign(fa) > 0:
        return np.nan, False

    c = _secant(a, b, fa, fb)
    if not (a < c < b):
        c = (a + b) / 2.0
    fc = _slip_f(kind, p, c)
    if not math.isfinite(fc):
        return np.nan, False
    if fc == 0:
        return c, True
    a, b, fa, fb, d, fd = _bracket(a, b, fa, fb, c, fc)
    e = fe = np.nan
    have_e = False
    iterations = 1

    while True:
        iterations += 1
        ab_width = b - a

        found = False
        if have_e and _notclose(fa, fb, fd, fe):
            c0 = _inverse_poly_zero(a, b, d, e, fa, fb, fd, fe)
            if a < c0 < b:
                c = c0
                found = True
        if not found:
            c = _newton_quadratic(a, b, fa, fb, d, fd, 2)
        fc = _slip_f(kind, p, c)
        if not math.isfinite(fc):
            return np.nan, False
        if fc == 0:
            return c, True
        e, fe = d, fd
        have_e = True
        a, b, fa, fb, d, fd = _bracket(a, b, fa, fb, c, fc)

        if abs(fa) < abs(fb):
            uix, u, fu, other = 0, a, fa, b
        else:
            uix, u, fu, other = 1, b, fb, a
        A = (fb - fa) / (b - a)
        c = u - 2 * fu / A
        if abs(c - u) > 0.5 * (b - a):
            c = (a + b) / 2.0
        else:
            if _isclose(c, u, _EPS, 0.0):
                _, exp_u = math.frexp(fu)
                _, exp_other = math.frexp(fb if uix == 0 else fa)
                if exp_u < exp_other - 50:
                    c = (31 * u + other) / 32
                else:
                    mm = 1 if uix == 0 else -1
                    adj = mm * abs(c) * _RTOL + mm * _XTOL
                    c = u + adj
                if not (a < c < b):
                    c = (a + b) / 2.0
        fc = _slip_f(kind, p, c)
        if not math.isfinite(fc):
            return np.nan, False
        if fc == 0:
            return c, True
        e, fe = d, fd
        a, b, fa, fb, d, fd = _bracket(a, b, fa, fb, c, fc)

        if b - a > 0.5 * ab_width:
            e, fe = d, fd
            z = (a + b) / 2.0
            fz = _slip_f(kind, p, z)
            if not math.isfinite(fz):
                return np.nan, False
            if fz == 0:
                return z, True
            a, b, fa, fb, d, fd = _bracket(a, b, fa, fb, z, fz)

        if _isclose(a, b, _RTOL, _XTOL):
            return (a + b) / 2.0, True
        if iterations >= _MAXITER:
            return np.nan, False


# ---------------------------------------------------------------- the 1-D Stronge solve


@_jit(inline=True)
def _nondimensional_stick_time(v_t_0_by_v_n_0, beta_t_by_beta_n, mu, e_n, eta_squared):
    """``nondimensional_stick_time_for_initial_slip``: ``(tau, ok)``, ``ok`` False
    where one of its assertions fails."""
    if not (
        mu * eta_squared <= v_t_0_by_v_n_0
        and v_t_0_by_v_n_0 <= mu * ((1 + e_n) * beta_t_by_beta_n - eta_squared / e_n)
    ):
        return np.nan, False
    if v_t_0_by_v_n_0 <= mu * beta_t_by_beta_n:
        x = ((v_t_0_by_v_n_0 / mu) - beta_t_by_beta_n) / (eta_squared - beta_t_by_beta_n)
        if not (-1 <= x and x <= 1):
            return np.nan, False
        result = (2 / math.pi) * math.acos(x)
        if not (0 <= result and result <= 1):
            return np.nan, False
    else:
        x = ((v_t_0_by_v_n_0 / mu) - beta_t_by_beta_n) / (eta_squared / e_n - e_n * beta_t_by_beta_n)
        if not (-1 <= x and x <= 1):
            return np.nan, False
        result = (2 / math.pi) * (math.acos(x) - _sc.t_c_shift(e_n)) * e_n
        if not (1 <= result and result <= (1 + e_n)):
            return np.nan, False
    return result, True


@_jit(inline=True)
def stronge_1d(v_t_0, v_n_0, m, beta_t, beta_n, mu, e_n, k_n, eta_squared):
    """``resolve_collinear_compliant_frictional_inelastic_collision``:
    ``(v_t_f, v_n_f, code)``."""
    if not (v_t_0 <= 0 and v_n_0 < 0):
        return np.nan, np.nan, FALLBACK
    beta_t_by_beta_n = beta_t / beta_n
    v_t_0_by_v_n_0 = v_t_0 / v_n_0
    omega_n = _sc.frequency_n(beta_n, k_n, m)
    omega_t = _sc.frequency_t(omega_n, beta_t_by_beta_n, eta_squared)
    if not (1 < omega_t / omega_n and omega_t / omega_n < 2):
        return np.nan, np.nan, FALLBACK
    t_c = _sc.compression_duration(omega_n)
    t_f = _sc.collision_duration(t_c, e_n)

    if _sc.is_gross_slip(v_t_0_by_v_n_0, mu, e_n, eta_squared, beta_t_by_beta_n):
        v_t_f = v_t_0 - mu * v_n_0 * beta_t_by_beta_n * (1 + e_n)
    elif _sc.is_initial_stick(v_t_0_by_v_n_0, mu, eta_squared):
        if _isclose(v_t_0_by_v_n_0, 0.0, 1e-05, 1e-08):
            t_slip = t_f
        elif _isclose(v_t_0_by_v_n_0, mu * eta_squared, 1e-05, 1e-08):
            t_slip = t_c
        else:
            p = (v_t_0_by_v_n_0, omega_t, omega_n, mu, e_n, eta_squared, 0.0, 0.0, 0.0)
            t_slip, ok = _toms748(np.int64(_INITIAL_STICK), p, t_c, t_f)
            if not ok or not (t_c <= t_slip and t_slip <= t_f):
                return np.nan, np.nan, FALLBACK
        v_t_stick_to_slip = _sc.v_t_stick(t_slip, omega_t, v_t_0, 0.0, 0.0)  # its defaults
        v_t_f = v_t_stick_to_slip + mu * v_n_0 * beta_t_by_beta_n * e_n * (
            1 + math.cos(omega_n * t_slip / e_n + _sc.t_c_shift(e_n))
        )
    else:
        tau, ok = _nondimensional_stick_time(v_t_0_by_v_n_0, beta_t_by_beta_n, mu, e_n, eta_squared)
        if not ok:
            return np.nan, np.nan, FALLBACK
        t_stick = t_c * tau
        u_t_slip_to_stick = _sc.u_t_initial_slip(t_stick, t_c, v_n_0, mu, eta_squared, omega_n, e_n)
        v_t_slip_to_stick = _sc.v_t_initial_slip(
            t_stick, t_c, v_t_0, v_n_0, mu, beta_t_by_beta_n, omega_n, e_n
        )
        if _isclose(v_t_0_by_v_n_0, mu * eta_squared, 1e-05, 1e-08):
            t_slip = t_c
        elif _isclose(v_t_0_by_v_n_0, mu * ((1 + e_n) * beta_t_by_beta_n - eta_squared / e_n), 1e-05, 1e-08):
            t_slip = t_f
        else:
            p = (omega_n, mu, v_n_0, u_t_slip_to_stick, omega_t, t_stick, v_t_slip_to_stick, eta_squared, e_n)
            t_slip, ok = _toms748(np.int64(_STICK), p, t_c, t_f)
            if not ok or not (t_stick <= t_slip and t_slip <= t_f):
                return np.nan, np.nan, FALLBACK
        v_t_stick_to_slip = _sc.v_t_stick(t_slip, omega_t, v_t_slip_to_stick, u_t_slip_to_stick, t_stick)
        v_t_f = v_t_stick_to_slip + beta_t_by_beta_n * mu * v_n_0 * e_n * (
            1 + math.cos(_sc.phase_angle_restitution(t_slip, omega_n, e_n))
        )

    v_n_f = _sc.v_n_restitution(t_f, v_n_0, omega_n, e_n)
    return v_t_f, v_n_f, OK


# ---------------------------------------------------------------- make_kiss and the model


@_jit
def _decompose_normal_tangent(v, n):
    """``ptmath.decompose_normal_tangent(v, n, flip_tangent_direction=True)``."""
    v_n = vec.dot(n, v)
    n_cross_v = vec.cross(n, v)
    v_t = -vec.norm(n_cross_v)
    t = vec.over(vec.cross(n_cross_v, n), v_t) if v_t != 0 else (0.0, 0.0, 0.0)
    return v_n, v_t, t


@_jit
def _linear_normal(p1, p2):
    """``LinearCushionSegment.normal`` and ``unit_axis``."""
    p1x, p1y = p1[0], p1[1]
    p2x, p2y = p2[0], p2[1]
    lx = 1.0 if (p2x - p1x) == 0 else -(p2y - p1y) / (p2x - p1x)
    ly = 0.0 if (p2[0] - p1[0]) == 0 else 1.0
    axis = vec.sub(p2, p1)
    return vec.unit((lx, ly, 0.0)), vec.over(axis, vec.norm(axis))


@_jit
def _kiss_linear(rvw, s, R, p1, p2, normal):
    """``CoreBallLCushionCollision.make_kiss`` on ``rvw`` in place: False where stock
    raises."""
    spacer = MIN_DIST
    r = vec.row(rvw, 0)
    v = vec.row(rvw, 1)
    if not nontranslating(s):
        n = normal if vec.dot(normal, v) > 0 else vec.neg(normal)
        d0 = vec.dot(vec.sub(r, p1), n)
        vn = vec.dot(v, n)
        t1 = (R + spacer - d0) / vn
        t2 = (-(R + spacer) - d0) / vn
        t = t1 if abs(t1) < abs(t2) else t2
        if not vec.norm(vec.times(t, v)) > 5 * spacer:
            vec.put(rvw, 0, vec.add(r, vec.times(t, v)))
            return True
    diff = vec.sub(p2, p1)  # ptmath.point_on_line_closest_to_point(p1, p2, rvw[0])
    length2 = vec.dot(diff, diff)
    if length2 == 0:  # a segment of no length: stock divides by zero and raises
        return False
    c = vec.add(p1, vec.times(-vec.dot(vec.sub(p1, r), diff) / length2, diff))
    c = (c[0], c[1], r[2])
    direction = vec.unit(vec.sub(r, c))
    vec.put(rvw, 0, vec.add(c, vec.times(R + spacer, direction)))
    return True


@_jit
def _kiss_circular(rvw, s, R, center, radius):
    """``CoreBallCCushionCollision.make_kiss`` on ``rvw`` in place: ``ok`` False
    where it finds no real root (stock: ``argmin`` of an empty array raises)."""
    spacer = MIN_DIST
    r = vec.row(rvw, 0)
    v = vec.row(rvw, 1)
    if not nontranslating(s):
        c = (center[0], center[1], r[2])
        diff = vec.sub(r, c)
        target = R + radius + spacer
        alpha = square(v[0]) + square(v[1])
        beta = 2 * (diff[0] * v[0] + diff[1] * v[1])
        gamma = square(diff[0]) + square(diff[1]) - square(target)
        roots = solve_complex(alpha, beta, gamma)
        t = np.nan
        best = np.inf
        found = False
        for k in range(2):
            if abs(roots[k].imag) / abs(roots[k].real) < 1e-3:
                x = roots[k].real
                if not found or abs(x) < best:  # argmin: the first of the smallest
                    t, best, found = x, abs(x), True
        if not found:
            return False
        if not vec.norm(vec.times(t, v)) > 5 * spacer:
            vec.put(rvw, 0, vec.add(r, vec.times(t, v)))
            return True
    c = (center[0], center[1], r[2])
    direction = vec.unit(vec.sub(r, c))
    vec.put(rvw, 0, vec.add(c, vec.times(R + radius + spacer, direction)))
    return True


@_jit
def _stronge_model(rvw, normal, R, m, f_c, e_c, omega_ratio):
    """The model's ``_solve`` on the kissing ``rvw`` (in place): the code."""
    inward = vec.neg(normal)
    relative_contact_velocity = vec.surface_velocity(vec.row(rvw, 1), vec.row(rvw, 2), inward, R)
    v_n_0, v_t_0, tangent = _decompose_normal_tangent(relative_contact_velocity, normal)
    beta_t_by_beta_n = _BETA_T / _BETA_N
    v_t_f, v_n_f, code = stronge_1d(
        v_t_0, v_n_0, m, _BETA_T, _BETA_N, f_c, e_c, _K_N, beta_t_by_beta_n / square(omega_ratio)
    )
    if code != OK:
        return code
    Dv_n = (v_n_f - v_n_0) / _BETA_N
    v = vec.add(vec.row(rvw, 1), vec.times(Dv_n, normal))
    Dv_t = (v_t_f - v_t_0) / _BETA_T
    v = vec.add(v, vec.times(Dv_t, tangent))
    w = vec.add(vec.row(rvw, 2), vec.times(2.5 / R, vec.cross(inward, vec.times(Dv_t, tangent))))
    vec.put(rvw, 1, v)
    vec.put(rvw, 2, w)
    v_c_f = vec.add(vec.times(v_n_f, normal), vec.times(v_t_f, tangent))
    after = vec.surface_velocity(v, w, inward, R)
    for k in range(3):  # the model's assert np.allclose(v_c_f, after)
        if not _isclose(v_c_f[k], after[k], 1e-05, 1e-08):
            return FALLBACK
    rvw[1, 2] = 0.0
    return OK


@_jit
def resolve_linear(rvw, s, R, m, f_c, e_c, p1, p2, omega_ratio):
    """``StrongeCompliantLinear(omega_ratio).resolve`` of a ball on the segment
    ``p1``-``p2``: ``(rvw_out, s_out, code)``."""
    out = rvw.copy()
    p1, p2 = vec.of(p1), vec.of(p2)
    normal, unit_axis = _linear_normal(p1, p2)
    if not _kiss_linear(out, s, R, p1, p2, normal):
        return out, sliding, FALLBACK
    r = vec.sub(vec.row(out, 0), p1)
    normal_3d = vec.unit(vec.sub(r, vec.times(vec.dot(r, unit_axis), unit_axis)))
    code = _stronge_model(out, normal_3d, R, m, f_c, e_c, omega_ratio)
    return out, sliding, code


@_jit
def resolve_circular(rvw, s, R, m, f_c, e_c, center, radius, omega_ratio):
    """``StrongeCompliantCircular(omega_ratio).resolve`` of a ball on the circular
    segment (``center``, ``radius``): ``(rvw_out, s_out, code)``."""
    out = rvw.copy()
    center = vec.of(center)
    if not _kiss_circular(out, s, R, center, radius):
        return out, sliding, FALLBACK
    normal_3d = vec.unit(vec.sub(vec.row(out, 0), center))
    code = _stronge_model(out, normal_3d, R, m, f_c, e_c, omega_ratio)
    return out, sliding, code
