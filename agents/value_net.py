"""The value network: a table's pot lines and counts in, the shooter's chance to win out.

A small set network in plain numpy (inference needs nothing else):

- every pot line (:mod:`agents.table_features`) goes through one shared layer
  ``relu(x W1 + b1)``;
- the shooter's lines and the other seat's are each pooled by max and by mean (a set
  has no order and any size);
- the four pools and the global numbers go through ``relu(z W2 + b2)`` and a logit
  ``h w3 + b3``; the chance is its sigmoid.

The weights live in a ``.npz`` (:data:`PARAMS`, float64) with the feature columns they
were trained on, so a file made for other inputs is refused.
"""

from __future__ import annotations

import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import attrs
import numpy as np
from numpy.typing import NDArray

from agents.table_features import GLOBAL_COLUMNS, LINE_COLUMNS, N_GLOBAL, N_LINE, TableFeatures

PARAMS = ("W1", "b1", "W2", "b2", "w3", "b3")
Params = dict[str, NDArray[np.float64]]


@attrs.frozen
class Batch:
    """Tables stacked for the network: line sets padded, with masks.

    Attributes:
        mine, theirs: ``(n, k, N_LINE)`` padded pot lines; ``mine_mask``,
            ``theirs_mask``: ``(n, k)`` True on a real line.
        globals: ``(n, N_GLOBAL)``.
    """

    mine: NDArray[np.float64]
    mine_mask: NDArray[np.bool_]
    theirs: NDArray[np.float64]
    theirs_mask: NDArray[np.bool_]
    globals: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.globals)

    def take(self, index: NDArray) -> Batch:
        return Batch(self.mine[index], self.mine_mask[index], self.theirs[index], self.theirs_mask[index],
                     self.globals[index])


def _pad(sets: Sequence[NDArray]) -> tuple[NDArray, NDArray]:
    k = max((len(s) for s in sets), default=0)
    out = np.zeros((len(sets), max(k, 1), N_LINE))
    mask = np.zeros((len(sets), max(k, 1)), dtype=bool)
    for i, s in enumerate(sets):
        out[i, : len(s)] = s
        mask[i, : len(s)] = True
    return out, mask


def stack(tables: Sequence[TableFeatures]) -> Batch:
    """The batch of ``tables``."""
    mine, mm = _pad([t.mine for t in tables])
    theirs, tm = _pad([t.theirs for t in tables])
    return Batch(mine, mm, theirs, tm, np.array([t.globals for t in tables]).reshape(len(tables), N_GLOBAL))


def init_params(rng: np.random.Generator, hidden: int = 16, head: int = 32) -> Params:
    """He-initialised weights (zero biases): ``hidden`` units a line, ``head`` after pooling."""
    z = 4 * hidden + N_GLOBAL
    return {
        "W1": rng.normal(0, np.sqrt(2 / N_LINE), (N_LINE, hidden)), "b1": np.zeros(hidden),
        "W2": rng.normal(0, np.sqrt(2 / z), (z, head)), "b2": np.zeros(head),
        "w3": rng.normal(0, np.sqrt(1 / head), head), "b3": np.zeros(()),
    }


def _pool(x: NDArray, mask: NDArray, p: Params) -> tuple[NDArray, dict]:
    pre = x @ p["W1"] + p["b1"]
    h = np.maximum(pre, 0.0) * mask[..., None]
    count = np.maximum(mask.sum(axis=1), 1)[:, None]
    arg = h.argmax(axis=1)
    top = np.take_along_axis(h, arg[:, None, :], axis=1)[:, 0]
    return np.concatenate([top, h.sum(axis=1) / count], axis=1), {"x": x, "mask": mask, "pre": pre, "arg": arg,
                                                                  "count": count}


def forward(p: Params, b: Batch, keep: bool = False) -> tuple[NDArray, dict]:
    """The logits ``(n,)`` of the shooter winning, and (``keep``) what the gradient
    needs."""
    pm, cm = _pool(b.mine, b.mine_mask, p)
    pt, ct = _pool(b.theirs, b.theirs_mask, p)
    z = np.concatenate([pm, pt, b.globals], axis=1)
    pre2 = z @ p["W2"] + p["b2"]
    h2 = np.maximum(pre2, 0.0)
    logit = h2 @ p["w3"] + p["b3"]
    return logit, ({"mine": cm, "theirs": ct, "z": z, "pre2": pre2, "h2": h2} if keep else {})


def logit_one(p: Params, t: TableFeatures) -> float:
    """:func:`forward` of one table, without the padding (the look-ahead's hot path)."""
    pools = []
    for lines in (t.mine, t.theirs):
        if len(lines):
            h = np.maximum(lines @ p["W1"] + p["b1"], 0.0)
            pools += [h.max(axis=0), h.mean(axis=0)]
        else:
            pools += [np.zeros(len(p["b1"]))] * 2
    h2 = np.maximum(np.concatenate([*pools, t.globals]) @ p["W2"] + p["b2"], 0.0)
    return float(h2 @ p["w3"] + p["b3"])


def sigmoid(x: NDArray) -> NDArray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def check_params(p: Mapping[str, NDArray], where: str = "weights") -> Params:
    """``p`` as float64 arrays if it is a complete, consistent set of this network's
    weights; else ``ValueError`` naming what is wrong."""
    missing = [k for k in PARAMS if k not in p]
    if missing:
        raise ValueError(f"{where}: missing {missing}")
    q = {k: np.asarray(p[k], dtype=np.float64) for k in PARAMS}
    hidden, head = q["W1"].shape[1] if q["W1"].ndim == 2 else -1, q["w3"].shape[0] if q["w3"].ndim == 1 else -1
    want = {"W1": (N_LINE, hidden), "b1": (hidden,), "W2": (4 * hidden + N_GLOBAL, head), "b2": (head,),
            "w3": (head,), "b3": ()}
    for k, shape in want.items():
        if hidden < 1 or head < 1 or q[k].shape != shape:
            raise ValueError(f"{where}: {k} has shape {q[k].shape}, expected {shape}")
        if not np.isfinite(q[k]).all():
            raise ValueError(f"{where}: {k} is not finite")
    return q


def save(path: str | Path, p: Params) -> None:
    """Write the weights with the feature columns they expect."""
    np.savez(path, **p, line_columns=np.array(LINE_COLUMNS), global_columns=np.array(GLOBAL_COLUMNS))


def load(path: str | Path) -> Params:
    """Read weights written by :func:`save` (no pickled objects); ``ValueError`` if
    they are not this network's, or were trained on other feature columns."""
    try:
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:
        raise ValueError(f"{path}: not a weights file ({type(e).__name__}: {e})") from None
    for key, cols in (("line_columns", LINE_COLUMNS), ("global_columns", GLOBAL_COLUMNS)):
        if key not in data or tuple(str(c) for c in data[key]) != cols:
            raise ValueError(f"{path}: {key} differ from this version's features {cols}")
    return check_params(data, str(path))
