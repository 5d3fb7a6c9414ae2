"""Curricula: seeded random tables for drills, and a noise schedule.

>>> import numpy as np
>>> from pool_marl.curriculum import RandomLayout
>>> layout = RandomLayout(n=3)(np.random.default_rng(0))   # cue, 3 solids, 3 stripes, the 8
>>> sorted(layout)[:2]
['1', '13']
"""

from __future__ import annotations

import attrs
import numpy as np

from pool_marl.table_state import BALL_IDS, CUE, EIGHT, POCKETS, TABLE, Group, R

Count = int | tuple[int, int]
"""A ball count, or an inclusive ``(lo, hi)`` range drawn per table."""


def _check_count(name: str, v: Count | None) -> None:
    if v is None:
        return
    lo, hi = (v, v) if isinstance(v, int) else v
    if not (isinstance(lo, int) and isinstance(hi, int) and 0 <= lo <= hi <= 7):
        raise ValueError(f"{name}: expected a count or (lo, hi) range within 0..7, got {v!r}")


def _draw(rng: np.random.Generator, v: Count) -> int:
    return v if isinstance(v, int) else int(rng.integers(v[0], v[1] + 1))


@attrs.frozen
class RandomLayout:
    """Random tables: ``n`` balls of the first seat's group, ``opponent_n`` of the other
    group, the 8 or not, all placed uniformly on the playing surface (no overlaps, away
    from the pockets' mouths). A seat with no ball of its group left is on the 8.

    Attributes:
        n: seat 0's group balls (a count or an inclusive range, 0..7).
        opponent_n: the other group's balls; None (symmetric) gives it the same count
            as ``n`` drew, so both seats face the same task.
        eight: put the 8 on the table (needed when a count can be 0).
        gap: extra free space between balls (m).
    """

    n: Count = 3
    opponent_n: Count | None = None
    eight: bool = True
    gap: float = 0.01

    def __attrs_post_init__(self) -> None:
        _check_count("n", self.n)
        _check_count("opponent_n", self.opponent_n)
        lows = [self.n if isinstance(self.n, int) else self.n[0]]
        if self.opponent_n is not None:
            lows.append(self.opponent_n if isinstance(self.opponent_n, int) else self.opponent_n[0])
        if not self.eight and min(lows) == 0:
            raise ValueError("eight: a seat with no balls left is on the 8, so eight=False needs counts >= 1")

    def __call__(self, rng: np.random.Generator,
                 groups: tuple[Group | None, Group | None] = (Group.SOLID, Group.STRIPE)) -> dict[str, tuple[float, float]]:
        """A layout ``{ball_id: (x, y)}`` (for ``reset(options={"layout": ...})``)."""
        mine = groups[0] or Group.SOLID
        k_mine = _draw(rng, self.n)
        k_theirs = k_mine if self.opponent_n is None else _draw(rng, self.opponent_n)
        ids = [CUE]
        ids += sorted(rng.choice(mine.balls, size=k_mine, replace=False).tolist(), key=BALL_IDS.index)
        ids += sorted(rng.choice(mine.other.balls, size=k_theirs, replace=False).tolist(), key=BALL_IDS.index)
        if self.eight:
            ids.append(EIGHT)
        return dict(zip(ids, self._positions(rng, len(ids))))

    def _positions(self, rng: np.random.Generator, k: int) -> list[tuple[float, float]]:
        lo = np.array([R, R]) + self.gap
        hi = np.array([TABLE.w - R, TABLE.l - R]) - self.gap
        pockets = np.array(list(POCKETS.values()))
        clear = max(p.radius for p in TABLE.pockets.values()) + 2 * R
        out: list[np.ndarray] = []
        for _ in range(10_000):
            p = rng.uniform(lo, hi)
            if np.min(np.hypot(*(pockets - p).T)) < clear:
                continue
            if any(np.hypot(*(p - q)) < 2 * R + self.gap for q in out):
                continue
            out.append(p)
            if len(out) == k:
                return [(float(x), float(y)) for x, y in out]
        raise RuntimeError(f"could not place {k} balls")  # pragma: no cover - 16 balls fit easily


@attrs.frozen
class LinearSchedule:
    """A value going linearly from ``start`` to ``end`` over ``episodes``, then held
    (e.g. the execution-noise scale, 0 = none, 1 = Table I).

    >>> LinearSchedule(100)(50)
    0.5
    """

    episodes: int
    start: float = 0.0
    end: float = 1.0

    def __call__(self, episode: int) -> float:
        if self.episodes <= 0:
            return float(self.end)
        f = min(1.0, max(0.0, episode / self.episodes))
        return float(self.start + f * (self.end - self.start))
