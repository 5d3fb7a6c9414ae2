"""The engine's scalar collision-time kernels against pooltool 0.6.0's ``solve.*``, bit
for bit: every table object of the arena's table, on random states in every motion
state and on the states balls have in real shots."""

from __future__ import annotations

import numpy as np
import pytest

import pooltool as pt
from pooltool.evolution.event_based import solve

from benchmarks.shot_sets import breaks, layouts
from pool_marl import physics
from pool_marl.engine import collision_time as ct
from pool_marl.engine.shot import _geometry

pytestmark = pytest.mark.stock_bits

P = pt.Ball.create("1").params
G, CNT, _ = _geometry(physics.TABLE)
NL, NC, NP = (int(c) for c in CNT)
MOVING = (pt.constants.sliding, pt.constants.rolling)
ANY = MOVING + (pt.constants.spinning, pt.constants.stationary, pt.constants.pocketed)


def _random_rvw(rng):
    rvw = rng.normal(size=(3, 3)) * rng.choice([0.0, 1e-13, 0.1, 1.0, 4.0], size=(3, 1))
    rvw[0] = rng.uniform(-0.05, 1.05), rng.uniform(-0.05, 2.05), P.R
    rvw[1, 2] = rng.choice([0.0, rvw[1, 2]])
    for k in range(3):  # exact zeros where a state has them
        if rng.random() < 0.2:
            rvw[rng.integers(1, 3), k] = rng.choice([0.0, -0.0])
    return rvw


def _bits(x) -> bytes:
    return np.float64(x).tobytes()


def _agree(rvw, s, mu) -> np.ndarray:
    """Every table object's time for a ball in state ``rvw``, ``s``, ours and stock's;
    how many of each kind (linear, circular, pocket) the ball meets."""
    met = np.zeros(3, dtype=int)
    E = np.empty((1, 3, 3))
    many = rvw[None]
    for k in range(NL):
        ref = solve.ball_linear_cushion_collision_time(rvw, s, G[k, 0], G[k, 1], G[k, 2], G[k, 3:6], G[k, 6:9],
                                                       int(G[k, 9]), mu, P.m, P.g, P.R)
        new = ct.linear(many, 0, s, G[k, 0], G[k, 1], G[k, 2], G[k, 3:6], G[k, 6:9], int(G[k, 9]), mu, P.g, P.R, E)
        assert _bits(new) == _bits(ref), ("linear", k, s, rvw)
        met[0] += ref < np.inf
    for k in range(NL, NL + NC):
        ref = solve.ball_circular_cushion_collision_time(rvw, s, G[k, 0], G[k, 1], G[k, 2], mu, P.m, P.g, P.R)
        new = ct.circular(many, 0, s, G[k, 0], G[k, 1], G[k, 2], mu, P.g, P.R)
        assert _bits(new) == _bits(ref), ("circular", k, s, rvw)
        met[1] += ref < np.inf
    for k in range(NL + NC, NL + NC + NP):
        ref = solve.ball_pocket_collision_time(rvw, s, G[k, 0], G[k, 1], G[k, 2], mu, P.m, P.g, P.R)
        new = ct.pocket(many, 0, s, G[k, 0], G[k, 1], G[k, 2], mu, P.g, P.R)
        assert _bits(new) == _bits(ref), ("pocket", k, s, rvw)
        met[2] += ref < np.inf
    return met


def _mu(s):
    return P.u_s if s == pt.constants.sliding else P.u_r


def test_table_objects_as_pooltool():
    rng = np.random.default_rng(0)
    met = np.zeros(3, dtype=int)
    for _ in range(1500):
        s = int(rng.choice(ANY))
        met += _agree(_random_rvw(rng), s, _mu(s))
    assert (met > 100).all(), met


def test_ball_pairs_as_pooltool():
    rng = np.random.default_rng(1)
    found = 0
    for _ in range(6000):
        r1, r2 = _random_rvw(rng), _random_rvw(rng)
        if rng.random() < 0.5:  # near each other, so that many pairs meet
            r2[0, :2] = r1[0, :2] + rng.normal(scale=0.1, size=2)
        s1, s2 = int(rng.choice(ANY)), int(rng.choice(ANY))
        args = (s1, s2, _mu(s1), _mu(s2))
        ref = solve.ball_ball_collision_time(r1, r2, *args, P.m, P.m, P.g, P.g, P.R)
        new = ct.ball_ball(r1[None], 0, r2[None], 0, *args, P.g, P.g, P.R)
        assert _bits(new) == _bits(ref), (s1, s2, r1, r2)
        found += ref < np.inf
    assert found > 500


def test_states_of_real_shots():
    n = 0
    for state, action, max_events in breaks(2, 5) + layouts(30, 6):
        system = pt.simulate(physics.build_system(state, action), max_events=max_events)
        moving = []
        for e in system.events:
            for a in e.agents:
                if isinstance(a.final, pt.Ball) and a.final.state.s in MOVING:
                    st = a.final.state
                    _agree(st.rvw, st.s, _mu(st.s))
                    moving.append((st.rvw, st.s))
                    n += 1
        for (r1, s1), (r2, s2) in zip(moving, moving[1:]):
            args = (s1, s2, _mu(s1), _mu(s2))
            ref = solve.ball_ball_collision_time(r1, r2, *args, P.m, P.m, P.g, P.g, P.R)
            assert _bits(ct.ball_ball(r1[None], 0, r2[None], 0, *args, P.g, P.g, P.R)) == _bits(ref)
    assert n > 200
