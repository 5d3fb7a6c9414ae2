"""Fitting the value network (:mod:`agents.value_net`) to game results: the gradient of
the cross-entropy by hand, Adam, mini-batches, early stopping on held-out games.

Targets are the shooter's result in the game the table came from (1 won, 0 lost, 0.5
drawn): the network learns the chance to win from each table under the policy that
played the games (Monte Carlo value targets, as in AlphaZero's value head).
"""

from __future__ import annotations

import attrs
import numpy as np
from numpy.typing import NDArray

from agents.value_net import PARAMS, Batch, Params, forward, init_params, sigmoid


def _pool_grad(d_pool: NDArray, cache: dict, p: Params, grads: Params) -> None:
    """Add the gradient of the shared line layer through one set's max and mean pools."""
    x, mask, pre, arg, count = cache["x"], cache["mask"], cache["pre"], cache["arg"], cache["count"]
    hidden = pre.shape[2]
    d_max, d_mean = d_pool[:, :hidden], d_pool[:, hidden:]
    dh = np.broadcast_to((d_mean / count)[:, None, :], pre.shape).copy()
    n_idx = np.arange(len(x))[:, None]
    np.add.at(dh, (n_idx, arg, np.arange(hidden)[None, :]), d_max)
    dpre = dh * mask[..., None] * (pre > 0)
    grads["W1"] += np.einsum("nkf,nkh->fh", x, dpre)
    grads["b1"] += dpre.sum(axis=(0, 1))


def loss_and_grad(p: Params, b: Batch, y: NDArray, l2: float = 0.0) -> tuple[float, Params]:
    """Mean cross-entropy of ``sigmoid(logit)`` against targets ``y`` in [0, 1] (plus
    ``l2`` times the weights' squared norm), and its gradient."""
    logit, c = forward(p, b, keep=True)
    n = len(y)
    q = sigmoid(logit)
    eps = 1e-12
    loss = float(-np.mean(y * np.log(q + eps) + (1 - y) * np.log(1 - q + eps)))
    grads = {k: np.zeros_like(p[k]) for k in PARAMS}
    d_logit = (q - y) / n
    grads["w3"] = c["h2"].T @ d_logit
    grads["b3"] = np.asarray(d_logit.sum())
    d_pre2 = np.outer(d_logit, p["w3"]) * (c["pre2"] > 0)
    grads["W2"] = c["z"].T @ d_pre2
    grads["b2"] = d_pre2.sum(axis=0)
    dz = d_pre2 @ p["W2"].T
    width = 2 * p["W1"].shape[1]
    _pool_grad(dz[:, :width], c["mine"], p, grads)
    _pool_grad(dz[:, width: 2 * width], c["theirs"], p, grads)
    for k in ("W1", "W2", "w3"):
        loss += l2 * float(np.sum(p[k] ** 2))
        grads[k] = grads[k] + 2 * l2 * p[k]
    return loss, grads


@attrs.frozen
class FitConfig:
    """How the network is fitted.

    Attributes:
        hidden, head: the network's widths (:func:`agents.value_net.init_params`).
        lr: Adam's step size. batch: tables a step. epochs: at most this many passes.
        l2: weight decay. patience: epochs without a better held-out loss before stopping.
        held_out: share of the games (not tables: a game's tables are alike) kept out
            to stop on.
    """

    hidden: int = 16
    head: int = 32
    lr: float = 3e-3
    batch: int = 256
    epochs: int = 60
    l2: float = 1e-4
    patience: int = 6
    held_out: float = 0.15


@attrs.frozen
class FitResult:
    """The fitted weights and how the fit went (losses per epoch, the best epoch)."""

    params: Params
    train_loss: list[float]
    held_out_loss: list[float]
    best_epoch: int


def fit(b: Batch, y: NDArray, games: NDArray, config: FitConfig, rng: np.random.Generator,
        init: Params | None = None) -> FitResult:
    """Fit the network to tables ``b`` with targets ``y``; ``games[i]`` names the game
    of table ``i`` (whole games are held out). Starts from ``init`` if given; returns
    the weights of the epoch with the least held-out loss."""
    ids = np.unique(games)
    out = rng.choice(ids, size=max(1, int(round(config.held_out * len(ids)))), replace=False) if len(ids) > 1 else ids[:0]
    test = np.isin(games, out)
    tr, te = np.flatnonzero(~test), np.flatnonzero(test)
    p = {k: v.copy() for k, v in (init or init_params(rng, config.hidden, config.head)).items()}
    m = {k: np.zeros_like(v) for k, v in p.items()}
    v2 = {k: np.zeros_like(v) for k, v in p.items()}
    b1, b2, step = 0.9, 0.999, 0
    held = b.take(te)
    best, best_p, best_epoch, train_losses, test_losses = np.inf, p, 0, [], []
    for epoch in range(config.epochs):
        order = rng.permutation(tr)
        losses = []
        for s in range(0, len(order), config.batch):
            idx = order[s: s + config.batch]
            loss, g = loss_and_grad(p, b.take(idx), y[idx], config.l2)
            losses.append(loss)
            step += 1
            for k in PARAMS:
                m[k] = b1 * m[k] + (1 - b1) * g[k]
                v2[k] = b2 * v2[k] + (1 - b2) * g[k] ** 2
                p[k] = p[k] - config.lr * (m[k] / (1 - b1 ** step)) / (np.sqrt(v2[k] / (1 - b2 ** step)) + 1e-8)
        train_losses.append(float(np.mean(losses)))
        held_loss = loss_and_grad(p, held, y[te])[0] if len(te) else train_losses[-1]
        test_losses.append(held_loss)
        if held_loss < best - 1e-5:
            best, best_p, best_epoch = held_loss, {k: v.copy() for k, v in p.items()}, epoch
        elif epoch - best_epoch >= config.patience:
            break
    return FitResult(best_p, train_losses, test_losses, best_epoch)
