"""Each compiled resolver of ``pool_marl.engine`` against pooltool 0.6.0's own, bit for
bit, on the agents' states of real shots' events (stock's events: what went in and what
pooltool's resolver made of it) and on perturbed copies of them resolved by pooltool's
resolver in the same run."""

from __future__ import annotations

import numpy as np
import pytest

import pooltool as pt
from pooltool.events import EventType
from pooltool.evolution.event_based.simulate import DEFAULT_ENGINE
from pooltool.objects.ball.datatypes import BallState

from benchmarks.shot_sets import breaks, clusters, jaws, layouts
from pool_marl.engine import ball_ball, pocket, strike, transition
from pool_marl.physics import build_system

RESOLVER = DEFAULT_ENGINE.resolver
FRICTION = RESOLVER.ball_ball.friction
_TRANSITIONS = {EventType.SPINNING_STATIONARY: transition.SPIN_STAT,
                EventType.ROLLING_STATIONARY: transition.ROLL_STAT,
                EventType.ROLLING_SPINNING: transition.ROLL_SPIN,
                EventType.SLIDING_ROLLING: transition.SLIDE_ROLL}


@pytest.fixture(scope="module")
def events():
    """Stock's events of a mixed sample of shots (each with its System)."""
    out = []
    shots = breaks(4, 71) + layouts(30, 72) + clusters(20, 73) + jaws(20, 74, noise=True)
    for state, action, max_events in shots:
        system = build_system(state, action)
        try:
            pt.simulate(system, inplace=True, max_events=max_events)
        except AssertionError:
            continue
        out += [(system, e) for e in system.events]
    return out


def _same(rvw, s, ball) -> bool:
    return rvw.tobytes() == ball.state.rvw.tobytes() and s == ball.state.s


def _ball_ball(b1, b2):
    r1, r2 = b1.state.rvw.copy(), b2.state.rvw.copy()
    code = ball_ball.resolve_ball_ball(r1, b1.state.s, b1.params.R, b1.params.e_b, r2, b2.state.s, b2.params.R,
                                       b2.params.e_b, FRICTION.a, FRICTION.b, FRICTION.c)
    return code, r1, r2


@pytest.mark.stock_bits
def test_ball_ball_as_pooltool(events):
    rng = np.random.default_rng(1)
    n = 0
    for _, e in events:
        if e.event_type != EventType.BALL_BALL:
            continue
        i1, i2 = (a.initial for a in e.agents)
        code, r1, r2 = _ball_ball(i1, i2)
        assert code == ball_ball.OK
        assert _same(r1, pt.constants.sliding, e.agents[0].final) and _same(r2, pt.constants.sliding, e.agents[1].final)
        for _ in range(5):  # the same contact, other speeds and spins: pooltool's resolver decides
            b1, b2 = i1.copy(), i2.copy()
            b1.state.rvw[1:, :2] *= rng.uniform(0.2, 3, (2, 2))
            b2.state.rvw[1:, :2] *= rng.uniform(0.2, 3, (2, 2))
            code, r1, r2 = _ball_ball(b1, b2)
            RESOLVER.ball_ball.resolve(b1, b2, inplace=True)
            if code == ball_ball.OK:
                assert _same(r1, b1.state.s, b1) and _same(r2, b2.state.s, b2)
                n += 1
    assert n > 500


@pytest.mark.stock_bits
def test_rotation_as_pooltools_blas_rotation():
    """``ball_ball.rotate`` (scalars) against ``ptmath.coordinate_rotation`` (numba's
    ``np.dot``, i.e. BLAS), bit for bit, on random vectors and angles with signed zeros,
    tiny, huge and special values mixed in."""
    from pooltool.ptmath.utils import coordinate_rotation

    rng = np.random.default_rng(5)
    special = [0.0, -0.0, 1e-300, -1e-300, 1e300, 1.0, np.pi]
    for k in range(20_000):
        v = rng.normal(size=3) * 10.0 ** rng.integers(-8, 4, size=3)
        if k % 5 == 0:
            v[rng.integers(3)] = special[rng.integers(len(special))]
        phi = float(rng.uniform(-7, 7)) if k % 9 else float(rng.choice([0.0, -0.0, np.pi, -np.pi / 2]))
        assert np.array(ball_ball.rotate(v, phi)).tobytes() == coordinate_rotation(v.copy(), phi).tobytes(), (v, phi)


@pytest.mark.stock_bits
def test_frictional_inelastic_as_pooltools():
    """The ported ``_resolve_ball_ball`` against pooltool's, bit for bit, on random
    touching pairs (any speeds and spins, sliding and no-slip outcomes)."""
    from pooltool.physics.resolve.ball_ball.frictional_inelastic import _resolve_ball_ball

    rng = np.random.default_rng(6)
    R = 0.028575
    for k in range(3_000):
        rvw1, rvw2 = np.zeros((3, 3)), np.zeros((3, 3))
        ang = rng.uniform(0, 2 * np.pi)
        rvw1[0] = (0.5, 1.0, R)
        rvw2[0] = rvw1[0] + (2 * R + 1e-9) * np.array([np.cos(ang), np.sin(ang), 0.0])
        rvw1[1:, :] = rng.normal(size=(2, 3)) * rng.choice([0.0, 0.01, 1.0, 5.0], size=(2, 3))
        rvw2[1:, :] = rng.normal(size=(2, 3)) * rng.choice([0.0, 0.01, 1.0], size=(2, 3))
        u_b, e_b = float(rng.uniform(0.0, 0.2)), float(rng.uniform(0.8, 1.0))
        ours = rvw1.copy(), rvw2.copy()
        ball_ball.frictional_inelastic(*ours, R, u_b, e_b)
        stock = _resolve_ball_ball(rvw1.copy(), rvw2.copy(), R, u_b, e_b)
        assert ours[0].tobytes() == stock[0].tobytes() and ours[1].tobytes() == stock[1].tobytes(), k


def test_make_kiss_refuses_what_pooltool_cannot_solve():
    """Balls apart and moving apart, no real root kept: pooltool raises, ours says so."""
    b1 = pt.Ball.create("1", xy=(0.5, 0.5))
    b2 = pt.Ball.create("2", xy=(0.5 + 0.2, 0.5))
    b1.state.rvw[1] = (0.0, 1.0, 0.0)
    b2.state.rvw[1] = (0.0, 1.0, 0.0)
    b1.state.s = b2.state.s = pt.constants.sliding
    with pytest.raises(ValueError):
        RESOLVER.ball_ball.make_kiss(b1.copy(), b2.copy())
    assert not ball_ball.make_kiss(b1.state.rvw.copy(), 2, b2.state.rvw.copy(), 2, b1.params.R)


@pytest.mark.stock_bits
def test_balls_moving_on_together_as_pooltool():
    """Frozen balls driven along their line (Newton's cradle): pooltool's momentum
    transfer, on random speeds around its thresholds."""
    rng = np.random.default_rng(3)
    moved = 0
    for _ in range(3000):
        b1 = pt.Ball.create("1", xy=(0.5, 0.5))
        ang = rng.uniform(0, 2 * np.pi)
        b2 = pt.Ball.create("2", xy=(0.5 + 2 * b1.params.R * np.cos(ang), 0.5 + 2 * b1.params.R * np.sin(ang)))
        base = rng.uniform(0.01, 2) * np.array([np.cos(ang), np.sin(ang), 0.0])
        b1.state.rvw[1] = base + rng.normal(0, 0.01, 3) * [1, 1, 0]
        b2.state.rvw[1] = base + rng.normal(0, 0.01, 3) * [1, 1, 0]
        r1, r2 = b1.state.rvw.copy(), b2.state.rvw.copy()
        assert ball_ball.touch_on(r1, r2)
        before = b1.state.rvw[1].copy()
        RESOLVER.ball_ball.resolve_continually_touching(b1, b2)
        moved += not np.array_equal(before, b1.state.rvw[1])
        assert r1.tobytes() == b1.state.rvw.tobytes() and r2.tobytes() == b2.state.rvw.tobytes()
    assert 300 < moved < 2700


def test_transitions_as_pooltool(events):
    n = 0
    for _, e in events:
        if not e.event_type.is_transition():
            continue
        before, after = e.agents[0].initial, e.agents[0].final
        rvw = before.state.rvw.copy()
        assert transition.resolve_transition(rvw, before.state.s, _TRANSITIONS[e.event_type]) == after.state.s
        assert _same(rvw, after.state.s, after)
        n += 1
    assert n > 500
    rvw = np.zeros((3, 3))
    rvw[1, 0] = 1e-9  # not nearly at rest: pooltool asserts, ours refuses
    assert transition.resolve_transition(rvw, pt.constants.rolling, transition.ROLL_STAT) == -1
    assert transition.resolve_transition(rvw, pt.constants.sliding, transition.ROLL_STAT) == -1


def test_pocket_as_pooltool(events):
    n = 0
    for system, e in events:
        if e.event_type != EventType.BALL_POCKET:
            continue
        before, after = e.agents[0].initial, e.agents[0].final
        p = system.table.pockets[e.ids[1]]
        rvw = before.state.rvw.copy()
        assert pocket.resolve_pocket(rvw, p.a, p.b, p.depth) == after.state.s
        assert _same(rvw, after.state.s, after)
        n += 1
    assert n > 10


@pytest.mark.stock_bits
def test_strike_as_pooltool(events):
    rng = np.random.default_rng(2)
    cues = [s.cue for s, e in events if e.event_type == EventType.STICK_BALL]
    for _ in range(2000):  # and random strikes over the whole action range
        c = pt.Cue(cue_ball_id="cue")
        a, b = rng.uniform(-0.6, 0.6, 2)
        c.set_state(V0=rng.uniform(0.01, 10), phi=rng.uniform(0, 360), theta=rng.uniform(0, 90), a=a, b=b)
        cues.append(c)
    ip = RESOLVER.stick_ball
    for cue in cues:
        ball = pt.Ball.create("cue", xy=tuple(rng.uniform(0.1, 0.9, 2)))
        rvw = ball.state.rvw.copy()
        strike.strike(rvw, ball.params.m, ball.params.R, cue.specs.M, cue.specs.end_mass, cue.V0, cue.phi,
                      cue.theta, cue.a, cue.b, ip.english_throttle, ip.squirt_throttle)
        ip.resolve(cue, ball, inplace=True)
        assert _same(rvw, ball.state.s, ball), (cue.V0, cue.phi, cue.theta, cue.a, cue.b)
