"""The compiled event loop against stock pooltool, event by event and bit for bit.

Every shot is simulated twice from the same fresh ``System``: by stock
``pooltool.simulate`` (0.6.0) and by :func:`fast_simulate.simulate`.
The whole simulated system must match: every event (type, agent ids, time and its type,
each agent's state before and after), every ball's history (positions, velocities,
spins as bytes, motion states, times), which history entries are the same object, the
final states, the pockets' contents and the clock; with ``history=False`` (what a shot
not drawn runs) the same minus the histories, which stay empty. The shots cover full-rack breaks,
random layouts, clusters of touching balls, balls on pocket jaws, tables of random
games, noise on and off and event-capped shots; the default run takes a sample, ``-m
slow`` all of them (over 2,000).
"""

from __future__ import annotations

import numpy as np
import pytest

import pooltool as pt
from pooltool.objects.ball.datatypes import Ball
from pooltool.objects.table.components import Pocket
from pool_marl import Action, TableState, fast_simulate, rack
from pool_marl.physics import build_system

from benchmarks.shot_sets import breaks, capped, clusters, game_tables, jaws, layouts

def _agent_state(o):
    if isinstance(o, Ball):
        return ("ball", o.id, o.state.rvw.tobytes(), o.state.s, o.state.t, type(o.state.t))
    if isinstance(o, Pocket):
        return ("pocket", o.id, tuple(sorted(o.contains)))
    return None if o is None else (type(o).__name__, getattr(o, "id", None))


def signature(system: pt.System, history: bool = True):
    """Everything a simulation writes into a System, in comparable form (without the
    balls' histories unless ``history``: what ``history=False`` keeps)."""
    events = [(e.event_type, e.ids, e.time, type(e.time),
               tuple((a.agent_type, a.id, _agent_state(a.initial), _agent_state(a.final)) for a in e.agents))
              for e in system.events]
    balls = {}
    for bid, b in system.balls.items():
        final = (b.state.rvw.tobytes(), b.state.s, b.state.t)
        h = b.history.states
        balls[bid] = (([(x.rvw.tobytes(), x.s, x.t) for x in h], final, b.state is h[-1],
                       len(h) > 1 and h[-1] is h[-2], len(b.history_cts)) if history else final)
    pockets = {k: tuple(sorted(p.contains)) for k, p in system.table.pockets.items()}
    return events, balls, pockets, system.t, type(system.t)


def run(state: TableState, action: Action, max_events: int, fast: bool, history: bool = True) -> pt.System:
    system = build_system(state, action)
    if fast:
        return fast_simulate.simulate(system, inplace=True, max_events=max_events, history=history)
    return pt.simulate(system, inplace=True, max_events=max_events)


def outcome(state: TableState, action: Action, max_events: int, fast: bool, history: bool = True):
    """The signature of the simulated system (with or without the histories), or the
    exception pooltool raised."""
    try:
        system = run(state, action, max_events, fast, history)
    except Exception as e:  # noqa: BLE001  (pooltool's own assertions fail on some shots)
        return ("raised", type(e).__name__, str(e))
    if not history:  # the compiled loop leaves every history empty
        assert not any(len(b.history) or len(b.history_cts) for b in system.balls.values())
    return signature(system, history)


def first_difference(stock, fast) -> str:
    for i, (x, y) in enumerate(zip(stock[0], fast[0])):
        if x != y:
            return f"event {i}: stock {x[:4]} / fast {y[:4]}"
    if len(stock[0]) != len(fast[0]):
        return f"{len(stock[0])} events stock, {len(fast[0])} fast"
    return "events equal; histories, final states, pockets or clock differ"


# ---- shot sets: (state, action, max_events) -------------------------------------------


def check(shots) -> int:
    """Assert every shot bit-identical (or raising the same error); return the number
    of events compared."""
    before = dict(fast_simulate.STATS)
    n_events = raised = 0
    for k, (state, action, max_events) in enumerate(shots):
        stock = outcome(state, action, max_events, fast=False)
        fast = outcome(state, action, max_events, fast=True)
        where = f"shot {k} ({action}, max_events={max_events})"
        if stock[0] == "raised":
            assert fast == stock, where
            raised += 1
            continue
        assert stock == fast, f"{where}: {first_difference(stock, fast)}"
        events, balls, *rest = stock  # stock's signature with the final states only
        stock_final = (events, {bid: b[1] for bid, b in balls.items()}, *rest)
        assert outcome(state, action, max_events, fast=True, history=False) == stock_final, where
        n_events += len(stock[0])
    # the comparison is only worth something if the compiled loop ran (not its fallback);
    # a shot where pooltool raises is handed to stock so that it raises the same
    assert fast_simulate.STATS["fast"] - before["fast"] == 2 * (len(shots) - raised), fast_simulate.STATS["last_reason"]
    return n_events


def test_breaks_and_capped_breaks():
    assert check(breaks(6, 11) + breaks(4, 12, noise=True) + capped(8, 13)) > 1500


def test_layouts_clusters_jaws():
    shots = layouts(25, 21) + layouts(10, 22, noise=True) + clusters(25, 23) + jaws(25, 24, noise=True)
    assert check(shots) > 1500


def test_game_tables():
    assert check(game_tables(1, 31)) > 300


def test_stock_handles_what_the_loop_does_not_reproduce():
    """A ball moving at the start is stock's path: same System, counted as stock."""
    state, action, _ = breaks(1, 41)[0]
    system = build_system(state, action)
    system.balls["1"].state.rvw[1] = (0.3, 0.1, 0.0)
    system.balls["1"].state.s = pt.constants.sliding
    n_stock = fast_simulate.STATS["stock"]
    fast = fast_simulate.simulate(system.copy(), max_events=500)
    assert fast_simulate.STATS["stock"] == n_stock + 1
    assert signature(fast) == signature(pt.simulate(system.copy(), max_events=500))


def test_handing_over_midway_gives_stock_results(monkeypatch):
    """A tie across kinds (or an anomaly) found late in a shot, after balls were pocketed,
    hands the shot to stock: the partly simulated System is restored first."""
    state, action, _ = next((s, a, m) for s, a, m in breaks(20, 51)
                            if any(p.contains for p in run(s, a, 5000, fast=False).table.pockets.values()))
    calls = {"n": 0}
    real = fast_simulate.advance

    def tie_at_the_end(*args):
        calls["n"] += 1
        out = real(*args)
        return (fast_simulate.TIE, *out[1:]) if out[0] == fast_simulate.DONE else out

    monkeypatch.setattr(fast_simulate, "advance", tie_at_the_end)
    n_stock = fast_simulate.STATS["stock"]
    fast = signature(run(state, action, 5000, fast=True))
    assert fast_simulate.STATS["stock"] == n_stock + 1 and calls["n"] > 50
    assert fast == signature(run(state, action, 5000, fast=False))


def test_a_shot_pooltool_fails_fails_the_same():
    """pooltool's cushion model asserts on this jaw shot; ours hands it to stock, so the
    same AssertionError comes out (physics.simulate reports it as the shot's error)."""
    state, action, max_events = jaws(100, 109, noise=True)[51]
    stock = outcome(state, action, max_events, fast=False)
    assert stock[:2] == ("raised", "AssertionError")
    n_stock = fast_simulate.STATS["stock"]
    assert outcome(state, action, max_events, fast=True) == stock
    assert fast_simulate.STATS["stock"] == n_stock + 1


def test_zero_speed_strike_and_no_copy():
    state = rack(np.random.default_rng(5))
    system = build_system(state, Action(0.5, 90.0))
    system.cue.set_state(V0=0.0)
    out = fast_simulate.simulate(system)
    assert out is not system and not system.events
    assert signature(out) == signature(pt.simulate(system))
    bare = fast_simulate.simulate(system, history=False)
    assert signature(bare, history=False) == signature(pt.simulate(system), history=False)
    assert type(bare.balls["cue"].state.t) is float


@pytest.mark.slow
def test_bit_identical_over_two_thousand_shots():
    shots = (breaks(300, 101) + breaks(200, 102, noise=True) + capped(150, 103)
             + layouts(400, 104) + layouts(200, 105, noise=True) + clusters(250, 106) + clusters(100, 107, noise=True)
             + jaws(200, 108) + jaws(100, 109, noise=True) + game_tables(6, 110))
    assert len(shots) >= 2000
    assert check(shots) > 150_000
