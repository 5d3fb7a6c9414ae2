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

os.environ.setdefault("POOL_ARENA_ISOLATION", "none")

HERE = str(Path(__file__).parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)
