"""The first-run notice: said once, and only when numba's cache of the physics is cold."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from pool_marl import Action, TableState, jit_cache
from pool_marl.physics import simulate

TABLE = {"cue": (0.5, 0.5), "1": (0.5, 1.0), "8": (0.2, 1.6)}


def _shot():
    simulate(TableState.from_layout(TABLE), Action(2.0, 90.0, 0.0, 0.0, 0.0), np.random.default_rng(0))


def test_a_fresh_cache_is_cold_and_this_one_is_warm(tmp_path):
    _shot()  # compiled or loaded: the cache of this environment is warm now
    assert not jit_cache.cache_is_cold()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}  # numba looks there first: nothing cached
    code = "from pool_marl import jit_cache, physics; print(jit_cache.cache_is_cold())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "True"


def test_the_notice_is_printed_once_when_cold_and_never_when_warm(monkeypatch, capsys):
    monkeypatch.setattr(jit_cache, "_noticed", False)
    _shot()
    assert jit_cache.NOTICE not in capsys.readouterr().err  # warm here
    monkeypatch.setattr(jit_cache, "_noticed", False)
    monkeypatch.setattr(jit_cache, "cache_is_cold", lambda modules=None: True)
    _shot()
    _shot()
    assert capsys.readouterr().err.count(jit_cache.NOTICE) == 1
