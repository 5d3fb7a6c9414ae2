"""The bookkeeping speed-up changes no event: hundreds of shots, stock vs patched."""

from __future__ import annotations

import numpy as np
import pytest

import pooltool as pt
from pool_marl import Action, eight_ball_v0, rack
from pool_marl import pooltool_speedups as speed
from pool_marl.physics import build_system


def _events(state, action, patched: bool):
    (speed.install if patched else speed.uninstall)()
    try:
        system = pt.simulate(build_system(state, action), inplace=True, max_events=5000)
    finally:
        speed.install()
    events = [(e.event_type, e.ids, e.time) + tuple(a.final.state.rvw.tobytes() for a in e.agents
              if hasattr(getattr(a, "final", None), "state")) for e in system.events]
    balls = {b: (ball.state.rvw.tobytes(), ball.state.s) for b, ball in system.balls.items()}
    return events, balls


def _game_shots(n_games: int, seed: int):
    """(state, played action) of every shot of random games: real game positions."""
    env = eight_ball_v0.env()
    out = []
    for g in range(n_games):
        env.reset(seed=seed + g)
        rng = np.random.default_rng(seed + g)
        space = env.action_space("player_0")
        for agent in env.agent_iter():
            _, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            before = env.unwrapped.table_state
            env.step(rng.uniform(space.low, space.high))
            out.append((before, env.unwrapped.last_outcome.shot.action))
    return out


def _breaks(n: int, seed: int):
    rng = np.random.default_rng(seed)
    return [(rack(rng), Action(float(rng.uniform(3, 8)), float(90 + rng.uniform(-6, 6)), 0.0,
                               float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3)))) for _ in range(n)]


def _check(shots):
    n_events = 0
    for state, action in shots:
        stock, patched = _events(state, action, False), _events(state, action, True)
        assert stock == patched
        n_events += len(stock[0])
    return n_events


def test_installed_by_default():
    assert speed.installed()


def test_bit_identical_events_over_hundreds_of_shots():
    shots = _game_shots(6, seed=40) + _breaks(12, seed=1)
    assert len(shots) >= 250
    assert _check(shots) > 5000


@pytest.mark.slow
def test_bit_identical_events_many_breaks():
    assert _check(_breaks(200, seed=2)) > 50000
