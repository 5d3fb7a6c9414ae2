"""The classroom (SJTU AI3603) 8-ball ruleset the seed paper's numbers come from.

The rules, numbered as in ``shared/docs/classroom-rules.md``; :meth:`Classroom.judge`
applies them in this order:

1. cue and 8 both pocketed: the shooter loses.
2. cue pocketed: foul, table restored, turn passes.
3. 8 pocketed: the shooter wins if its group was cleared before the shot, else loses.
4. no first contact: foul, table restored, turn passes.
5. first contact not a legal target: foul, table restored, turn passes.
6. nothing pocketed and neither the cue ball nor the first-contact ball touched a
   cushion: foul ("no pocket, no rail"), table restored, turn passes.
7. nothing pocketed otherwise: balls stay, turn passes.
8. something pocketed: balls stay; the shooter keeps the table if any own-group ball
   dropped, else the turn passes.

Every shot counts towards the limit; after the 60th shot the seat with fewer own-group
balls left wins (equal: a draw). Groups are fixed at reset; there is no ball in hand.

Simulation failures (this project's addition, the course never defined them): a shot
whose pooltool simulation raises is void: foul ``sim_error``, table restored, turn
passes, it counts as a shot. A shot that reaches the ``max_events`` cap is judged
normally from where pooltool stopped the balls (``capped`` in the shot's info).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np
from gymnasium import spaces

from pool_marl.action import HIGH, LOW, Action, check_bounds, strike_values
from pool_marl.action import clip as clip_action
from pool_marl.physics import ShotEvents
from pool_marl.rules.core import EndReason, Foul, ShotConstraints, ShotOutcome
from pool_marl.table_state import CUE, EIGHT, Group, TableState, rack

MAX_SHOTS = 60
NO_BALL_IN_HAND = "the shooter does not have ball in hand (the classroom rules have none)"


def groups_for(group: str | Group) -> tuple[Group, Group]:
    """Both seats' groups from seat 0's (``'solid'`` or ``'stripe'``)."""
    try:
        g = Group(str(group))
    except ValueError:
        raise ValueError(f"group must be 'solid' or 'stripe', got {group!r}") from None
    return (g, g.other)


@attrs.frozen
class Classroom:
    """The classroom ruleset (see the module docstring).

    Attributes:
        max_shots: shots in a game before the shot-limit result (60).
    """

    max_shots: int = MAX_SHOTS
    name: str = "classroom"
    extended_observation: bool = False

    def initial_state(self, rng: np.random.Generator, options: Mapping[str, Any]) -> TableState:
        groups = groups_for(options.get("group", options.get("target_ball", "solid")))
        layout = options.get("layout")
        if layout is None:
            return rack(rng, groups=groups, rules=self.name)
        if not isinstance(layout, Mapping):
            raise ValueError(f"layout must map ball ids to (x, y), got {type(layout).__name__}")
        return TableState.from_layout(layout, groups=groups, rules=self.name)

    def action_space(self) -> spaces.Box:
        return spaces.Box(LOW, HIGH, dtype=np.float64)

    def prepare(self, state: TableState, action: Any, *, clip: bool) -> tuple[TableState, Action]:
        values = strike_values(action)
        if clip:
            return state, Action(*clip_action(values))
        check_bounds(values)
        return state, Action(*values)

    def constraints(self, state: TableState) -> ShotConstraints:
        """No ball in hand, no call, no break rule: only :meth:`legal_targets`."""
        return ShotConstraints(None, None, self.legal_targets(state))

    def legal_targets(self, state: TableState) -> tuple[str, ...]:
        """The shooter's remaining group balls; only the 8 once they are cleared."""
        if state.is_cleared(state.shooter):
            return (EIGHT,)
        return state.remaining(state.groups[state.shooter])

    # -- placement: the cue ball is never in hand ----------------------------------------
    def placement_problem(self, state: TableState, xy: tuple[float, float]) -> str | None:
        return NO_BALL_IN_HAND

    def nearest_placement(self, state: TableState, xy: tuple[float, float]) -> tuple[float, float]:
        raise ValueError(f"action['cue']: {NO_BALL_IN_HAND}")

    def place_cue(self, state: TableState, xy: Any, *, clip: bool) -> TableState:
        raise ValueError(f"action['cue']: {NO_BALL_IN_HAND}")

    def placement_grid(self, state: TableState, nx: int = 5, ny: int = 9) -> list[tuple[float, float]]:
        return []

    def judge(self, state: TableState, shot: ShotEvents) -> ShotOutcome:
        me = state.shooter
        mine, theirs = state.groups[me], state.groups[1 - me]
        new = shot.pocketed_ids
        own = tuple(b for b in new if mine and b in mine.balls)
        opp = tuple(b for b in new if theirs and b in theirs.balls)
        on_eight = state.is_cleared(me)
        first = shot.first_contact

        fouls: list[Foul] = []
        if shot.error is not None:
            fouls.append(Foul.SIM_ERROR)
        else:
            if CUE in new:
                fouls.append(Foul.CUE_POCKETED)
            if first is None:
                fouls.append(Foul.NO_CONTACT)
            else:
                if first not in self.legal_targets(state):
                    fouls.append(Foul.WRONG_FIRST_CONTACT)
                if not new and not (shot.touched_cushion(CUE) or shot.touched_cushion(first)):
                    fouls.append(Foul.NO_RAIL)

        end, winner = None, None
        if CUE in new and EIGHT in new:  # rule 1
            end, winner = EndReason.CUE_AND_EIGHT, 1 - me
        elif EIGHT in new and CUE not in new:  # rule 3
            end = EndReason.EIGHT_LEGAL if on_eight else EndReason.EIGHT_EARLY
            winner = me if on_eight else 1 - me

        count = state.shot_count + 1
        if fouls:  # rules 2, 4, 5, 6 (and a void shot): restore, pass
            nxt = state.replace(shooter=1 - me, shot_count=count)
        else:  # rules 7, 8
            nxt = shot.final.replace(shooter=me if own else 1 - me, shot_count=count)
        if end is None and count >= self.max_shots:
            end = EndReason.SHOT_LIMIT
            left = [len(nxt.remaining(g)) for g in nxt.groups]
            winner = None if left[0] == left[1] else int(np.argmin(left))
        return ShotOutcome(me, shot, tuple(fouls), own, opp, on_eight, nxt, end, winner)

