"""The four motion transitions: when a ball's next one comes, and pooltool's
``CanonicalTransition`` resolving it."""

from __future__ import annotations

import numpy as np

from pool_marl.engine.evolve import roll_time, slide_time, spin_time
from pool_marl.engine.jit import POCKETED, ROLLING, SLIDING, SPINNING, STATIONARY, kernel

NONE, SPIN_STAT, ROLL_STAT, ROLL_SPIN, SLIDE_ROLL = range(5)
"""Transition kinds, the codes of the event log."""

_TOLERANCE = 1e-12


@kernel
def next_transition(rvw, i, s, t, R, u_s, u_sp, u_r, g):
    """pooltool's ``_next_transition`` of ball ``i`` in state ``s`` at clock ``t``:
    (time, kind); (inf, NONE) for a ball at rest or pocketed."""
    if s == STATIONARY or s == POCKETED:
        return np.inf, NONE
    if s == SPINNING:
        return t + spin_time(rvw, i, R, u_sp, g), SPIN_STAT
    if s == ROLLING:
        spin = spin_time(rvw, i, R, u_sp, g)
        roll = roll_time(rvw, i, u_r, g)
        return t + roll, (ROLL_SPIN if spin > roll else ROLL_STAT)
    if s == SLIDING:
        return t + slide_time(rvw, i, R, u_s, g), SLIDE_ROLL
    return np.nan, NONE


@kernel
def _small(x):
    return abs(x) < _TOLERANCE


@kernel(inline=True)
def resolve_transition(rvw, s, kind):
    """``CanonicalTransition.resolve`` on ``rvw`` in place: returns the new motion state,
    or -1 where pooltool's assertions fail (the wrong start state, or speeds not
    nearly zero at a stop)."""
    if kind == SPIN_STAT:
        start, end = SPINNING, STATIONARY
    elif kind == ROLL_STAT:
        start, end = ROLLING, STATIONARY
    elif kind == ROLL_SPIN:
        start, end = ROLLING, SPINNING
    elif kind == SLIDE_ROLL:
        start, end = SLIDING, ROLLING
    else:
        return -1
    if s != start:
        return -1
    v, w = rvw[1], rvw[2]
    if end == SPINNING:
        if not (_small(v[0]) and _small(v[1]) and _small(v[2]) and _small(w[0]) and _small(w[1])):
            return -1
        v[0] = v[1] = v[2] = 0.0
        w[0] = w[1] = 0.0
    elif end == STATIONARY:
        if not (_small(v[0]) and _small(v[1]) and _small(v[2])
                and _small(w[0]) and _small(w[1]) and _small(w[2])):
            return -1
        v[0] = v[1] = v[2] = 0.0
        w[0] = w[1] = w[2] = 0.0
    return end
