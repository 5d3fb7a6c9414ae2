"""Two-player 8-ball, version 0 (see :mod:`pool_marl.envs.eight_ball` for the page)."""

from pool_marl.envs.eight_ball import __doc__, env, raw_env  # noqa: F401

__all__ = ["env", "raw_env"]
