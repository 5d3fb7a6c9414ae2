"""Sequential testing of a match: a generalized SPRT on game pairs (the pentanomial model).

The question is whether agent 0 is ``elo0`` (H0) or ``elo1`` (H1) Elo stronger than
agent 1, answered as soon as the games say so with error rates ``alpha`` (accepting H1
when H0 holds) and ``beta`` (accepting H0 when H1 holds).

**Pairs.** The match rotation (:mod:`evaluation.schedule`) plays games ``2k`` and
``2k + 1`` with the seats swapped and the breaker's group the same, so the two games
of a pair see the same role twice, once each way round (their racks are drawn from
their own seeds). Agent 0's score over a pair is one of 0, 1/2, 1, 3/2, 2 (a draw is
half a point), so a pair is one of five outcomes: the pentanomial model. Scoring pairs
instead of games takes the correlation between the two seats of a pair into account
(the break and the group favour one seat), as fishtest and fastchess do for opening
pairs. Only complete pairs count; a forfeit scores as a loss of the forfeiting player.

**The statistic.** With ``n_i`` pairs of per-game mean score ``x_i`` (0, 1/4, 1/2,
3/4, 1) and the empirical frequencies ``p_i``, the distribution of largest likelihood
whose mean is ``s`` is ``q_i = p_i / (1 + lam (x_i - s))``, with ``lam`` the root of
``sum p_i (x_i - s) / (1 + lam (x_i - s)) = 0`` (found by bisection: the left side
decreases in ``lam``). With ``s0``, ``s1`` the expected scores of ``elo0``, ``elo1``
(logistic: ``1 / (1 + 10 ** (-elo / 400))``) the log-likelihood ratio is
``sum_i n_i log(q1_i / q0_i)``. Empty outcomes get a count of :data:`EMPTY` so every
outcome stays possible. The test accepts H1 when the ratio reaches
``log((1 - beta) / alpha)`` and H0 when it falls to ``log(beta / (1 - alpha))`` (Wald's
bounds). ``benchmarks/sprt_error_rates.py`` checks the error rates by simulation.

The test assumes nothing about how the two games of a pair relate, and pays for it at
lopsided results: while no pair has scored 0, every pair adds about ``log(s1 / s0)``
whatever it scored (the likeliest distribution of mean ``s0`` puts the missing mass on
the unseen score 0), so ``[0, 100]`` takes 12 pairs (24 games) or more to accept H1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import attrs
import numpy as np
from numpy.typing import ArrayLike, NDArray

SCORES = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
"""A pair's mean score per game, for the pair scores 0, 1/2, 1, 3/2, 2."""
EMPTY = 1e-3
"""The count given to an outcome no pair has had yet (a regularisation)."""
_BISECTIONS = 80


def expected_score(elo: float | NDArray) -> float | NDArray:
    """A game's expected score at an Elo difference ``elo`` (the logistic model)."""
    return 1.0 / (1.0 + 10.0 ** (-np.asarray(elo, dtype=np.float64) / 400.0))


def _lam(p: NDArray, s: float) -> NDArray:
    """The multiplier of the largest-likelihood distribution of mean ``s`` (batched over
    the leading axes of ``p``, frequencies over the last one, all > 0)."""
    d = SCORES - s
    lo = np.full(p.shape[:-1], -1.0 / (1.0 - s))
    hi = np.full(p.shape[:-1], 1.0 / s)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        f = (p * d / (1.0 + mid[..., None] * d)).sum(axis=-1)
        up = f > 0  # f decreases in lam: the root lies above mid
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    return 0.5 * (lo + hi)


def llr(counts: ArrayLike, elo0: float, elo1: float) -> float | NDArray:
    """The pentanomial log-likelihood ratio of H1 (``elo1``) against H0 (``elo0``) for
    ``counts``: pairs scoring 0, 1/2, 1, 3/2, 2 (the last axis; leading axes batch
    independent tests)."""
    n = np.asarray(counts, dtype=np.float64)
    if n.shape[-1:] != (5,) or np.any(n < 0) or not np.all(np.isfinite(n)):
        raise ValueError(f"counts: expected five counts >= 0 (pairs scoring 0 .. 2), got {n.tolist()!r}")
    total = n.sum(axis=-1)
    m = np.where(n > 0, n, EMPTY)
    p = m / m.sum(axis=-1, keepdims=True)
    out = np.zeros(n.shape[:-1])
    for sign, elo in ((1.0, elo1), (-1.0, elo0)):
        s = float(expected_score(elo))
        lam = _lam(p, s)
        out = out - sign * (m * np.log1p(lam[..., None] * (SCORES - s))).sum(axis=-1)
    out = np.where(total > 0, out, 0.0)
    return float(out) if out.ndim == 0 else out


@attrs.frozen
class Sprt:
    """A sequential test of H0 ``elo = elo0`` against H1 ``elo = elo1`` (``elo0 < elo1``),
    with error rates ``alpha`` and ``beta`` in (0, 0.5)."""

    elo0: float
    elo1: float
    alpha: float = 0.05
    beta: float = 0.05

    def __attrs_post_init__(self) -> None:
        if not (math.isfinite(self.elo0) and math.isfinite(self.elo1) and self.elo0 < self.elo1):
            raise ValueError(f"sprt: expected elo0 < elo1 (finite), got [{self.elo0:g}, {self.elo1:g}]")
        for name in ("alpha", "beta"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0 < v < 0.5):
                raise ValueError(f"{name}: expected an error rate in (0, 0.5), got {v!r}")

    @classmethod
    def from_text(cls, text: str, alpha: float = 0.05, beta: float = 0.05) -> Sprt:
        """``"elo0,elo1"`` (e.g. ``"0,100"``)."""
        try:
            elo0, elo1 = (float(v) for v in text.split(","))
        except ValueError:
            raise ValueError(f"sprt: expected elo0,elo1 (e.g. 0,100), got {text!r}") from None
        return cls(elo0, elo1, alpha, beta)

    @property
    def bounds(self) -> tuple[float, float]:
        """(lower, upper): the ratio accepts H0 at or below the first, H1 at or above the second."""
        return math.log(self.beta / (1 - self.alpha)), math.log((1 - self.beta) / self.alpha)

    def status(self, counts: ArrayLike) -> SprtStatus:
        """Where the test stands after the pairs ``counts``."""
        counts = tuple(int(c) for c in np.asarray(counts).reshape(5))
        value = llr(counts, self.elo0, self.elo1)
        lower, upper = self.bounds
        decision = "H1" if value >= upper else "H0" if value <= lower else None
        return SprtStatus(self, counts, value, decision)

    def to_dict(self) -> dict[str, float]:
        return attrs.asdict(self)


@attrs.frozen
class SprtStatus:
    """A test after some pairs: their ``counts`` (scores 0 .. 2), the ``llr`` and the
    ``decision`` (``"H0"``, ``"H1"`` or None while undecided)."""

    test: Sprt
    counts: tuple[int, int, int, int, int]
    llr: float
    decision: str | None

    @property
    def games(self) -> int:
        return 2 * sum(self.counts)

    def short(self) -> str:
        """For the progress line."""
        lower, upper = self.test.bounds
        return f"LLR {self.llr:+.2f} [{lower:.2f}, {upper:.2f}]" + (f" {self.decision}" if self.decision else "")

    def __str__(self) -> str:
        t = self.test
        lower, upper = t.bounds
        what = f"accepted {self.decision}" if self.decision else "undecided"
        return (f"SPRT [{t.elo0:g}, {t.elo1:g}] {what} after {self.games} games "
                f"(LLR {self.llr:.2f}, bounds [{lower:.2f}, {upper:.2f}])")

    def to_dict(self) -> dict[str, object]:
        lower, upper = self.test.bounds
        return {**self.test.to_dict(), "pairs": list(self.counts), "games": self.games, "llr": self.llr,
                "bounds": [lower, upper], "decision": self.decision}


def pair_counts(scores: Mapping[int, float]) -> tuple[int, int, int, int, int]:
    """The pentanomial counts of agent 0's game scores (1 win, 0.5 draw, 0 loss) keyed
    by game index: games ``2k`` and ``2k + 1`` form a pair; a pair missing a game is
    not counted."""
    counts = [0] * 5
    for i, score in scores.items():
        if i % 2 == 0 and i + 1 in scores:
            counts[int(round(2 * (score + scores[i + 1])))] += 1
    return tuple(counts)
