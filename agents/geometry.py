"""Shot geometry for planners: re-exported from :mod:`pool_marl.geometry` (the base
layer owns it, so its candidate-shot wrapper and the agents share one copy)."""

from pool_marl.geometry import aim_phi, cut_angle, distance, ghost_ball, is_clear, min_path_distance, pot_lines

__all__ = ["aim_phi", "cut_angle", "distance", "ghost_ball", "is_clear", "min_path_distance", "pot_lines"]
