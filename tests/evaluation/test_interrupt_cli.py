"""Ctrl-C on a running `pool-arena match`: finished games are kept, workers stop, later
Ctrl-C presses cannot disturb the clean-up, and the same command resumes to the result
of an uninterrupted run.

The games are held by a gate (``arena_helpers:Gated``): games 0 and 1 may finish, the
others block until the gate is removed, so the signal always lands in a running match
(a state, not a race)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from arena_helpers import GATE, SERIAL, SMALL, gate_seeds, strip_times

import evaluation
from evaluation import GameSettings
from evaluation.records import read_records
from pool_marl.config import GameConfig


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is dead too
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _descendants(pid: int) -> set[int]:
    """The processes below ``pid`` (the fork server and the workers)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    parent[int(d)] = int(f.read().split(")")[-1].split()[1])
            except (FileNotFoundError, ProcessLookupError, ValueError):
                pass
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parent.items() if pp == p}
        out |= kids
        todo += kids
    return out


def _all_gone(pids: set[int], within: float = 30.0) -> bool:
    """Wait until every process in ``pids`` has ended (the fork server notices its
    parent's exit a moment later); False if some still run after ``within`` s."""
    end = time.monotonic() + within
    while any(_alive(p) for p in pids):
        if time.monotonic() > end:
            return False
        time.sleep(0.05)
    return True


def _start(tmp_path, out):
    gate = tmp_path / "gate"
    gate.write_text(" ".join(map(str, gate_seeds(4, range(2)))))
    cmd = [sys.executable, "-m", "evaluation.cli", "match", "arena_helpers:Gated", "random", "--games", "8",
           "--workers", "2", "--seed", "4", "--out", str(out), "--layout", json.dumps(SMALL), "--no-progress",
           "--decision-timeout", "0"]
    here = os.path.dirname(os.path.abspath(__file__))
    env = {**os.environ, GATE: str(gate), "PYTHONPATH": os.pathsep.join(filter(None, [here, os.environ.get("PYTHONPATH")]))}
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         env=env, preexec_fn=_takes_ctrl_c)
    deadline = time.monotonic() + 120
    while len(read_records(out)) < 2 and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert p.poll() is None, p.communicate()
    assert len(read_records(out)) == 2  # the other games are held at the gate
    workers = _descendants(p.pid)
    return cmd, env, gate, p, workers


def _check_interrupted(p, workers, out):
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "interrupted: 2 finished games are kept" in err and "run the same command again to resume" in err
    assert "Traceback" not in err, err
    kept = read_records(out)
    assert len(kept) == 2
    assert _all_gone(workers)  # the workers and the fork server stopped
    return kept


def _takes_ctrl_c() -> None:
    """The match starts as from a terminal: SIGINT at its default (a test run started as a
    background job would otherwise pass SIGINT on ignored, and Python keeps it so)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _resume_and_compare(cmd, env, gate, out, kept):
    gate.unlink()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr
    resumed = read_records(out)
    assert len(resumed) == 8 and resumed[:2] == kept  # nothing replayed or rewritten
    full = evaluation.play_match("arena_helpers:Gated", "random", games=8, seed=4, runner=SERIAL,
                                 settings=GameSettings(GameConfig(layout=SMALL), decision_timeout=None))
    assert strip_times(resumed) == strip_times(full.records)


def test_ctrl_c_then_resume(tmp_path):
    out = tmp_path / "m"
    cmd, env, gate, p, workers = _start(tmp_path, out)
    assert len(workers) >= 3  # the fork server and two workers
    # What a terminal's Ctrl-C does (the whole process group), pressed twice, then the
    # copies `uv run` forwards to the main process alone 200 ms later: only the first
    # counts, the others must not disturb the clean-up.
    os.killpg(p.pid, signal.SIGINT)
    os.killpg(p.pid, signal.SIGINT)
    time.sleep(0.2)
    os.kill(p.pid, signal.SIGINT)
    os.kill(p.pid, signal.SIGINT)
    kept = _check_interrupted(p, workers, out)
    _resume_and_compare(cmd, env, gate, out, kept)
