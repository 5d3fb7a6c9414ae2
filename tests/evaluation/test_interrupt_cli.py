"""Ctrl-C on a running `pool-arena match`: finished games are kept, workers stop, and
the same command resumes to the result of an uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from arena_helpers import SMALL, strip_times

import evaluation
from evaluation.records import read_records


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is dead too
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_ctrl_c_then_resume(tmp_path):
    out = tmp_path / "m"
    cmd = [sys.executable, "-m", "evaluation.cli", "match", "random", "random", "--games", "16", "--workers", "2",
           "--seed", "4", "--out", str(out), "--layout", json.dumps(SMALL), "--no-progress"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while len(read_records(out)) < 2 and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "run the same command again to resume" in err
    kept = read_records(out)
    assert 2 <= len(kept) < 16
    time.sleep(1)
    assert not any(_alive(r["meta"]["timing"]["pid"]) for r in kept)  # the workers were stopped

    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    resumed = read_records(out)
    assert len(resumed) == 16 and resumed[: len(kept)] == kept  # nothing replayed or rewritten
    full = evaluation.play_match("random", "random", games=16, seed=4, workers=1, layout=SMALL)
    assert strip_times(resumed) == strip_times(full.records)
