"""The evaluation tests' folder goes on ``sys.path``, so that ``arena_helpers:Crasher``
etc. are ``module:Class`` specs that worker processes (spawned with our ``sys.path``)
can build."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = str(Path(__file__).parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)
