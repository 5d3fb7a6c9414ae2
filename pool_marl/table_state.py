"""The table at rest between two shots, and the game facts a judge needs.

A :class:`TableState` is immutable and cheap: two small numpy arrays (positions and
pocketed flags, indexed by :data:`BALL_IDS`) plus a few scalars. It is what the physics
bridge simulates from, what a ruleset judges against, and what an observation decodes
back into.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from enum import StrEnum
from typing import Any

import attrs
import numpy as np
from numpy.typing import NDArray

import pooltool as pt

BALL_IDS: tuple[str, ...] = ("cue",) + tuple(str(i) for i in range(1, 16))
"""Every ball id, in the order of the state arrays and the observation."""
BALL_INDEX: dict[str, int] = {b: i for i, b in enumerate(BALL_IDS)}
SOLIDS: tuple[str, ...] = tuple(str(i) for i in range(1, 8))
STRIPES: tuple[str, ...] = tuple(str(i) for i in range(9, 16))
EIGHT = "8"
CUE = "cue"
SEATS: tuple[str, str] = ("player_0", "player_1")
"""The two seats' agent names (PettingZoo's ``possible_agents``); seat 0 breaks."""

TABLE: pt.Table = pt.Table.default()
"""pooltool's default 7-ft pocket table, the table of both rulesets."""
BALL_PARAMS: pt.objects.BallParams = pt.objects.BallParams.default(
    game_type=pt.GameType.EIGHTBALL
)
R: float = BALL_PARAMS.R
"""Ball radius in metres (0.028575)."""
CUSHION_GAP: float = 1e-3
"""A ball a person places (a layout, a cue ball in hand) keeps this much (m) from every
cushion: pooltool 0.6 lets a ball that starts touching a cushion (its centre R from it)
pass through it on the next shot."""
POCKETS: dict[str, tuple[float, float]] = {
    pid: (float(p.center[0]), float(p.center[1])) for pid, p in TABLE.pockets.items()
}
"""Pocket id (``lb lc lt rb rc rt``) to the (x, y) of its centre."""
POCKET_IDS: tuple[str, ...] = tuple(sorted(POCKETS))
"""The pocket ids in a fixed order (``lb lc lt rb rc rt``): a called pocket's index."""
HEAD_STRING: float = TABLE.l / 4
"""y of the head string; the kitchen is the part of the table with y <= this."""
FOOT_SPOT: tuple[float, float] = (TABLE.w / 2, 3 * TABLE.l / 4)
"""Where the rack's apex ball sits and a spotted ball goes."""


class BallInHand(StrEnum):
    """Where the shooter may place the cue ball (standard rules)."""

    ANYWHERE = "anywhere"
    KITCHEN = "kitchen"


class Group(StrEnum):
    """A ball group a seat can own."""

    SOLID = "solid"
    STRIPE = "stripe"

    @property
    def balls(self) -> tuple[str, ...]:
        return SOLIDS if self is Group.SOLID else STRIPES

    @property
    def other(self) -> Group:
        return Group.STRIPE if self is Group.SOLID else Group.SOLID


def _readonly(a: NDArray) -> NDArray:
    a.flags.writeable = False
    return a


@attrs.frozen(eq=False)
class TableState:
    """The table at rest and whose turn it is.

    Attributes:
        xy: ``(16, 2)`` float64 ball positions in metres, rows in :data:`BALL_IDS`
            order; a pocketed ball's row is ``(0, 0)``. Read-only.
        pocketed: ``(16,)`` bool, True for a ball off the table. Read-only.
        shooter: the seat to shoot next (0 breaks, 1 trails).
        groups: each seat's group; ``None`` for an open table (standard rules).
        shot_count: shots already played in this game, fouls included.
        ball_in_hand: the shooter places the cue ball before shooting, anywhere or in
            the kitchen (standard rules); None otherwise. The cue's row then holds where
            it stopped (pocketed after a scratch); a state prepared for the shot keeps
            the flag with the cue at its placement.
        break_shot: the next shot is the opening break (standard rules).
        rules: the name of the ruleset whose game this table is in, where known (set
            by a ruleset's ``initial_state`` and by ``decode_observation``, kept by every
            shot): what :func:`pool_marl.simulate_and_judge` judges by when it is not
            told. Not part of equality (two states are equal when table and turn are).
    """

    xy: NDArray[np.float64] = attrs.field(
        converter=lambda a: _readonly(np.array(a, dtype=np.float64).reshape(16, 2))
    )
    pocketed: NDArray[np.bool_] = attrs.field(
        converter=lambda a: _readonly(np.array(a, dtype=bool).reshape(16))
    )
    shooter: int = 0
    groups: tuple[Group | None, Group | None] = (Group.SOLID, Group.STRIPE)
    shot_count: int = 0
    ball_in_hand: BallInHand | None = attrs.field(default=None, converter=attrs.converters.optional(BallInHand))
    break_shot: bool = False
    rules: str | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TableState):
            return NotImplemented
        return (
            np.array_equal(self.xy, other.xy)
            and np.array_equal(self.pocketed, other.pocketed)
            and (self.shooter, self.groups, self.shot_count, self.ball_in_hand, self.break_shot)
            == (other.shooter, other.groups, other.shot_count, other.ball_in_hand, other.break_shot)
        )

    __hash__ = None  # type: ignore[assignment]

    def copy(self) -> TableState:
        """Return ``self``: the state is immutable."""
        return self

    def __copy__(self) -> TableState:
        return self

    def __deepcopy__(self, memo: dict) -> TableState:
        return self

    def __reduce__(self):
        # Rebuilt through the constructor, so an unpickled state is read-only too.
        return (_rebuild, ({f.name: getattr(self, f.name) for f in attrs.fields(TableState)},))

    # -- queries ---------------------------------------------------------------------
    def on_table(self, ball_id: str) -> bool:
        return not self.pocketed[BALL_INDEX[ball_id]]

    def position(self, ball_id: str) -> tuple[float, float]:
        x, y = self.xy[BALL_INDEX[ball_id]]
        return float(x), float(y)

    def balls_on_table(self) -> tuple[str, ...]:
        return tuple(b for b, p in zip(BALL_IDS, self.pocketed.tolist()) if not p)

    def remaining(self, group: Group | None) -> tuple[str, ...]:
        """Balls of ``group`` still on the table (empty for ``None``)."""
        if not group:
            return ()
        pocketed = self.pocketed.tolist()
        return tuple(b for b in group.balls if not pocketed[BALL_INDEX[b]])

    def group_of(self, seat: int) -> Group | None:
        return self.groups[seat]

    def is_cleared(self, seat: int) -> bool:
        """True when ``seat`` owns a group and all of it is pocketed."""
        g = self.groups[seat]
        return g is not None and not self.remaining(g)

    # -- building --------------------------------------------------------------------
    def with_balls(self, xy: NDArray, pocketed: NDArray) -> TableState:
        """The state with the balls at (copies of) ``xy`` / ``pocketed``."""
        return attrs.evolve(self, xy=xy, pocketed=pocketed)

    def replace(self, **changes: Any) -> TableState:
        """``attrs.evolve(self, **changes)`` without its copies, for the shot path: an
        array of the right dtype and shape is taken over, not copied (it is made
        read-only, so the caller must not write it afterwards); anything else goes
        through the field's converter, as in ``attrs.evolve``."""
        new = object.__new__(TableState)
        put = object.__setattr__
        # every field copied, written out (a loop over the fields costs twice as much)
        put(new, "xy", self.xy)
        put(new, "pocketed", self.pocketed)
        put(new, "shooter", self.shooter)
        put(new, "groups", self.groups)
        put(new, "shot_count", self.shot_count)
        put(new, "ball_in_hand", self.ball_in_hand)
        put(new, "break_shot", self.break_shot)
        put(new, "rules", self.rules)
        for name, v in changes.items():
            if name in _ARRAYS and isinstance(v, np.ndarray) and (v.dtype, v.shape) == _ARRAYS[name]:
                v.flags.writeable = False
            elif name in _CONVERTERS:
                v = _CONVERTERS[name](v)
            elif name not in _FIELD_SET:
                raise TypeError(f"TableState.replace: unknown fields {sorted(changes.keys() - _FIELD_SET)}")
            put(new, name, v)
        return new

    @classmethod
    def from_layout(
        cls,
        layout: Mapping[str, Any],
        *,
        shooter: int = 0,
        groups: tuple[Group | None, Group | None] = (Group.SOLID, Group.STRIPE),
        shot_count: int = 0,
        validate: bool = True,
        ball_in_hand: BallInHand | str | None = None,
        break_shot: bool = False,
        rules: str | None = None,
    ) -> TableState:
        """Build a state from ``{ball_id: (x, y)}``; balls not named are pocketed.

        With ``validate`` (the default, for layouts a person wrote) positions must lie
        on the playing surface, at least :data:`CUSHION_GAP` from every cushion, and
        balls must not overlap. ``rules`` names the ruleset of the game, if any. ``validate=False`` takes a
        table as pooltool left it (e.g. the ``after`` tables of game records), where a
        ball may have stopped in a pocket's jaws, just past the cushion line.

        Raises:
            ValueError: an unknown ball id, a non-finite or off-table position, two
                balls overlapping, or no cue ball.
        """
        xy = np.zeros((16, 2))
        pocketed = np.ones(16, dtype=bool)
        for ball_id, pos in layout.items():
            ball_id = str(ball_id)
            if ball_id not in BALL_INDEX:
                raise ValueError(f"layout: unknown ball id {ball_id!r} (use {BALL_IDS})")
            try:
                p = np.asarray(pos, dtype=np.float64).reshape(2)
            except (TypeError, ValueError):
                raise ValueError(f"layout[{ball_id!r}]: expected (x, y), got {pos!r}")
            if not np.all(np.isfinite(p)):
                raise ValueError(f"layout[{ball_id!r}]: position {pos!r} is not finite")
            lo = R + CUSHION_GAP
            on_surface = lo <= p[0] <= TABLE.w - lo and lo <= p[1] <= TABLE.l - lo
            if validate and not on_surface:
                raise ValueError(
                    f"layout[{ball_id!r}]: {tuple(p)} is off the playing surface or touches a cushion "
                    f"(x in [{lo:.4f}, {TABLE.w - lo:.4f}], y in [{lo:.4f}, {TABLE.l - lo:.4f}]: the centre "
                    f"at least R + {CUSHION_GAP * 1000:g} mm from every cushion; "
                    "validate=False accepts a table recorded after a shot, whose balls "
                    "may rest in a pocket's jaws)"
                )
            xy[BALL_INDEX[ball_id]] = p
            pocketed[BALL_INDEX[ball_id]] = False
        if pocketed[0] and ball_in_hand is None:
            raise ValueError("layout: the cue ball must be on the table (or in hand)")
        on = np.flatnonzero(~pocketed) if validate else ()
        for k, i in enumerate(on):
            for j in on[k + 1 :]:
                if np.hypot(*(xy[i] - xy[j])) < 2 * R:
                    raise ValueError(
                        f"layout: balls {BALL_IDS[i]!r} and {BALL_IDS[j]!r} overlap "
                        f"(centres {np.hypot(*(xy[i] - xy[j])):.4f} m apart, < 2R)"
                    )
        return cls(xy, pocketed, shooter, groups, shot_count, ball_in_hand, break_shot, rules)

    def to_layout(self) -> dict[str, tuple[float, float]]:
        """The inverse of :meth:`from_layout` (ball positions only)."""
        return {b: self.position(b) for b in self.balls_on_table()}


_FIELD_SET = frozenset(f.name for f in attrs.fields(TableState))
_CONVERTERS = {f.name: f.converter for f in attrs.fields(TableState) if f.converter is not None}
_ARRAYS: dict[str, tuple[np.dtype, tuple[int, ...]]] = {
    "xy": (np.dtype(np.float64), (16, 2)), "pocketed": (np.dtype(np.bool_), (16,))}
"""The arrays :meth:`TableState.replace` takes over as they are: their dtype and shape."""


def _rebuild(fields: dict[str, Any]) -> TableState:
    return TableState(**fields)


def rack(
    rng: np.random.Generator,
    *,
    groups: tuple[Group | None, Group | None] = (Group.SOLID, Group.STRIPE),
    **fields: Any,
) -> TableState:
    """pooltool's 8-ball rack, drawn reproducibly from ``rng``.

    pooltool's ``get_rack`` draws from the global ``random``/``np.random`` and picks
    ball ids from Python sets (so its result depends on ``PYTHONHASHSEED``). We seed
    both globals from ``rng`` for the call, restore the caller's state afterwards, and
    then re-deal the ids of each slot class (solid slots, stripe slots) from ``rng`` in
    sorted order, so the rack depends on ``rng`` alone. ``fields`` are further
    :class:`TableState` fields (e.g. ``ball_in_hand``, ``break_shot``).
    """
    py_state, np_state = random.getstate(), np.random.get_state()
    try:
        seed = int(rng.integers(2**32))
        random.seed(seed)
        np.random.seed(seed)
        balls = pt.get_rack(pt.GameType.EIGHTBALL, TABLE)
    finally:
        random.setstate(py_state)
        np.random.set_state(np_state)
    xy = np.zeros((16, 2))
    for ball_id, ball in balls.items():
        xy[BALL_INDEX[ball_id]] = ball.state.rvw[0][:2]
    for ids in (SOLIDS, STRIPES):
        idx = [BALL_INDEX[b] for b in ids]
        slots = xy[idx][np.lexsort((xy[idx][:, 0], xy[idx][:, 1]))]  # canonical order
        xy[idx] = slots[rng.permutation(len(ids))]
    return TableState(xy, np.zeros(16, dtype=bool), 0, groups, 0, **fields)
