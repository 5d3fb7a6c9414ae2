"""Runs over several seeds and their learning curves with a band (``--seeds 0,1,2``).

Each seed's run goes to ``OUT/seed_<s>`` (its own configuration, checkpoint, curve and
run log); :func:`plot_seeds` reads their ``curve.csv`` files (one row an episode:
``step, return, <success>, noise_scale``), takes each run's success rate over equal
bins of training steps, and draws the mean over the seeds with a band from the lowest
to the highest seed; ``curves.csv`` beside the plot holds the same numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import argparse
import warnings

import attrs
import numpy as np
from numpy.typing import NDArray

from evaluation.plot import integer_ticks
from training.config import TrainConfig, resumed

SEEDS_HELP = ("comma-separated seeds (e.g. 0,1,2): one run per seed in OUT/seed_<s>, then OUT/curves.png, "
              "their learning curves with a band over the seeds (overrides --seed)")
CURVE = "curve.csv"


def parse_seeds(text: str | None) -> tuple[int, ...]:
    """``"0,1,2"`` -> ``(0, 1, 2)``; None or empty: no seeds. ``ValueError`` (one line)
    for anything but distinct integers >= 0."""
    if text is None or not text.strip():
        return ()
    try:
        seeds = tuple(int(s) for s in text.split(","))
    except ValueError:
        raise ValueError(f"--seeds: expected comma-separated integers such as 0,1,2, got {text!r}") from None
    if any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds: expected distinct integers >= 0, got {text!r}")
    return seeds


def seed_folder(out: str | Path, seed: int) -> Path:
    return Path(out) / f"seed_{seed}"


def planned_runs(args: argparse.Namespace, out: str | Path) -> list[tuple[Path, TrainConfig]]:
    """The runs a command line asks for, each a folder and its configuration: ``out``
    itself, or ``out/seed_<s>`` for each seed of ``args.seeds`` (the configuration's
    seed set to it); under ``--resume`` each folder's stored configuration with the
    options given over it. ``ValueError`` (one line) for bad seeds or options."""
    seeds = parse_seeds(args.seeds)
    if not seeds:
        return [(Path(out), resumed(args, out))]
    return [(seed_folder(out, s), attrs.evolve(resumed(args, seed_folder(out, s)), seed=s)) for s in seeds]


def read_success(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """``(steps, success)`` of a ``curve.csv``: each episode's last step and its 0/1."""
    rows = [line.split(",") for line in Path(path).read_text().splitlines()[1:] if line.strip()]
    return np.array([int(r[0]) for r in rows], dtype=np.int64), np.array([float(r[2]) for r in rows])


def binned(steps: np.ndarray, success: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The success rate of the episodes ending in each bin ``(edges[i], edges[i + 1]]``
    (NaN for a bin without one)."""
    out = np.full(len(edges) - 1, np.nan)
    idx = np.searchsorted(edges, steps, side="left") - 1
    for i in range(len(out)):
        hit = idx == i
        if hit.any():
            out[i] = success[hit].mean()
    return out


def plot_seeds(folders: Sequence[str | Path], path: str | Path, success: str, *, ylabel: str, title: str,
               bins: int = 20) -> Path:
    """The seeds' learning curves (mean and lowest-to-highest band) as ``path`` and, beside
    it, ``curves.csv`` (bin end step, mean, low, high, then one column a seed)."""
    curves = [read_success(Path(f) / CURVE) for f in folders]
    last = max((int(s.max()) for s, _ in curves if len(s)), default=0)
    if last == 0:
        raise ValueError("no finished episode in any seed's curve.csv: nothing to plot")
    edges = np.linspace(0, last, min(bins, last) + 1)
    rates = np.array([binned(s, y, edges) for s, y in curves])
    return plot_band(edges[1:], rates, [Path(f).name for f in folders], path, x_column="step",
                     mean_column=f"mean_{success}", xlabel="training steps", ylabel=ylabel, title=title,
                     legend="upper left", marker_size=3)


def plot_band(x: NDArray, rates: NDArray, names: Sequence[str], path: str | Path, *, x_column: str,
              mean_column: str, xlabel: str, ylabel: str, title: str, legend: str,
              marker_size: float | None = None) -> Path:
    """Rates ``(seeds, len(x))`` in [0, 1] (NaN: none there) as their mean and
    lowest-to-highest band, the plot ``path`` and ``curves.csv`` beside it (``x``, mean,
    low, high, then one column a seed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with warnings.catch_warnings():  # a point no seed has stays NaN (a gap)
        warnings.simplefilter("ignore", RuntimeWarning)
        mean, lo, hi = np.nanmean(rates, axis=0), np.nanmin(rates, axis=0), np.nanmax(rates, axis=0)
    path = Path(path)
    with open(path.with_name("curves.csv"), "w") as f:
        f.write(f"{x_column},{mean_column},low,high,{','.join(names)}\n")
        for i in range(len(x)):
            f.write(",".join(f"{v:g}" for v in (x[i], mean[i], lo[i], hi[i], *rates[:, i])) + "\n")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.fill_between(x, 100 * lo, 100 * hi, alpha=0.25, label=f"lowest to highest of {len(names)} seeds")
    ax.plot(x, 100 * mean, marker="o", ms=marker_size, label="mean over the seeds")
    integer_ticks(ax.xaxis)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(loc=legend, fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
