"""The standard rules' judge: what the shooter may aim at, and what a shot meant.

:func:`judge` decides, in this order:

1. a void shot (pooltool raised): foul ``sim_error``, table restored, the opponent has
   ball in hand (on the break: the opponent breaks the same rack).
2. the fouls: scratch (``cue_pocketed``), a ball off the table, and then on the break
   an illegal break (no object ball pocketed and fewer than four object balls to a
   cushion); after the break no contact, a wrong first ball (the 8 first on an open
   table; not the own group, or the 8 once the group is cleared), with ball in hand in
   the kitchen a first ball behind the head string before the cue ball crossed it
   (``kitchen_contact``), and no ball pocketed or to a cushion after the contact
   (``no_rail``).
3. the 8: on the break it is spotted (not a loss). After the break the shooter loses
   when it pockets the 8 or drives it off the table before its group was cleared, with
   any foul, or in a pocket other than the called one; else it wins.
4. an illegal break: the same rack, the opponent breaks (ball in hand in the kitchen).
5. otherwise the balls stay where they stopped; pocketed object balls stay down (fouls
   included), and so do object balls driven off the table (the 8 on the break is
   spotted). On an open table the first legal pot after the break gives the shooter
   the group of the first ball that dropped. The shooter keeps the table after a
   legal shot that pockets a ball of its group (on an open table, any object ball; on
   the break, any ball). After a foul the opponent has ball in hand: in the kitchen
   after a foul on the break, else anywhere.

Every shot counts; the ``max_shots``-th shot without a result ends the game as a
truncation (no winner).
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np

from pool_marl.physics import ShotEvents
from pool_marl.rules.core import EndReason, Foul, ShotOutcome
from pool_marl.rules.standard.placement import SURFACE
from pool_marl.table_state import (
    BALL_IDS, BALL_INDEX, CUE, EIGHT, FOOT_SPOT, HEAD_STRING, SOLIDS, STRIPES, TABLE, BallInHand, Group, R,
    TableState,
)

_JAWS = tuple((p.center[0], p.center[1], p.radius + 2 * R) for p in TABLE.pockets.values())
"""A ball resting beyond the cloth (past a cushion's nose line) is in a pocket's jaws,
on the table, only this near its pocket's centre (x, y, reach); anywhere else beyond
the cloth it rests on a rail or off the table."""


@attrs.frozen
class StandardShot:
    """The standard rules' account of a shot beyond the shared outcome.

    Attributes:
        placed: where the cue ball was placed under ball in hand, else None.
        was_break: the shot was the opening break.
    """

    placed: tuple[float, float] | None = None
    was_break: bool = False

    def info(self, outcome: ShotOutcome) -> dict[str, Any]:
        """``placed`` (the cue ball as placed, or None), ``placement_moved`` (``env()``
        moved an illegal placement to the nearest legal point; the asked one is
        ``action["cue"]``), ``called`` (the called pocket, or None), ``break``,
        ``groups`` (each seat's group after the shot, None while open), ``ball_in_hand``
        (what the next shooter has, or None) and ``truncated``."""
        nxt, cue = outcome.next_state, outcome.shot.action.cue
        return {
            "placed": None if self.placed is None else [float(v) for v in self.placed],
            "placement_moved": self.placed is not None and cue is not None and tuple(cue) != tuple(self.placed),
            "called": outcome.shot.action.pocket,
            "break": self.was_break,
            "groups": [None if g is None else str(g) for g in nxt.groups],
            "ball_in_hand": None if nxt.ball_in_hand is None else str(nxt.ball_in_hand),
            "truncated": outcome.truncated,
        }


def group_of_ball(ball: str) -> Group | None:
    return Group.SOLID if ball in SOLIDS else Group.STRIPE if ball in STRIPES else None


def on_eight(state: TableState) -> bool:
    """The shooter plays the 8 (its group cleared before the shot): it calls a pocket."""
    return not state.break_shot and state.is_cleared(state.shooter)


def legal_targets(state: TableState) -> tuple[str, ...]:
    """Balls the shooter may contact first: any object ball on the break; any solid or
    stripe on an open table; its own group; the 8 once that is cleared."""
    on = [b for b in state.balls_on_table() if b != CUE]
    if state.break_shot:
        return tuple(on)
    group = state.groups[state.shooter]
    if group is None:
        open_ = tuple(b for b in on if b != EIGHT)
        return open_ or ((EIGHT,) if EIGHT in on else ())
    return state.remaining(group) or (EIGHT,)


def judge(state: TableState, shot: ShotEvents, max_shots: int) -> ShotOutcome:
    """Judge ``shot`` played from ``state`` (see the module docstring)."""
    me = state.shooter
    breaking = state.break_shot
    new = shot.pocketed_ids
    objs = tuple(b for b in new if b != CUE)
    off = () if shot.error else _off_table(shot.final)
    first = shot.first_contact
    eight_on = on_eight(state)
    placed = state.position(CUE) if state.ball_in_hand is not None else None

    fouls: list[Foul] = []
    if shot.error is not None:
        fouls.append(Foul.SIM_ERROR)
    else:
        if CUE in new:
            fouls.append(Foul.CUE_POCKETED)
        if off:
            fouls.append(Foul.BALL_OFF_TABLE)
        if breaking:
            rails = {b for b, _ in shot.cushions if b != CUE}
            if not objs and len(rails) < 4:
                fouls.append(Foul.ILLEGAL_BREAK)
        elif first is None:
            fouls.append(Foul.NO_CONTACT)
        else:
            if first not in legal_targets(state):
                fouls.append(Foul.WRONG_FIRST_CONTACT)
            if (state.ball_in_hand is BallInHand.KITCHEN and state.xy[BALL_INDEX[first], 1] < HEAD_STRING
                    and not _crossed_head_string(shot.cue_path)):
                fouls.append(Foul.KITCHEN_CONTACT)
            t0 = shot.first_contact_time or 0.0
            if not objs and not any(t >= t0 for _, t in shot.cushions):
                fouls.append(Foul.NO_RAIL)

    end, winner = None, None
    eight_gone = EIGHT in objs or EIGHT in off
    if eight_gone and not breaking and shot.error is None:
        if EIGHT in off:
            end = EndReason.EIGHT_OFF_TABLE
        elif not eight_on:
            end = EndReason.EIGHT_EARLY
        elif fouls:
            end = EndReason.CUE_AND_EIGHT if CUE in new else EndReason.EIGHT_FOUL
        elif dict((b, p) for b, p, _ in shot.pocketed)[EIGHT] != shot.action.pocket:
            end = EndReason.EIGHT_WRONG_POCKET
        else:
            end = EndReason.EIGHT_LEGAL
        winner = me if end is EndReason.EIGHT_LEGAL else 1 - me

    count = state.shot_count + 1
    groups = state.groups
    if Foul.SIM_ERROR in fouls or Foul.ILLEGAL_BREAK in fouls:
        # Void shot / illegal break: the table as it was, the opponent shoots
        # (breaks the same rack after an illegal break or a void break).
        nxt = state.replace(shooter=1 - me, shot_count=count,
                            ball_in_hand=BallInHand.KITCHEN if breaking else BallInHand.ANYWHERE)
        own = opp = ()
    else:
        # WPA: object balls driven off the table stay off (as if pocketed), the 8
        # on the break is the one ball spotted; a cue ball off the table is in hand.
        final = _remove(shot.final, [b for b in off if b != EIGHT or not breaking])
        if breaking and eight_gone:
            final = _spot(final, [EIGHT])
        mine = groups[me]
        if mine is None and not breaking and not fouls and any(b != EIGHT for b in objs):
            mine = group_of_ball(next(b for b in objs if b != EIGHT))
            groups = (mine, mine.other) if me == 0 else (mine.other, mine)
        if mine is None:  # still open: any object ball a legal shot drops is the shooter's
            own, opp = (() if fouls else tuple(b for b in objs if b != EIGHT)), ()
        else:
            own = tuple(b for b in objs if b in mine.balls)
            opp = tuple(b for b in objs if b in mine.other.balls)
        keeps = not fouls and (bool(objs) if breaking else bool(own))
        in_hand = None if not fouls else BallInHand.KITCHEN if breaking else BallInHand.ANYWHERE
        nxt = final.replace(shooter=me if keeps else 1 - me, groups=groups, shot_count=count,
                            ball_in_hand=in_hand, break_shot=False)
    truncated = end is None and count >= max_shots
    if truncated:
        end = EndReason.SHOT_LIMIT
    return ShotOutcome(me, shot, tuple(fouls), own, opp, eight_on, nxt, end, winner,
                       truncated=truncated, details=StandardShot(placed, breaking))


def _on_table(x: float, y: float) -> bool:
    """A resting centre on the cloth, or in a pocket's jaws (see :data:`_JAWS`); NaN: off."""
    if 0.0 <= x <= TABLE.w and 0.0 <= y <= TABLE.l:
        return True
    return any(math.hypot(x - cx, y - cy) <= reach for cx, cy, reach in _JAWS)


def _off_table(state: TableState) -> tuple[str, ...]:
    """Balls not pocketed that rest off the table: on a rail, outside it, or nowhere."""
    return tuple(b for b, (x, y), off in zip(BALL_IDS, state.xy.tolist(), state.pocketed.tolist())
                 if not off and not _on_table(x, y))


def _crossed_head_string(path: tuple[tuple[float, float], ...]) -> bool:
    """The cue ball went past the head string (towards the foot) on ``path``."""
    return any(y > HEAD_STRING for _, y in path)


def _remove(state: TableState, balls: list[str]) -> TableState:
    """``state`` with ``balls`` taken off the table (their rows pocketed)."""
    if not balls:
        return state
    pos, pk = state.xy.copy(), state.pocketed.copy()
    for b in balls:
        pos[BALL_INDEX[b]], pk[BALL_INDEX[b]] = 0.0, True
    return state.replace(xy=pos, pocketed=pk)


def spot_point(state: TableState, ball: str) -> tuple[float, float]:
    """Where ``ball`` is spotted: the foot spot, else the nearest free point on the long
    axis behind it (towards the foot rail), else in front of it."""
    others = np.array([state.xy[BALL_INDEX[b]] for b in state.balls_on_table() if b != ball]).reshape(-1, 2)
    x, y0 = FOOT_SPOT
    step = R / 50
    behind = np.arange(y0, SURFACE[1][1], step)
    ahead = np.arange(y0 - step, SURFACE[1][0], -step)
    for y in np.concatenate([behind, ahead]):
        if not len(others) or np.hypot(others[:, 0] - x, others[:, 1] - y).min() > 2 * R:
            return float(x), float(y)
    raise ValueError(f"no free point on the long axis to spot ball {ball!r}")


def _spot(state: TableState, balls: list[str]) -> TableState:
    """``state`` with ``balls`` spotted, one after the other."""
    for b in dict.fromkeys(balls):
        i = BALL_INDEX[b]
        pos, pk = state.xy.copy(), state.pocketed.copy()
        pk[i] = True  # not in the way of its own spot
        state = state.with_balls(pos, pk)
        pos[i], pk[i] = spot_point(state, b), False
        state = state.with_balls(pos, pk)
    return state
