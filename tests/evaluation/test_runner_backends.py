"""Every backend gives the records of a serial run with the same seed."""

from __future__ import annotations

import importlib.util

import pytest
from arena_helpers import SMALL, strip_times

import evaluation
from evaluation import GameSettings, Runner
from pool_marl.config import GameConfig


def test_process_pool_equals_serial():
    kw = dict(games=8, seed=99, settings=GameSettings(GameConfig(layout=SMALL)))
    serial = evaluation.play_match("random", "random", runner=Runner(backend="serial"), **kw)
    parallel = evaluation.play_match("random", "random", runner=Runner(workers=2), **kw)
    assert strip_times(parallel.records) == strip_times(serial.records)
    assert serial.records[0].noise is True


def test_process_pool_equals_serial_on_full_racks():
    kw = dict(games=4, seed=3)
    serial = evaluation.play_match("random", "random", runner=Runner(backend="serial"), **kw)
    parallel = evaluation.play_match("random", "random", runner=Runner(workers=2), **kw)
    assert strip_times(parallel.records) == strip_times(serial.records)
    assert len(serial.records[0].initial) == 16


@pytest.mark.parametrize("workers", [1, 2])
def test_each_worker_has_its_share_of_the_cores_for_its_threads(workers):
    """Two workers on two cores play on a thread each, not four threads on two cores."""
    from pool_marl import cores

    kw = dict(games=4, seed=1, settings=GameSettings(GameConfig(layout=SMALL)))
    match = evaluation.play_match("arena_helpers:SaysItsThreads", "random", runner=Runner(workers=workers), **kw)
    reasons = {r.forfeit.reason.split(" at ")[0] for r in match.records}
    assert reasons == {f"RuntimeError: threads={cores.share(workers)}"}, reasons


def test_ray_equals_serial_and_enforces_the_timeout():
    if importlib.util.find_spec("ray") is None:  # not importorskip: the backend imports it (import_ray)
        pytest.skip("no ray extra")
    kw = dict(games=4, seed=99, settings=GameSettings(GameConfig(layout=SMALL), decision_timeout=0.5))
    players = ("arena_helpers:Sleeper", "random")
    serial = evaluation.play_match(*players, runner=Runner(backend="serial"), **kw)
    distributed = evaluation.play_match(*players, runner=Runner(workers=2, backend="ray"), **kw)
    assert strip_times(distributed.records) == strip_times(serial.records)
    assert any(r.forfeit and r.forfeit.kind == "timeout" for r in distributed.records)


def test_a_kept_worker_plays_game_after_game_and_is_replaced_when_it_dies():
    """What a Ray task plays on: one guarded worker per process, started by its first game."""
    from evaluation import runner
    from evaluation.config import MatchConfig, PlayerSpec

    tasks = list(MatchConfig(players=(PlayerSpec("random"), PlayerSpec("random")), games=4, seed=3,
                             settings=GameSettings(GameConfig(layout=SMALL))).tasks("m"))
    crash = MatchConfig(players=(PlayerSpec("arena_helpers:OsExit"), PlayerSpec("random")), games=4, seed=3,
                        settings=GameSettings(GameConfig(layout=SMALL)))
    try:
        first, second = runner.kept_game(tasks[0]), runner.kept_game(tasks[1])
        assert first.meta["timing"]["pid"] == second.meta["timing"]["pid"]  # one worker, started once
        assert strip_times([first, second]) == strip_times([runner.run_task(t) for t in tasks[:2]])
        lost = runner.kept_game(next(crash.tasks("c")))  # its player ends the worker
        assert lost.forfeit.kind == "crash" and lost.forfeit.seat == "player_0"
        third = runner.kept_game(tasks[2])
        assert third.meta["timing"]["pid"] != first.meta["timing"]["pid"] and not third.forfeit  # a new worker
    finally:
        runner._drop_kept()
    assert runner._KEPT == []


def test_a_kept_worker_whose_parent_is_gone_leaves_no_files():
    """A Ray process ends without its exit handlers: its kept worker sees the pipe close,
    removes its stall file and folder, and ends."""
    from evaluation import runner
    from evaluation.config import MatchConfig, PlayerSpec

    task = next(MatchConfig(players=(PlayerSpec("random"), PlayerSpec("random")), games=4, seed=3,
                            settings=GameSettings(GameConfig(layout=SMALL))).tasks("m"))
    runner.kept_game(task)
    w = runner._KEPT.pop()
    folder = w.stall.parent
    assert w.stall.exists()
    w.conn.close()  # as when its parent dies
    w.proc.join(30)
    assert w.proc.exitcode == 0 and not folder.exists()
