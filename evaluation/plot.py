"""The plots next to a summary: a match's running win rate with its 95 % interval vs
games, a league's ratings with their intervals."""

from __future__ import annotations

import os
from collections.abc import Sequence


def _text(label: str) -> str:
    """A player label as plain text for matplotlib (a ``$`` would start mathtext, and a
    broken formula raises)."""
    return str(label).replace("$", r"\$")


def _pyplot():
    """matplotlib's pyplot on the file-only Agg backend, or None if it is not installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    return plt


def integer_ticks(axis) -> None:
    """Ticks at whole numbers only on ``axis`` (it counts games, generations, steps)."""
    from matplotlib.ticker import MaxNLocator

    axis.set_major_locator(MaxNLocator(integer=True))


def plot_curve(curve: Sequence[Sequence[float]], out_path: str | os.PathLike, *, label: str,
               opponent: str) -> bool:
    """Write a PNG of ``curve`` rows ``(games, win_rate, lo, hi)``.

    Returns False (and writes nothing) when matplotlib is not installed or the curve is
    empty.
    """
    plt = _pyplot() if curve else None
    if plt is None:
        return False
    n = [c[0] for c in curve]
    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    ax.fill_between(n, [c[2] for c in curve], [c[3] for c in curve], alpha=0.25, label="95% interval (Wilson)")
    ax.plot(n, [c[1] for c in curve], lw=2, label=f"{_text(label)} win rate")
    ax.axhline(0.5, color="grey", lw=1, ls="--")
    ax.set_xlim(1, max(n[-1], 2))
    integer_ticks(ax.xaxis)
    ax.set_ylim(0, 1)
    ax.set_xlabel("games")
    ax.set_ylabel("win rate (draw = 1/2)")
    ax.set_title(f"{_text(label)} vs {_text(opponent)}")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out_path)
    plt.close(fig)
    return True


def plot_ratings(ratings: Sequence, out_path: str | os.PathLike, *, title: str) -> bool:
    """Write a PNG of a league's Bradley-Terry ratings (``Rating`` rows, best first),
    each with its 95 % interval. Returns False (writing nothing) without matplotlib or
    ratings."""
    plt = _pyplot() if ratings else None
    if plt is None:
        return False
    rows = list(reversed(ratings))  # best at the top
    y = range(len(rows))
    fig, ax = plt.subplots(figsize=(7, 0.9 + 0.5 * len(rows)), dpi=100)
    ax.errorbar([r.rating for r in rows], y, xerr=[[r.rating - r.lo for r in rows], [r.hi - r.rating for r in rows]],
                fmt="o", capsize=4, lw=1.5)
    ax.axvline(0.0, color="grey", lw=1, ls="--")
    ax.set_yticks(list(y), [_text(r.label) for r in rows])
    ax.set_xlabel("Bradley-Terry rating, Elo scale (mean 0), 95% interval")
    ax.set_title(_text(title))
    fig.tight_layout()
    fig.savefig(out_path)
    plt.close(fig)
    return True
