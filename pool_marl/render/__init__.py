"""Pictures of the game: a top-down table image and shot trajectories.

``table_image`` draws a :class:`~pool_marl.table_state.TableState` as an RGB array
(the environment's ``render_mode="rgb_array"``); ``sample_shot`` /
``simulate_trajectory`` give a shot's ball positions at fixed time steps (for drawing
paths and for the browser replay, :mod:`pool_marl.replay`).
"""

from pool_marl.render.geometry import TableGeometry, table_geometry
from pool_marl.render.table_image import DEFAULT, Projection, header_lines, table_image
from pool_marl.render.trajectories import DT, ShotTrajectory, sample_shot, simulate_trajectory

__all__ = [
    "DEFAULT",
    "DT",
    "Projection",
    "ShotTrajectory",
    "TableGeometry",
    "header_lines",
    "sample_shot",
    "simulate_trajectory",
    "table_image",
    "table_geometry",
]
