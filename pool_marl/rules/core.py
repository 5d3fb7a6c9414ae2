"""What every ruleset shares: the judged outcome of a shot and the Ruleset protocol."""

from __future__ import annotations

from collections.abc import Mapping
from enum import StrEnum
from typing import Any, Protocol, runtime_checkable

import attrs
import numpy as np
from gymnasium import spaces

from pool_marl.action import Action
from pool_marl.physics import ShotEvents
from pool_marl.table_state import CUE, EIGHT, TableState


class Foul(StrEnum):
    """Every foul kind a ruleset can call."""

    CUE_POCKETED = "cue_pocketed"
    NO_CONTACT = "no_contact"
    WRONG_FIRST_CONTACT = "wrong_first_contact"
    NO_RAIL = "no_rail"
    SIM_ERROR = "sim_error"
    """pooltool raised while simulating the shot (the shot is void, see the ruleset)."""


class EndReason(StrEnum):
    """How a game ended."""

    EIGHT_LEGAL = "eight_legal"
    EIGHT_EARLY = "eight_early"
    CUE_AND_EIGHT = "cue_and_eight"
    SHOT_LIMIT = "shot_limit"
    FORFEIT = "forfeit"
    """Not a ruleset outcome: a player's policy failed (set by the evaluator)."""


@attrs.frozen
class ShotOutcome:
    """A judged shot. The one answer to "what did this shot mean?", used by the
    environment, every agent's look-ahead and the evaluator.

    Attributes:
        shooter: the seat that shot.
        shot: the physical events of the shot.
        fouls: every foul the shot committed, in rule order (empty if legal). A game
            ending shot may list fouls too (e.g. the 8 pocketed after a wrong contact).
        own_pocketed: the shooter's group balls pocketed by the shot.
        opponent_pocketed: the opponent's group balls pocketed by the shot.
        was_on_eight: the shooter's group was cleared before the shot.
        next_state: the table and turn after the shot (restored on a foul).
        end: why the game ended, or None if it goes on.
        winner: the winning seat, or None (game goes on, or a draw).
    """

    shooter: int
    shot: ShotEvents
    fouls: tuple[Foul, ...]
    own_pocketed: tuple[str, ...]
    opponent_pocketed: tuple[str, ...]
    was_on_eight: bool
    next_state: TableState
    end: EndReason | None = None
    winner: int | None = None

    @property
    def foul(self) -> Foul | None:
        """The decisive foul (the first in rule order), or None."""
        return self.fouls[0] if self.fouls else None

    @property
    def done(self) -> bool:
        return self.end is not None

    @property
    def draw(self) -> bool:
        return self.end is not None and self.winner is None

    @property
    def keeps_turn(self) -> bool:
        return not self.done and self.next_state.shooter == self.shooter

    @property
    def cue_pocketed(self) -> bool:
        return CUE in self.shot.pocketed_ids

    @property
    def eight_pocketed(self) -> bool:
        return EIGHT in self.shot.pocketed_ids

    def to_info(self) -> dict[str, Any]:
        """The outcome in plain comparable types, for ``infos`` and JSON records."""
        return {
            "shooter": self.shooter,
            "action": self.shot.action.to_dict(),
            "first_contact": self.shot.first_contact,
            "pocketed": [[b, p] for b, p, _ in self.shot.pocketed],
            "own_pocketed": list(self.own_pocketed),
            "opponent_pocketed": list(self.opponent_pocketed),
            "cushion_balls": sorted({b for b, _ in self.shot.cushions}),
            "fouls": [str(f) for f in self.fouls],
            "keeps_turn": self.keeps_turn,
            "end": None if self.end is None else str(self.end),
            "winner": self.winner,
            "shot_count": self.next_state.shot_count,
            "n_events": self.shot.n_events,
            "capped": self.shot.capped,
            "error": self.shot.error,
        }


@runtime_checkable
class Ruleset(Protocol):
    """A game of 8-ball: how it starts, what a shooter may aim at, and the judge.

    The environment talks to the rules only through this protocol, so a new ruleset
    (e.g. ``standard``, with an open table, ball in hand and a called pocket in a
    ``Dict`` action) plugs in without touching it.
    """

    name: str
    max_shots: int

    def initial_state(self, rng: np.random.Generator, options: Mapping[str, Any]) -> TableState:
        """The table at the start of a game (rack or ``options['layout']``)."""
        ...

    def action_space(self) -> spaces.Space:
        """The action space a player acts in."""
        ...

    def prepare(self, state: TableState, action: Any, *, clip: bool) -> tuple[TableState, Action]:
        """Validate an action and turn it into the state to shoot from and the
        strike itself. Raises ``ValueError`` (naming the field) on a bad action;
        out-of-range values raise unless ``clip``."""
        ...

    def legal_targets(self, state: TableState) -> tuple[str, ...]:
        """Balls the shooter may legally contact first (what a planner aims at)."""
        ...

    def judge(self, state: TableState, shot: ShotEvents) -> ShotOutcome:
        """Judge ``shot`` played from ``state``. Pure: same input, same outcome."""
        ...
