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
    ILLEGAL_BREAK = "illegal_break"
    """Standard rules: no object ball pocketed and fewer than four driven to a cushion."""
    BALL_OFF_TABLE = "ball_off_table"
    """Standard rules: a ball came to rest off the table (on a rail, or outside it)."""
    KITCHEN_CONTACT = "kitchen_contact"
    """Standard rules: with ball in hand in the kitchen, the cue ball first touched a
    ball behind the head string before crossing it."""
    SIM_ERROR = "sim_error"
    """pooltool raised while simulating the shot (the shot is void, see the ruleset)."""


class EndReason(StrEnum):
    """How a game ended."""

    EIGHT_LEGAL = "eight_legal"
    EIGHT_EARLY = "eight_early"
    CUE_AND_EIGHT = "cue_and_eight"
    EIGHT_WRONG_POCKET = "eight_wrong_pocket"
    EIGHT_FOUL = "eight_foul"
    """Standard rules: the 8 pocketed on a shot with a foul (other than a scratch)."""
    EIGHT_OFF_TABLE = "eight_off_table"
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
        truncated: the game was cut off without a result (standard rules' shot limit).
        was_break: the shot was the opening break (standard rules).
        placed: where the cue ball was placed under ball in hand, else None.
        extended: judged by a ruleset with ball in hand, an open table and a called 8
            (``standard``): :meth:`to_info` adds their keys.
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
    truncated: bool = False
    was_break: bool = False
    placed: tuple[float, float] | None = None
    extended: bool = False

    @property
    def foul(self) -> Foul | None:
        """The decisive foul (the first in rule order), or None."""
        return self.fouls[0] if self.fouls else None

    @property
    def done(self) -> bool:
        return self.end is not None

    @property
    def draw(self) -> bool:
        return self.end is not None and self.winner is None and not self.truncated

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
        """The outcome in plain comparable types, for ``infos`` and JSON records.

        An ``extended`` outcome (``standard`` rules) adds ``placed`` (the cue ball as
        placed, or None), ``placement_moved`` (``env()`` moved an illegal placement to
        the nearest legal point; the asked one is ``action["cue"]``), ``called`` (the called pocket, or None), ``groups`` (each
        seat's group after the shot, None while open), ``ball_in_hand`` (what the next
        shooter has, or None), ``break`` (the shot was a break) and ``truncated``.
        """
        info = {
            "shooter": self.shooter,
            "action": self.shot.action.to_dict(),
            "requested": None if self.shot.requested is None else self.shot.requested.to_dict(),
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
        if self.extended:
            nxt = self.next_state
            info.update(
                placed=None if self.placed is None else [float(v) for v in self.placed],
                placement_moved=self.placed is not None and self.shot.action.cue is not None
                and tuple(self.shot.action.cue) != tuple(self.placed),
                called=self.shot.action.pocket,
                **{"break": self.was_break},
                groups=[None if g is None else str(g) for g in nxt.groups],
                ball_in_hand=None if nxt.ball_in_hand is None else str(nxt.ball_in_hand),
                truncated=self.truncated,
            )
        return info


@runtime_checkable
class Ruleset(Protocol):
    """A game of 8-ball: how it starts, what a shooter may aim at, and the judge.

    The environment talks to the rules only through this protocol, so a new ruleset
    (e.g. ``standard``, with an open table, ball in hand and a called pocket in a
    ``Dict`` action) plugs in without touching it. A ruleset whose states use
    ``ball_in_hand`` / ``break_shot`` sets ``extended_observation = True`` (the
    observation then carries them).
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
