"""The environment's ``rgb_array`` frame: the table, the last shot's paths, a header."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

import pooltool as pt

from pool_marl.render.table_image import header_lines, table_image
from pool_marl.render.trajectories import DT, sample_shot
from pool_marl.rules.core import ShotOutcome
from pool_marl.table_state import SEATS, TableState
from pool_marl.text import describe_shot


def shot_paths(system: pt.System | None, dt: float = DT) -> dict[str, NDArray[np.float64]]:
    """Each moved ball's path in a simulated ``system`` (to its pocket if it dropped)."""
    if system is None:
        return {}
    tr = sample_shot(system, dt)
    return {b: tr.path(b) for b in tr.moved()}


def env_frame(
    state: TableState, last: ShotOutcome | None = None, system: pt.System | None = None
) -> NDArray[np.uint8]:
    """The table as it stands, with the paths of the shot ``system`` simulated."""
    paths = shot_paths(system) if last is None or last.shot.error is None else {}
    line = None if last is None else "last: " + describe_shot(last)
    result = None
    if last is not None and last.done:
        who = "draw" if last.winner is None else f"{SEATS[last.winner]} wins"
        result = f"game over: {who} ({last.end})"
    return table_image(state, paths=paths, header=header_lines(state, line, result=result))
