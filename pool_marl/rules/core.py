"""What every ruleset shares: what the next shot allows (:class:`ShotConstraints`), the
judged outcome of a shot (:class:`ShotOutcome`, with the ruleset's own account of it in
:class:`ShotDetails`) and the :class:`Ruleset` protocol."""

from __future__ import annotations

from collections.abc import Mapping
from enum import StrEnum
from typing import Any, Protocol, runtime_checkable

import attrs
import numpy as np
from gymnasium import spaces

from pool_marl.action import Action
from pool_marl.physics import ShotEvents
from pool_marl.table_state import CUE, EIGHT, BallInHand, TableState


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
class Area:
    """A rectangle of cue-ball centres: ``x0 <= x <= x1`` and ``y0 <= y <= y1`` (m)."""

    x0: float = attrs.field(converter=float)
    x1: float = attrs.field(converter=float)
    y0: float = attrs.field(converter=float)
    y1: float = attrs.field(converter=float)

    def contains(self, xy: tuple[float, float]) -> bool:
        return self.x0 <= xy[0] <= self.x1 and self.y0 <= xy[1] <= self.y1


@attrs.frozen
class ShotConstraints:
    """What the next shot allows, as its ruleset says (:meth:`Ruleset.constraints`).

    Attributes:
        ball_in_hand: where the shooter may place the cue ball (``anywhere`` /
            ``kitchen``), or None: it shoots from where the cue ball stands.
        area: the rectangle the cue ball's centre may be placed in under ball in hand
            (balls in it are still in the way: :meth:`Ruleset.placement_problem`), else None.
        targets: the balls the shooter may legally contact first (what a planner aims at).
        call_required: the shot must name a pocket (``Action.pocket``).
        pockets: the pockets it may name (empty when no call is required).
        is_break: the shot is the opening break.
    """

    ball_in_hand: BallInHand | None
    area: Area | None
    targets: tuple[str, ...]
    call_required: bool = False
    pockets: tuple[str, ...] = ()
    is_break: bool = False


@runtime_checkable
class ShotDetails(Protocol):
    """A ruleset's own account of a judged shot, beyond :class:`ShotOutcome`'s shared
    fields (e.g. the standard rules' placement and break): the keys it adds to the
    shot's info and record."""

    def info(self, outcome: ShotOutcome) -> dict[str, Any]:
        """The ruleset's keys of ``outcome``'s info (plain JSON types)."""
        ...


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
        details: the ruleset's own account of the shot (:class:`ShotDetails`, e.g.
            the standard rules' ``StandardShot``), or None; :meth:`to_info` adds its keys.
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
    details: ShotDetails | None = None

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
        """The outcome in plain comparable types, for ``infos`` and JSON records: the
        shared keys, then the ruleset's (:attr:`details`; under ``standard`` rules
        ``placed``, ``placement_moved``, ``called``, ``groups``, ``ball_in_hand``,
        ``break``, ``truncated``: ``pool_marl.rules.standard.judge.StandardShot``).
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
        if self.details is not None:
            info.update(self.details.info(self))
        return info


@runtime_checkable
class Ruleset(Protocol):
    """A game of 8-ball: how it starts, what the next shot allows, where the cue ball
    may be placed, and the judge.

    The environment, the players and the evaluator talk to the rules only through this
    protocol (:func:`pool_marl.rules.get_ruleset` checks it), so a new ruleset plugs in
    without touching them. ``extended_observation``: the ruleset's states use
    ``ball_in_hand`` / ``break_shot`` (the observation then carries them).

    Placement (``placement_problem``, ``nearest_placement``, ``place_cue``,
    ``placement_grid``) is about the state's ball in hand: without it no placement is
    legal (a reason, an empty grid, ``ValueError`` naming ``action['cue']``).
    """

    name: str
    max_shots: int
    extended_observation: bool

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

    def constraints(self, state: TableState) -> ShotConstraints:
        """What the next shot from ``state`` allows: ball in hand and where, the legal
        first contacts, whether (and which) pocket must be called, the break."""
        ...

    def legal_targets(self, state: TableState) -> tuple[str, ...]:
        """Balls the shooter may legally contact first (``constraints(state).targets``)."""
        ...

    def placement_problem(self, state: TableState, xy: tuple[float, float]) -> str | None:
        """Why the cue ball may not be placed at ``xy``, or None if it may."""
        ...

    def nearest_placement(self, state: TableState, xy: tuple[float, float]) -> tuple[float, float]:
        """The legal placement nearest ``xy`` (``xy`` itself if legal); ``ValueError``
        if there is none."""
        ...

    def place_cue(self, state: TableState, xy: Any, *, clip: bool) -> TableState:
        """``state`` with the cue ball placed at ``xy`` (moved to the nearest legal
        point if ``clip``, else ``ValueError`` naming ``action['cue']``)."""
        ...

    def placement_grid(self, state: TableState, nx: int = 5, ny: int = 9) -> list[tuple[float, float]]:
        """Legal placements spread over the ball-in-hand area on an ``nx`` x ``ny``
        grid (the spots a planner searches); empty without ball in hand."""
        ...

    def judge(self, state: TableState, shot: ShotEvents) -> ShotOutcome:
        """Judge ``shot`` played from ``state``. Pure: same input, same outcome."""
        ...
