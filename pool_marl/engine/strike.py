"""pooltool's default stick-ball strike: ``InstantaneousPoint`` (``cue_strike``, the
contact point from the cue's ``a``, ``b`` and elevation) with its squirt angle, in
scalars (3-vectors as tuples, :mod:`pool_marl.engine.vec`).

pooltool computes it in Python with numpy's float64 ``sin``, ``cos``, ``arctan2`` and
``sqrt``; here they are the C library's (``math.*``), which is what numpy's scalar
float64 trigonometry falls back to on a CPU without AVX-512. Where numpy dispatches to
its AVX-512 code, stock pooltool's strike differs in the last bits; this one does not.
Its rotations (``ptmath.coordinate_rotation``, BLAS) are :func:`ball_ball.rotate`."""

from __future__ import annotations

import math

import numpy as np

from pool_marl.engine import vec
from pool_marl.engine.ball_ball import rotate
from pool_marl.engine.jit import kernel, square

_PI = np.pi


@kernel(inline=True)
def squirt_angle(m_b, m_e, a, throttle):
    """``get_squirt_angle``: the cue ball's deflection (radians, positive to the left)."""
    m_r = m_b / m_e
    A = 1 - square(a)
    numerator = 5 / 2 * a * math.sqrt(A)
    denominator = 1 + m_r + 5 / 2 * A
    return -throttle * math.atan2(numerator, denominator)


@kernel(inline=True)
def cue_strike(m, M, R, V0, phi, theta, Qa, Qc, Qb):
    """``cue_strike``: the struck ball's velocity and spin in the table's frame."""
    phi = phi * (_PI / 180)
    theta = theta * (_PI / 180)
    I_m = 2 / 5 * square(R)
    a, c, b = Qa, Qc, Qb
    ct, st = math.cos(theta), math.sin(theta)
    numerator = 2 * V0
    bc, cs = b * ct, c * st
    temp = square(a) + square(bc) + square(cs) - 2 * b * c * ct * st
    denominator = 1 + m / M + temp / I_m
    v = numerator / denominator
    nv = -v
    v_B = (nv * 0.0, nv * ct, nv * 0.0)
    w_B = vec.times(v / I_m, (-c * st + b * ct, a * st, -a * ct))
    rot_angle = phi + _PI / 2
    return rotate(v_B, rot_angle), rotate(w_B, rot_angle)


@kernel(inline=True)
def strike(rvw, m, R, M, end_mass, V0, phi, theta, a, b, english_throttle, squirt_throttle):
    """``InstantaneousPoint.solve`` on the cue ball's ``rvw`` in place (it then slides)."""
    theta_rad = theta * _PI / 180
    cue_c = math.sqrt(1.0 - square(a) - square(b))
    ball_a = a
    ball_c = math.cos(theta_rad) * cue_c - math.sin(theta_rad) * b
    ball_b = math.sin(theta_rad) * cue_c + math.cos(theta_rad) * b
    v, w = cue_strike(m, M, R, V0, phi, theta, R * ball_a, R * ball_c, R * ball_b)
    alpha = squirt_angle(m, end_mass, ball_a, squirt_throttle)
    vec.put(rvw, 1, rotate(v, alpha))
    vec.put(rvw, 2, vec.times(english_throttle, w))
