"""The course's match rotation: who breaks, which group, which seed, for every game.

Game ``i`` of a match between agents 0 and 1: agent ``i % 2`` sits in seat A
(``player_0``, the breaker); seat A owns the solids for ``i % 4`` in {0, 1} and the
stripes for {2, 3}. So in every 4 games each agent breaks twice, trails twice, owns the
solids twice and the stripes twice. Game ``i``'s seed is
``derive_seed(match_seed, i)``, so any single game can be replayed alone.
"""

from __future__ import annotations

import attrs

from pool_marl.seeding import derive_seed
from pool_marl.table_state import SEATS


@attrs.frozen
class GameSlot:
    """One game of a match, before it is played.

    Attributes:
        index: the game's index in the match (0-based).
        seed: the game seed (``derive_seed(match_seed, index)``).
        breaker: which agent (0 or 1) sits in seat A (``player_0``) and breaks.
        group: seat A's group, ``"solid"`` or ``"stripe"``.
    """

    index: int
    seed: int
    breaker: int
    group: str

    @property
    def seat_of(self) -> tuple[str, str]:
        """The seat of agent 0 and of agent 1."""
        return (SEATS[0], SEATS[1]) if self.breaker == 0 else (SEATS[1], SEATS[0])

    def agent_in(self, seat: str) -> int:
        """Which agent (0 or 1) sits in ``seat``."""
        return self.seat_of.index(seat)


def slot(match_seed: int, index: int) -> GameSlot:
    """Game ``index`` of the match seeded ``match_seed``."""
    return GameSlot(
        index=index,
        seed=derive_seed(match_seed, index),
        breaker=index % 2,
        group="solid" if index % 4 in (0, 1) else "stripe",
    )


def check_games(games: int) -> None:
    """``games`` must be a positive multiple of 4 (the rotation)."""
    if isinstance(games, bool) or not isinstance(games, int) or games <= 0 or games % 4:
        raise ValueError(f"games: a match is a positive multiple of 4 games (the rotation), got {games!r}")


def rotation(match_seed: int, games: int) -> list[GameSlot]:
    """Every game of a ``games``-game match (a positive multiple of 4).

    A match builds its games one at a time with :func:`slot` instead (so a huge match
    starts at once); this list is for inspecting a schedule.
    """
    check_games(games)
    return [slot(match_seed, i) for i in range(games)]
