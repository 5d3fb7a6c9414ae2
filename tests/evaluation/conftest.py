"""The evaluation tests' folder goes on ``sys.path``, so that ``arena_helpers:Crasher``
etc. are ``module:Class`` specs that worker processes (spawned with our ``sys.path``)
can build. ``pool-arena`` commands in these tests build Python players in the worker
(``POOL_ARENA_ISOLATION=none``), so that they do not pay a player process' start
(an import of pooltool) per player and game; ``test_referee.py`` runs the isolated
default."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("POOL_ARENA_ISOLATION", "none")

HERE = str(Path(__file__).parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)

import evaluation  # noqa: E402  (after the folder is on sys.path, as arena_helpers needs)
from arena_helpers import SERIAL, SMALL_SETTINGS  # noqa: E402


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    """A finished 4-game match folder (random vs random on a small table), one per module."""
    out = tmp_path_factory.mktemp("played") / "m"
    evaluation.play_match("random", "random", games=4, seed=5, settings=SMALL_SETTINGS, runner=SERIAL, out=out,
                          progress=False)
    return out
