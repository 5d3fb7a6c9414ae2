"""The compiled shot gives the same floats built for numba's generic x86-64 target as
for this CPU: a sample of shots (breaks, random and 3-ball tables, clusters, jaws, masse
and jump strikes, noise on and off) run through :func:`pool_marl.engine.shot.run_log`
in a fresh process with an empty numba cache and ``NUMBA_CPU_NAME=generic``, digested
(every event's kind, ids, time and states, the final states), against the same digest
computed here. Only the two builds' outputs are compared, both from this run.

Run as a script, it prints the digest.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks.shot_sets import breaks, clusters, elevated, jaws, layouts
from pool_marl.engine import shot as engine
from pool_marl.physics import build_system


def digest() -> str:
    h = hashlib.sha256()
    shots = (breaks(2, 61) + breaks(1, 62, noise=True) + layouts(15, 63) + layouts(15, 64, n_balls=3)
             + clusters(8, 65, noise=True) + jaws(8, 66) + elevated(8, 67, noise=True))
    for state, action, max_events in shots:
        try:
            log = engine.run_log(build_system(state, action), None, max_events)
        except engine.Fallback as e:
            h.update(repr(e).encode())
            continue
        k = log.n_events
        h.update(log.LI[:k].tobytes() + log.LF[:k].tobytes() + log.rvw.tobytes() + log.s.tobytes())
    return h.hexdigest()


@pytest.mark.slow
def test_generic_build_gives_the_same_floats(tmp_path):
    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "NUMBA_CPU_NAME": "generic", "NUMBA_CACHE_DIR": str(tmp_path),
           "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))}
    there = subprocess.run([sys.executable, str(Path(__file__).resolve())], env=env, capture_output=True,
                           text=True, timeout=1800, check=True).stdout.split()[-1]
    assert there == digest()


if __name__ == "__main__":
    print(digest())
