"""Axes that count (games, generations, training steps) have whole-number ticks."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from evaluation.plot import plot_curve  # noqa: E402
from training import ppo  # noqa: E402
from training.selfplay import LeagueRow, plot_ratings  # noqa: E402


@pytest.fixture
def kept(monkeypatch):
    """The figures the plot functions close, kept open to be read."""
    figs, close = [], plt.close
    monkeypatch.setattr(plt, "close", figs.append)
    yield figs
    for f in figs:
        close(f)


def _x_ticks(fig):
    ax = fig.axes[0]
    lo, hi = ax.get_xlim()
    return [t for t in ax.get_xticks() if lo <= t <= hi]


def test_count_axes_have_integer_ticks(tmp_path, kept):
    plot_curve([(1, 0.0, 0.0, 0.8), (2, 0.5, 0.1, 0.9), (3, 0.3, 0.1, 0.8), (4, 0.5, 0.2, 0.8)], tmp_path / "a.png",
               label="a", opponent="b")
    plot_ratings([LeagueRow(g, "gen", 10.0 * g, 0.0, 20.0 * g, 4) for g in (1, 2)], tmp_path / "b.png")
    ppo.plot_curve([(s, 0.0, float(s % 2), 1.0) for s in range(1, 6)], tmp_path / "c.png")
    assert len(kept) == 3
    for fig in kept:
        ticks = _x_ticks(fig)
        assert len(ticks) >= 2 and all(float(t).is_integer() for t in ticks), ticks
