"""The win-rate plot: an agent's running win rate with its 95 % interval vs games."""

from __future__ import annotations

import os
from collections.abc import Sequence


def plot_curve(curve: Sequence[Sequence[float]], out_path: str | os.PathLike, *, label: str,
               opponent: str) -> bool:
    """Write a PNG of ``curve`` rows ``(games, win_rate, lo, hi)``.

    Returns False (and writes nothing) when matplotlib is not installed or the curve is
    empty.
    """
    if not curve:
        return False
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    n = [c[0] for c in curve]
    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    ax.fill_between(n, [c[2] for c in curve], [c[3] for c in curve], alpha=0.25, label="95% interval (Wilson)")
    ax.plot(n, [c[1] for c in curve], lw=2, label=f"{label} win rate")
    ax.axhline(0.5, color="grey", lw=1, ls="--")
    ax.set_xlim(1, max(n[-1], 2))
    ax.set_ylim(0, 1)
    ax.set_xlabel("games")
    ax.set_ylabel("win rate (draw = 1/2)")
    ax.set_title(f"{label} vs {opponent}")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out_path)
    plt.close(fig)
    return True
