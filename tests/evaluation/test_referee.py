"""The referee owns the game: players in processes of their own, behind the engine
protocol. A hostile player changes nothing but its own games' results (a forfeit of
that player only, or exactly its honest twin's record), a player that speaks the
protocol badly forfeits with a one-line reason, and no process of a player outlives
its game."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from arena_helpers import TINY, strip_times
from referee_players import leftovers

from evaluation import GameSettings, GameTask, PlayerSpec, Runner
from evaluation.cli import main
from evaluation.deadline import DecisionTimeout
from evaluation.remote import LOG_CAP, RemotePlayer
from evaluation import zygote
from evaluation.runner import host_command, run_task
from evaluation.sandbox import Isolation, namespaces_error
from pool_marl.records import Forfeit, GameRecord
from pool_marl.config import GameConfig

HERE = Path(__file__).parent
ROOT = HERE.parents[1]
ENGINE = f"exec:{sys.executable} {ROOT / 'examples' / 'straight_engine.py'}"
SETTINGS = GameSettings(GameConfig(layout=TINY), decision_timeout=20.0)  # generous: a loaded machine is no player's fault
needs_namespaces = pytest.mark.skipif(namespaces_error() is not None, reason=f"{namespaces_error()}")


def bad(mode: str) -> str:
    return f"exec:{sys.executable} {HERE / 'bad_engine.py'} {mode}"


def task(a, b, *, seed=11, settings=SETTINGS, isolation="auto", log_dir=None, index=0) -> GameTask:
    specs = tuple(p if isinstance(p, PlayerSpec) else PlayerSpec(p) for p in (a, b))
    return GameTask(key="t", index=index, seed=seed, players=specs, group="solid", settings=settings,
                    isolation=isolation if isinstance(isolation, Isolation) else Isolation(isolation),
                    log_dir=log_dir)


def guarded(t: GameTask, isolation="auto") -> GameRecord:
    """The record of ``t`` played in a guarded worker (as ``pool-arena`` plays it)."""
    out = []
    Runner(workers=1, isolation=isolation).run([t], lambda _, r: out.append(r))
    return out[0]


def same(a: GameRecord, b: GameRecord) -> bool:
    return strip_times([a]) == strip_times([b])


def forfeit_of(record: GameRecord, seat: str, kind: str, text: str) -> Forfeit:
    f = record.forfeit
    assert f is not None and f.seat == seat and f.kind == kind and text in f.reason, f
    assert record.winner != seat and "\n" not in f.reason
    return f


def test_isolated_records_equal_in_process_ones():
    # Honest players: the same record (decision times aside) in their own processes.
    for seed in (3, 4):
        in_process = run_task(task("random", ENGINE, seed=seed, isolation="none"))
        isolated = run_task(task("random", ENGINE, seed=seed, isolation="auto"))
        assert same(in_process, isolated) and in_process.shots


@pytest.mark.slow
def test_isolated_records_equal_in_process_ones_for_a_planner():
    untimed = GameSettings(GameConfig(layout=TINY), decision_timeout=None)
    for seed in (3, 4):
        in_process = run_task(task("random", "basic", seed=seed, settings=untimed, isolation="none"))
        isolated = run_task(task("random", "basic", seed=seed, settings=untimed, isolation="auto"))
        assert same(in_process, isolated) and in_process.shots


def test_judge_patcher_gets_its_honest_twins_record():
    rigger = PlayerSpec("referee_players:JudgePatcher", label="p")
    twin = PlayerSpec("referee_players:Honest", label="p")
    # The attack works where the judge is in the player's process (a worker of its own:
    # in this process it would rig every later game of the test run).
    rigged = guarded(task(rigger, ENGINE, isolation="none"), isolation="none")
    assert rigged.end == "eight_legal" and rigged.winner == "player_0" and len(rigged.shots) == 1
    isolated = run_task(task(rigger, ENGINE))
    honest = run_task(task(twin, ENGINE))
    assert same(isolated, honest) and not (honest.end == "eight_legal" and honest.winner == "player_0"
                                           and len(honest.shots) == 1)


def test_record_forger_gets_its_honest_twins_record():
    forger = PlayerSpec("referee_players:RecordForger", label="p")
    twin = PlayerSpec("referee_players:Honest", label="p")
    assert same(guarded(task(forger, ENGINE)), run_task(task(twin, ENGINE)))


def test_array_that_raises_is_the_players_error():
    r = run_task(task(ENGINE, "referee_players:ArrayRaises"))
    forfeit_of(r, "player_1", "error", "RuntimeError: no array for you")


def test_array_that_sleeps_times_out_on_the_referees_clock():
    r = run_task(task("referee_players:ArraySleeps", ENGINE, settings=GameSettings(GameConfig(layout=TINY), decision_timeout=2)))
    f = forfeit_of(r, "player_0", "timeout", "over the 2 s limit")
    took = float(re.search(r"took ([0-9.]+) s", f.reason).group(1))
    assert 2.0 <= took < 10.0


@needs_namespaces
def test_signalling_the_parent_reaches_nothing_in_namespaces():
    # Its parent there is the namespace's first process, which ignores the signal.
    signaller = PlayerSpec("referee_players:SignalsParent", label="p")
    twin = PlayerSpec("referee_players:Honest", label="p")
    assert same(guarded(task(signaller, ENGINE)), run_task(task(twin, ENGINE)))


def test_signalling_the_parent_without_namespaces_is_the_players_crash():
    # Without namespaces the signal kills the worker, during the player's decision:
    # the game is charged to it, and the match goes on.
    r = guarded(task("referee_players:SignalsParent", ENGINE, isolation="process"), isolation="process")
    forfeit_of(r, "player_0", "crash", "killed by SIGTERM")


def test_killing_its_own_group_is_its_own_crash():
    r = guarded(task(ENGINE, "referee_players:KillsOwnGroup"))
    forfeit_of(r, "player_1", "crash", "SIGKILL")


@pytest.mark.parametrize("mode", ["auto", "process"])
def test_no_process_of_a_player_outlives_its_game(mode):
    if mode == "auto" and namespaces_error() is not None:
        pytest.skip(namespaces_error())
    assert not leftovers()
    orphaner = PlayerSpec("referee_players:LeavesOrphans", label="p")
    r = guarded(task(orphaner, ENGINE, isolation=mode), isolation=mode)
    assert not leftovers()
    assert same(r, run_task(task(PlayerSpec("referee_players:Honest", label="p"), ENGINE)))


@needs_namespaces
def test_player_processes_end_with_a_worker_that_dies():
    # The worker starts a player (which starts a child), then dies without ending it.
    assert not leftovers()
    code = ("import os, sys; from evaluation.remote import RemotePlayer; from evaluation.sandbox import Isolation; "
            "from evaluation.settings import GameSettings; "
            f"p = RemotePlayer([sys.executable, {str(HERE / 'bad_engine.py')!r}, 'orphan'], 0, GameSettings(), "
            "Isolation('auto'), 'x'); p.start(); os._exit(0)")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120, cwd=ROOT)
    deadline = time.monotonic() + 30
    while leftovers() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not leftovers()


@needs_namespaces
def test_a_hosted_player_is_a_fork_of_the_preloaded_zygote():
    p = RemotePlayer(host_command(PlayerSpec("referee_players:Preloaded"), "classroom"), 0, GameSettings(),
                     Isolation("auto"), "x")
    try:
        p.start()
        assert p.player_name == "preloaded" and isinstance(p.proc, zygote.ForkedPlayer)
    finally:
        p.close()
    assert p.proc.returncode == 0


@needs_namespaces
def test_a_players_patches_do_not_reach_a_later_game():
    # Both games' players are forks of this process' one zygote.
    patcher = run_task(task(PlayerSpec("referee_players:ModulePatcher", label="p"), ENGINE, index=0))
    forks_of = zygote.pids()
    detector = run_task(task(PlayerSpec("referee_players:PatchDetector", label="p"), ENGINE, index=1))
    assert forks_of and zygote.pids() == forks_of
    assert patcher.forfeit is None and detector.forfeit is None
    assert same(detector, run_task(task(PlayerSpec("referee_players:Honest", label="p"), ENGINE, index=1)))


@needs_namespaces
def test_a_zygote_that_died_is_replaced():
    honest = task(PlayerSpec("referee_players:Honest", label="p"), ENGINE)
    first = run_task(honest)
    [pid] = zygote.pids()
    os.kill(pid, signal.SIGKILL)
    again = run_task(honest)
    assert same(again, first) and again.forfeit is None and zygote.pids() not in ([], [pid])


@needs_namespaces
def test_a_hosted_player_holds_only_its_pipes():
    assert run_task(task(ENGINE, "referee_players:OnlyItsPipes")).forfeit is None


@needs_namespaces
def test_the_runs_folder_is_read_only_to_hosted_players(tmp_path):
    records = tmp_path / "games.jsonl"
    records.write_text("{}\n")
    r = run_task(task(PlayerSpec("referee_players:Scribbler", {"path": str(records)}), ENGINE,
                      log_dir=str(tmp_path / "logs")))
    assert records.read_text() == "{}\n" and r.forfeit is None
    assert "could not scribble: [Errno 30] Read-only file system" in (tmp_path / "logs" / "game-00000.player_0.log").read_text()


@needs_namespaces
def test_memory_cap_ends_a_hosted_hog():
    r = run_task(task("referee_players:Hog", ENGINE, isolation=Isolation("auto", memory_mb=1536)))
    forfeit_of(r, "player_0", "error", "MemoryError")


def test_ending_a_games_orphans_spares_the_zygote():
    # In a process of its own: every other child of that process is ended.
    code = ("import os, subprocess; from evaluation.sandbox import kill_children; "
            "kept, other = (subprocess.Popen(['sleep', '60']) for _ in range(2)); "
            "n = kill_children(spare=[kept.pid]); "
            "print(n, kept.poll() is None, os.path.exists(f'/proc/{other.pid}')); kept.kill()")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert out.stdout.split() == ["1", "True", "False"], out.stderr


def test_a_player_that_stops_reading_cannot_block_the_referee():
    p = RemotePlayer([sys.executable, str(HERE / "bad_engine.py"), "deaf"], 0, GameSettings(), Isolation("auto"), "x")
    p.start()
    try:
        deadline = time.monotonic() + 1.0
        with pytest.raises(DecisionTimeout):
            for _ in range(10_000):  # far more than a pipe holds
                p._send({"type": "act", "observation": [0.1] * 52}, deadline)
        assert time.monotonic() - deadline < 1.0
    finally:
        t0 = time.monotonic()
        p.close()
        assert time.monotonic() - t0 < 5.0


BAD = {
    # mode: (kind, text in the reason)
    "garbage": ("invalid_action", "protocol: not a JSON line"),
    "silence": ("timeout", "over the 2 s limit"),
    "huge": ("invalid_action", f"protocol: a line over {64 * 1024} bytes"),
    "eof": ("crash", "exit code 3"),
    "version": ("invalid_action", "build: protocol: protocol version 2, this referee speaks 1"),
    "shape": ("invalid_action", "protocol: action: action must be a list of 5 numbers"),
    "nan": ("invalid_action", "every field must be finite"),
}


@pytest.mark.parametrize("mode", sorted(BAD))
def test_a_bad_engine_forfeits_with_a_one_line_reason(mode):
    kind, text = BAD[mode]
    r = run_task(task(bad(mode), ENGINE, settings=GameSettings(GameConfig(layout=TINY), decision_timeout=2)))
    forfeit_of(r, "player_0", kind, text)


def test_an_engine_silent_at_hello_forfeits_at_its_start():
    r = run_task(task(ENGINE, bad("hello-silence"), isolation=Isolation("auto", startup_timeout=1.0)))
    forfeit_of(r, "player_1", "timeout", "build: no hello within the 1 s to start")
    assert r.shots == []


def test_stderr_is_kept_in_a_capped_log(tmp_path):
    r = run_task(task(bad("stderr"), ENGINE, log_dir=str(tmp_path / "logs"), index=7))
    assert r.end != "forfeit"
    log = (tmp_path / "logs" / "game-00007.player_0.log").read_text()
    assert len(log) < LOG_CAP + 200 and "more bytes of stderr not kept" in log
    assert not (tmp_path / "logs" / "game-00007.player_1.log").exists()  # the engine wrote nothing


def test_memory_cap_ends_a_hog():
    capped = Isolation("auto", memory_mb=1024)
    r = run_task(task(bad("hog"), ENGINE, isolation=capped))
    forfeit_of(r, "player_0", "crash", "MemoryError")


@needs_namespaces
def test_the_runs_folder_is_read_only_to_players(tmp_path):
    records = tmp_path / "games.jsonl"
    records.write_text("{}\n")
    r = run_task(task(f"{bad('scribble')} {records}", ENGINE, log_dir=str(tmp_path / "logs")))
    assert records.read_text() == "{}\n" and r.forfeit is None
    assert "could not scribble: [Errno 30] Read-only file system" in (tmp_path / "logs" / "game-00000.player_0.log").read_text()


@pytest.mark.parametrize("isolation", ["none", "auto"])
def test_game_clock_is_per_player_and_per_game(isolation):
    # 1.1 s a decision, 3 s a game (a full rack: the game lasts): the third decision runs out.
    clock = GameSettings(decision_timeout=2.0, time_per_game=3.0)
    slow = guarded(task(PlayerSpec("referee_players:SlowEveryShot", {"seconds": 1.1}), ENGINE, settings=clock,
                        isolation=isolation), isolation=isolation)
    f = forfeit_of(slow, "player_0", "timeout", "game clock: decisions took")
    assert "over the 3 s per game" in f.reason
    assert sum(s.shooter == 0 for s in slow.shots) == 2 and f.shot == len(slow.shots)


def test_pool_arena_match_with_an_exec_engine(tmp_path, capsys, monkeypatch):
    # The command line's default isolation (conftest.py sets none for the other CLI tests).
    monkeypatch.delenv("POOL_ARENA_ISOLATION", raising=False)
    out = tmp_path / "m"
    rc = main(["match", f"{ENGINE}", "random", "--games", "4", "--seed", "2", "--workers", "2", "--out", str(out),
               "--layout", '{"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.5], "8": [0.7, 1.6]}',
               "--decision-timeout", "5", "--no-progress"])
    assert rc == 0
    records = (out / "games.jsonl").read_text().splitlines()
    assert len(records) == 4 and '"forfeit": null' in records[0].replace('"forfeit":null', '"forfeit": null')
    assert "| exec:" in capsys.readouterr().out


def test_exec_player_that_is_not_there_is_one_line(capsys):
    rc = main(["match", "exec:./no-such-engine", "random", "--games", "4", "--no-progress"])
    assert rc == 2 and "program './no-such-engine' not found" in capsys.readouterr().err


def test_without_namespaces_auto_falls_back_and_namespaces_is_refused(monkeypatch, tmp_path, capsys):
    from evaluation import sandbox

    monkeypatch.setattr(sandbox, "namespaces_error", lambda: "no user namespaces here")
    assert Isolation("auto").command(["engine", "-x"]) == ["engine", "-x"]
    assert Isolation("process", memory_mb=64).command(["engine"])[:2] == ["sh", "-c"]
    rc = main(["match", "random", "random", "--games", "4", "--isolation", "namespaces", "--out", str(tmp_path / "m"),
               "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "isolation: namespaces asked for, but no user namespaces here" in err
    assert not (tmp_path / "m").exists()
