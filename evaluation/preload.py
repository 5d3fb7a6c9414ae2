"""Imported once by the worker pool's fork server: workers then fork with pooltool
loaded and its compiled (numba) physics warm, instead of each paying seconds for that."""

from __future__ import annotations

import numpy as np

import evaluation.runner  # noqa: F401 - what every worker runs
from pool_marl.action import Action
from pool_marl.physics import simulate
from pool_marl.table_state import TableState


def warm_up() -> None:
    """Simulate one short shot (compiles / loads the physics kernels)."""
    state = TableState.from_layout({"cue": (0.5, 0.5), "1": (0.5, 1.0), "8": (0.2, 1.6)})
    simulate(state, Action(2.0, 90.0, 0.0, 0.0, 0.0), np.random.default_rng(0))


warm_up()
