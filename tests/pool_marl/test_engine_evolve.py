"""The engine's scalar evolution against pooltool 0.6.0's ``evolve_ball_motion``, bit
for bit, on random states in every motion state and on the states of real shots."""

from __future__ import annotations

import numpy as np
import pytest

import pooltool as pt
from pooltool.physics.evolve import evolve_ball_motion
from pooltool.ptmath import coordinate_rotation

from benchmarks.shot_sets import breaks, layouts
from pool_marl.engine import evolve
from pool_marl.physics import build_system

pytestmark = pytest.mark.stock_bits

P = pt.Ball.create("1").params


def _random_rvw(rng):
    rvw = rng.normal(size=(3, 3)) * rng.choice([0.0, 1e-13, 0.01, 1.0, 5.0], size=(3, 1))
    rvw[0] = rng.uniform(0, 1, 3)
    rvw[1, 2] = rng.choice([0.0, rvw[1, 2]])
    for k in range(3):  # exact zeros where a state has them
        if rng.random() < 0.2:
            rvw[rng.integers(1, 3), k] = rng.choice([0.0, -0.0])
    return rvw


def test_rotations_as_blas():
    rng = np.random.default_rng(0)
    for _ in range(20000):
        rvw = _random_rvw(rng)
        phi = rng.choice([rng.uniform(-7, 7), 0.0, np.pi / 2, -np.pi])
        assert np.array(evolve.rotate(*rvw[1], phi)).tobytes() == coordinate_rotation(rvw[1], phi).tobytes()
        assert evolve.rotate_rows(rvw, phi).tobytes() == coordinate_rotation(rvw.T, phi).T.tobytes()


def test_evolution_as_pooltool():
    rng = np.random.default_rng(1)
    for _ in range(20000):
        rvw = _random_rvw(rng)
        state = int(rng.choice([pt.constants.sliding, pt.constants.rolling, pt.constants.spinning,
                                pt.constants.stationary]))
        t = float(rng.choice([0.0, rng.uniform(0, 1e-3), rng.uniform(0, 3), 1e-12]))
        ref, s_ref = evolve_ball_motion(state, rvw, P.R, P.m, P.u_s, P.u_sp, P.u_r, P.g, t)
        new, s_new = evolve.evolve(state, rvw, P.R, P.u_s, P.u_sp, P.u_r, P.g, t)
        assert s_new == s_ref and new.tobytes() == ref.tobytes(), (state, t, rvw)


def test_evolution_of_real_shots_states():
    rng = np.random.default_rng(2)
    n = 0
    for state, action, max_events in breaks(2, 3) + layouts(20, 4):
        system = pt.simulate(build_system(state, action), max_events=max_events)
        for e in system.events:
            for a in e.agents:
                if isinstance(a.final, pt.Ball) and a.final.state.s in (1, 2, 3):
                    st = a.final.state
                    t = float(rng.uniform(0, 2))
                    ref = evolve_ball_motion(st.s, st.rvw, P.R, P.m, P.u_s, P.u_sp, P.u_r, P.g, t)
                    new = evolve.evolve(st.s, st.rvw, P.R, P.u_s, P.u_sp, P.u_r, P.g, t)
                    assert new[1] == ref[1] and new[0].tobytes() == ref[0].tobytes()
                    n += 1
    assert n > 300
