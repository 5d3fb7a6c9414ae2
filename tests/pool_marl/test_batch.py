"""The batch call: many shots on threads, the same outcomes (and the same noise draws)
as one ``simulate_and_judge`` each."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import pool_marl.batch as batch
import pool_marl.engine.shot as compiled
from pool_marl import eight_ball_v0, get_ruleset, simulate_and_judge
from benchmarks.shot_sets import sampled_games
from pool_marl.batch import simulate_batch


def game_tables(rules: str, n_games: int, seed: int):
    """Tables of random games under ``rules`` and an action of each ruleset's space."""
    return sampled_games(rules, n_games, seed, per_game=6)


def serial(shots, rng, noise, rules=None):
    return [simulate_and_judge(s, a, rules=rules, rng=rng, noise=noise) for s, a in shots]


@pytest.mark.parametrize("rules", ["classroom", "standard"])
def test_batch_equals_the_serial_loop_on_any_thread_count(rules):
    shots = game_tables(rules, 2, seed=3)
    states, actions = [s for s, _ in shots], [a for _, a in shots]
    rng = np.random.default_rng(11)
    reference = serial(shots, rng, True)
    for threads in (1, 2, 3):
        r = np.random.default_rng(11)
        assert simulate_batch(states, actions, rng=r, noise=True, threads=threads) == reference
        assert r.bit_generator.state == rng.bit_generator.state  # the same draws, in the same order
    assert simulate_batch(states, actions, threads=2) == serial(shots, None, None)  # noise off


def test_one_generator_a_shot_and_one_state_for_all():
    state, action = game_tables("classroom", 1, seed=5)[0]
    actions = [np.array([v, phi, 0.0, 0.0, 0.0]) for v in (1.0, 3.0) for phi in (0.0, 90.0, 200.0)]
    seeds = range(len(actions))
    noise = [True, None] * 3
    reference = [simulate_and_judge(state, a, rng=np.random.default_rng(k), noise=z)
                 for a, k, z in zip(actions, seeds, noise)]
    got = simulate_batch(state, actions, rng=[np.random.default_rng(k) for k in seeds], noise=noise, threads=2)
    assert got == reference
    with pytest.raises(ValueError, match="rng: 2 given for 6 shots"):
        simulate_batch(state, actions, rng=[None, None], threads=2)


def test_a_refused_input_raises_before_any_shot():
    state, _ = game_tables("classroom", 1, seed=5)[0]
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="noise is on but no rng"):
        simulate_batch(state, [[2.0, 0.0, 0, 0, 0]] * 3, noise=True, threads=2)
    with pytest.raises(ValueError, match="threads: expected a whole number >= 1"):
        simulate_batch(state, [[2.0, 0.0, 0, 0, 0]] * 3, rng=rng, threads=0)
    assert batch.default_threads() >= 1


@pytest.mark.stock_bits
def test_shots_the_compiled_loop_hands_back_run_on_stock_in_the_callers_thread(monkeypatch):
    shots = game_tables("classroom", 1, seed=8)
    states, actions = [s for s, _ in shots], [a for _, a in shots]
    reference = serial(shots, np.random.default_rng(2), True)
    run_tables, stock = compiled.run_tables, compiled._stock.simulate
    stock_threads = []

    def some_fall_back(tables, XY, ON, C, *a, **kw):  # a fallback for the shots aimed at an even degree
        logs = run_tables(tables, XY, ON, C, *a, **kw)
        return ["tie between kinds of event" if int(C[b, 1]) % 2 == 0 else log for b, log in enumerate(logs)]

    def stock_here(*a, **kw):
        stock_threads.append(threading.current_thread())
        return stock(*a, **kw)

    monkeypatch.setattr(compiled, "run_tables", some_fall_back)
    monkeypatch.setattr(compiled._stock, "simulate", stock_here)
    before = dict(compiled.STATS["reasons"])
    got = simulate_batch(states, actions, rng=np.random.default_rng(2), noise=True, threads=2)
    assert got == reference
    assert stock_threads and set(stock_threads) == {threading.main_thread()}
    assert len(stock_threads) < len(states)  # and the others compiled
    assert compiled.STATS["reasons"]["tie between kinds of event"] > before.get("tie between kinds of event", 0)


@pytest.mark.parametrize("least", [0.0, 1e3])  # chunks as small as the share says, or all in one after the first
def test_an_error_of_a_shot_is_raised_in_shot_order(monkeypatch, least):
    monkeypatch.setattr(batch, "MIN_CHUNK_S", least)
    shots = game_tables("classroom", 1, seed=8)
    states, actions = [s for s, _ in shots], [a for _, a in shots]
    ruleset = get_ruleset("classroom")
    judge = type(ruleset).judge
    seen: list = []

    def failing(self, state, shot):
        seen.append(state)
        for k in (4, 2):
            if state == states[k]:
                raise KeyError(f"bug at {k}")
        return judge(self, state, shot)

    monkeypatch.setattr(type(ruleset), "judge", failing)
    with pytest.raises(KeyError, match="bug at 2"):
        simulate_batch(states, actions, rules=ruleset, threads=2)
    assert len(seen) == len(states)  # every shot ran, on any chunking


@pytest.mark.parametrize("least", [0.0, 1e3])
@pytest.mark.parametrize("bug", [None, 3, 40])
def test_a_refused_shot_in_the_batch_raises_as_the_serial_loop_does(monkeypatch, bug, least):
    """The shots are prepared by the threads as they need them: a refused action (shot
    30) is raised once the shots before it are judged, unless one of those raised first
    (a judge's error at shot 3); a judge's error after it (40) is never met; on any
    chunking."""
    monkeypatch.setattr(batch, "MIN_CHUNK_S", least)
    state, _ = game_tables("classroom", 1, seed=5)[0]
    actions = [[1.0 + 0.05 * k, 7.0 * k, 0.0, 0.0, 0.0] for k in range(64)]
    actions[30] = [1.0, float("nan"), 0.0, 0.0, 0.0]
    ruleset = get_ruleset("classroom")
    judge = type(ruleset).judge
    judged: list = []

    def judging(self, s, shot):
        judged.append(shot.requested.phi)
        if bug is not None and shot.requested.phi == 7.0 * bug:
            raise KeyError(f"bug at {bug}")
        return judge(self, s, shot)

    monkeypatch.setattr(type(ruleset), "judge", judging)
    with pytest.raises(KeyError if bug == 3 else ValueError, match="bug at 3" if bug == 3 else "action.phi is nan"):
        simulate_batch(state, actions, rules=ruleset, threads=2)
    assert {7.0 * k for k in range(30)} <= set(judged) and max(judged) < 7.0 * 30


def test_the_threads_run_at_the_same_time():
    barrier = threading.Barrier(2, timeout=30)
    names: list = []
    batch._run_threads(lambda stop: (barrier.wait(), names.append(threading.current_thread().name)), 2)
    assert len(set(names)) == 2


def test_stock_pooltool_plays_the_batch_serially_with_the_same_outcomes(monkeypatch):
    shots = game_tables("classroom", 1, seed=4)[:3]
    states, actions = [s for s, _ in shots], [a for _, a in shots]
    reference = [simulate_and_judge(s, a, engine="stock") for s, a in shots]
    monkeypatch.setattr(batch, "_run_threads", None)  # no thread pool on the stock engine
    assert simulate_batch(states, actions, threads=2, engine="stock") == reference


def sizes(chunks: batch._Chunks, pace: float | None = None) -> list[int]:
    """The chunk sizes ``chunks`` hands out (the shots played at ``pace`` seconds each)."""
    out = []
    while chunks.next < chunks.n:
        out.append(chunks.size(chunks.next))
        chunks.next += out[-1]
        if pace is not None:
            chunks.timed(out[-1], pace * out[-1])
    return out


@pytest.mark.parametrize("n, threads", [(1, 2), (5, 2), (64, 2), (1000, 3)])
def test_chunks_cover_the_shots_and_shrink_towards_the_end(n, threads):
    for pace in (None, 1e-3):  # no pace known yet, or shots slower than the least chunk
        got = sizes(batch._Chunks(n, threads), pace)
        assert sum(got) == n and all(s >= 1 for s in got)
        assert got == sorted(got, reverse=True) and max(got) <= 16
        assert got[-1] == 1  # the last shot alone: no thread is left with a long chunk at the end


def test_one_thread_plays_few_long_chunks():
    assert sizes(batch._Chunks(200, 1), 1e-3) == [batch.ONE_THREAD_CHUNK] * 3 + [200 - 3 * batch.ONE_THREAD_CHUNK]


def test_short_shots_are_played_in_chunks_of_the_least_time():
    pace = batch.MIN_CHUNK_S / 4.5  # five shots take the least time a chunk should, four less
    got = sizes(batch._Chunks(64, 2), pace)
    assert sum(got) == 64 and got[0] == 8 and min(got[:-1]) == 5 and got[-1] <= 5
