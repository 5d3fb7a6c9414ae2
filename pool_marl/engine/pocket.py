"""pooltool's ``CanonicalBallPocket``: the ball comes to rest at the pocket's centre,
``depth`` below the cloth."""

from __future__ import annotations

from pool_marl.engine.jit import POCKETED, kernel


@kernel(inline=True)
def resolve_pocket(rvw, a, b, depth):
    """Write the pocketed ball's state into ``rvw``; returns its motion state."""
    rvw[0, 0], rvw[0, 1], rvw[0, 2] = a, b, -depth
    for k in range(3):
        rvw[1, k] = 0.0
        rvw[2, k] = 0.0
    return POCKETED
