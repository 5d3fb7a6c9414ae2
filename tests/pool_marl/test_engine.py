"""The compiled shot (:mod:`pool_marl.engine`) against stock pooltool, event by event
and bit for bit.

Every shot is simulated twice from the same fresh ``System``: by stock
``pooltool.simulate`` (0.6.0) and by :func:`pool_marl.engine.shot.simulate`. The whole
simulated system must match: every event (type, agent ids, time and its type, each
agent's state before and after), every ball's history (positions, velocities, spins as
bytes, motion states, times), which history entries are the same object, the final
states, the pockets' contents and the clock; with ``history=False`` the same minus the
histories, which stay empty. The shot the judge reads from the compiled loop's event log
must equal the one read from stock's ``System``. The shots cover full-rack breaks,
random layouts, clusters of touching balls, balls on pocket jaws, masse and jump
strikes, tables of random games, noise on and off and event-capped shots; the default
run takes a sample, ``-m slow`` over 5,000 shots. Each set also counts the shots handed
to stock.
"""

from __future__ import annotations

import numpy as np
import pytest

import pooltool as pt
from pooltool.objects.ball.datatypes import Ball
from pooltool.objects.table.components import Pocket
from pool_marl import Action, TableState, physics, rack
from pool_marl.engine import loop
from pool_marl.engine import shot as engine
from pool_marl.physics import build_system, read_events

from benchmarks.shot_sets import breaks, capped, clusters, elevated, game_tables, jaws, layouts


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
        return engine.simulate(system, inplace=True, max_events=max_events, history=history)
    return pt.simulate(system, inplace=True, max_events=max_events)


def outcome(state: TableState, action: Action, max_events: int, fast: bool, history: bool = True, out=None):
    """The signature of the simulated system (with or without the histories), or the
    exception pooltool raised; the system is appended to ``out`` if given."""
    try:
        system = run(state, action, max_events, fast, history)
    except Exception as e:  # noqa: BLE001  (pooltool's own assertions fail on some shots)
        return ("raised", type(e).__name__, str(e))
    if not history:  # the compiled loop leaves every history empty
        assert not any(len(b.history) or len(b.history_cts) for b in system.balls.values())
    if out is not None:
        out.append(system)
    return signature(system, history)


def first_difference(stock, fast) -> str:
    for i, (x, y) in enumerate(zip(stock[0], fast[0])):
        if x != y:
            return f"event {i}: stock {x[:4]} / fast {y[:4]}"
    if len(stock[0]) != len(fast[0]):
        return f"{len(stock[0])} events stock, {len(fast[0])} fast"
    return "events equal; histories, final states, pockets or clock differ"


def same_log(x, y) -> bool:
    """Whether two event logs hold the same bytes (events, final states, balls, counts)."""
    k = y.n_events
    return (x.n_events == k and x.LI[:k].tobytes() == y.LI[:k].tobytes() and x.LF[:k].tobytes() == y.LF[:k].tobytes()
            and x.rvw.tobytes() == y.rvw.tobytes() and x.s.tobytes() == y.s.tobytes() and x.ids == y.ids
            and x.capped == y.capped and x.kernel_calls == y.kernel_calls)


def check(shots, max_stock: int = 0) -> int:
    """Assert every shot bit-identical (or raising the same error), and the judge's
    reading of the event log equal to its reading of stock's System; return the number
    of events compared. At most ``max_stock`` shots (besides those where pooltool
    raises) may be handed to stock."""
    before = dict(engine.STATS)
    n_events = raised = 0
    for k, (state, action, max_events) in enumerate(shots):
        systems: list = []
        stock = outcome(state, action, max_events, fast=False, out=systems)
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
        log = physics.compiled_logs([state], [action], max_events)[0]
        if not isinstance(log, str):  # what the judge reads off the compiled loop's notes is what it reads off stock's System
            assert read_events(state, action, log, max_events) == read_events(state, action, systems[0], max_events), \
                where
            assert same_log(log, engine.run_log(build_system(state, action), None, max_events)), where
        n_events += len(stock[0])
    # the comparison is only worth something if the compiled loop ran (not its fallback);
    # a shot where pooltool raises is handed to stock so that it raises the same
    handed = engine.STATS["stock"] - before["stock"]
    assert handed <= raised + 3 * max_stock, engine.STATS["reasons"]
    return n_events


@pytest.mark.stock_bits
def test_breaks_and_capped_breaks():
    assert check(breaks(2, 11) + breaks(1, 12, noise=True) + capped(6, 13)) > 500


@pytest.mark.stock_bits
def test_layouts_clusters_jaws_strikes():
    shots = (layouts(10, 21) + layouts(5, 22, noise=True) + clusters(10, 23) + jaws(12, 24, noise=True)
             + elevated(8, 25, noise=True))
    assert check(shots) > 400


def test_stock_handles_what_the_loop_does_not_reproduce():
    """A ball moving at the start is stock's path: same System, counted as stock."""
    state, action, _ = breaks(1, 41)[0]
    system = build_system(state, action)
    system.balls["1"].state.rvw[1] = (0.3, 0.1, 0.0)
    system.balls["1"].state.s = pt.constants.sliding
    n_stock = engine.STATS["stock"]
    fast = engine.simulate(system.copy(), max_events=500)
    assert engine.STATS["stock"] == n_stock + 1
    assert signature(fast) == signature(pt.simulate(system.copy(), max_events=500))


def test_a_model_other_than_the_defaults_is_stocks():
    from pooltool.physics.engine import PhysicsEngine
    from pooltool.physics.resolve.ball_ball.frictionless_elastic import FrictionlessElastic

    state, action, _ = layouts(1, 42)[0]
    custom = PhysicsEngine()
    custom.resolver.ball_ball = FrictionlessElastic()
    n_stock = engine.STATS["stock"]
    fast = engine.simulate(build_system(state, action), custom)
    assert engine.STATS["stock"] == n_stock + 1
    assert signature(fast) == signature(pt.simulate(build_system(state, action), custom))


def test_handing_over_midway_gives_stock_results(monkeypatch):
    """A tie across kinds (or an anomaly) found late in a shot, after balls were pocketed,
    hands the shot to stock, from the untouched input."""
    state, action, _ = next((s, a, m) for s, a, m in breaks(20, 51)
                            if any(p.contains for p in run(s, a, 5000, fast=False).table.pockets.values()))
    real = loop.run

    def tie_at_the_end(*args):
        out = real(*args)
        return loop.TIED if out == loop.FINISHED else out

    monkeypatch.setattr(loop, "run", tie_at_the_end)
    n_stock = engine.STATS["stock"]
    fast = signature(run(state, action, 5000, fast=True))
    assert engine.STATS["stock"] == n_stock + 1
    assert engine.STATS["last_reason"] == "tie between kinds of event"
    assert fast == signature(run(state, action, 5000, fast=False))


@pytest.mark.stock_bits
def test_a_shot_pooltool_fails_fails_the_same():
    """pooltool's cushion model asserts on this jaw shot; ours hands it to stock, so the
    same AssertionError comes out (physics.simulate reports it as the shot's error)."""
    state, action, max_events = jaws(100, 109, noise=True)[51]
    stock = outcome(state, action, max_events, fast=False)
    assert stock[:2] == ("raised", "AssertionError")
    n_stock = engine.STATS["stock"]
    assert outcome(state, action, max_events, fast=True) == stock
    assert engine.STATS["stock"] == n_stock + 1
    shot = physics.simulate(state, action, max_events=max_events)
    assert shot.error.startswith("AssertionError") and shot == physics.simulate(state, action, engine="stock",
                                                                                max_events=max_events)


def test_zero_speed_strike_and_no_copy():
    state = rack(np.random.default_rng(5))
    system = build_system(state, Action(0.5, 90.0))
    system.cue.set_state(V0=0.0)
    out = engine.simulate(system)
    assert out is not system and not system.events
    assert signature(out) == signature(pt.simulate(system))
    bare = engine.simulate(system, history=False)
    assert signature(bare, history=False) == signature(pt.simulate(system), history=False)
    assert type(bare.balls["cue"].state.t) is float


@pytest.mark.stock_bits
def test_the_engine_is_a_setting():
    """physics.simulate takes the engine: both give the same shot; a wrong name is a
    clear error."""
    state, action, _ = layouts(1, 43)[0]
    assert physics.simulate(state, action, engine="stock") == physics.simulate(state, action, engine="compiled")
    with pytest.raises(ValueError, match="engine must be one of compiled, stock"):
        physics.simulate(state, action, engine="fast")


@pytest.mark.stock_bits
def test_a_growing_log_resumes_the_loop():
    """A shot longer than the first log (64 rows) grows it and resumes: the same shot."""
    state, action, _ = breaks(1, 44)[0]
    log = engine.run_log(build_system(state, action), None, 0, history=True)
    assert log.n_events > 64
    assert signature(run(state, action, 0, fast=True)) == signature(run(state, action, 0, fast=False))


@pytest.mark.stock_bits
@pytest.mark.slow
def test_bit_identical_over_five_thousand_shots():
    shots = (breaks(400, 101) + breaks(300, 102, noise=True) + capped(200, 103)
             + layouts(900, 104) + layouts(500, 105, noise=True) + layouts(700, 111, n_balls=3)
             + clusters(400, 106) + clusters(200, 107, noise=True)
             + jaws(300, 108) + jaws(200, 109, noise=True)
             + elevated(300, 112) + elevated(200, 113, noise=True) + game_tables(10, 110))
    assert len(shots) >= 5000
    assert check(shots, max_stock=5) > 250_000


def test_shots_on_threads_are_the_shots_alone():
    """The compiled loop holds no GIL and no shared state: shots run on two threads at
    once give the logs they give one at a time (what a batch call builds on)."""
    from concurrent.futures import ThreadPoolExecutor

    from pool_marl.engine.loop import run as compiled_run

    assert compiled_run.targetoptions.get("nogil")
    shots = breaks(2, 45) + layouts(6, 46, noise=True)

    def logged(shot):
        state, action, max_events = shot
        log = engine.run_log(build_system(state, action), None, max_events)
        return log.LI[:log.n_events].tobytes() + log.LF[:log.n_events].tobytes() + log.rvw.tobytes()

    alone = [logged(s) for s in shots]
    with ThreadPoolExecutor(2) as pool:
        assert list(pool.map(logged, shots)) == alone


def test_logs_straight_from_tables_equal_the_systems_logs():
    """``physics.compiled_logs`` (the arrays from the TableStates, many shots in one
    call, one log that grows as they fill it) gives each shot the log ``run_log`` gives
    for its System, and notes what the judge reads off that System; a table without
    its cue ball is refused with a reason."""
    shots = breaks(2, 31) + layouts(6, 32, n_balls=3) + layouts(4, 33)
    for max_events in (0, 7, 5000):
        one_call = physics.compiled_logs([s for s, _, _ in shots], [a for _, a, _ in shots], max_events)
        for (state, action, _), log in zip(shots, one_call):
            via_system = engine.run_log(build_system(state, action), None, max_events)
            assert same_log(log, via_system) and same_log(physics.compiled_logs([state], [action], max_events)[0],
                                                          via_system)
            # the judge's reading of the loop's notes is its reading of the System the log writes
            assert read_events(state, action, log, max_events) == read_events(
                state, action, engine.simulate(build_system(state, action), max_events=max_events), max_events)
    with_cue = TableState.from_layout({"cue": (0.4, 0.4), "1": (0.5, 0.5), "2": (0.6, 1.0)})
    no_cue = with_cue.replace(pocketed=np.array([True] + [False] * 15) | with_cue.pocketed)
    assert physics.compiled_logs([no_cue], [Action(2.0, 90.0)], 10) == ["no cue ball"]


def test_the_shot_path_builds_no_system(monkeypatch):
    state, action, _ = layouts(1, 34, n_balls=3)[0]
    expected = physics.simulate(state, action)

    def no_system(*a, **kw):
        raise AssertionError("a System was built")

    monkeypatch.setattr(physics, "build_system", no_system)
    assert physics.simulate(state, action) == expected
