"""Standard 8-ball (WPA World Standardized Rules, as a simulator can play them).

The rules are ``shared/docs/standard-rules.md``; where that page is silent this module
follows the WPA rules, and ``docs/standard-rules.md`` writes each reading down.
:meth:`Standard.judge` decides, in this order:

1. a void shot (pooltool raised): foul ``sim_error``, table restored, the opponent has
   ball in hand (on the break: the opponent breaks the same rack).
2. the fouls: scratch (``cue_pocketed``), a ball off the table, and then on the break
   an illegal break (no object ball pocketed and fewer than four object balls to a
   cushion); after the break no contact, a wrong first ball (the 8 first on an open
   table; not the own group, or the 8 once the group is cleared) and no ball pocketed
   or to a cushion after the contact (``no_rail``).
3. the 8: on the break it is spotted (not a loss). After the break the shooter loses
   when it pockets the 8 or drives it off the table before its group was cleared, with
   any foul, or in a pocket other than the called one; else it wins.
4. an illegal break: the same rack, the opponent breaks (ball in hand in the kitchen).
5. otherwise the balls stay where they stopped, pocketed object balls stay down (fouls
   included), a ball driven off the table is spotted. On an open table the first legal
   pot after the break gives the shooter the group of the first ball that dropped.
   The shooter keeps the table after a legal shot that pockets a ball of its group
   (on an open table, any object ball; on the break, any ball). After a foul the
   opponent has ball in hand: in the kitchen after a foul on the break, else anywhere.

Every shot counts; the 200th shot without a result ends the game as a truncation (no
winner). The action is a ``Dict`` (:meth:`Standard.action_space`): the five numbers,
the cue ball placement (read only under ball in hand) and the called pocket (read only
when shooting the 8).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from pool_marl.action import HIGH, LOW, Action, check_bounds, parse_action, parse_point
from pool_marl.action import clip as clip_action
from pool_marl.physics import ShotEvents
from pool_marl.rules.core import EndReason, Foul, ShotOutcome
from pool_marl.table_state import (
    BALL_IDS, BALL_INDEX, CUE, CUSHION_GAP, EIGHT, FOOT_SPOT, HEAD_STRING, POCKET_IDS, SOLIDS, STRIPES, TABLE,
    BallInHand, Group, R, TableState, rack,
)

MAX_SHOTS = 200
KEYS = ("shot", "cue", "pocket")
"""The ``Dict`` action's keys."""
SURFACE = ((R + CUSHION_GAP, TABLE.w - R - CUSHION_GAP), (R + CUSHION_GAP, TABLE.l - R - CUSHION_GAP))
"""Where a cue ball's centre may be placed: (x range, y range)."""
_GAP = 1e-6
"""The nearest legal placement keeps this much (m) between the cue and a ball."""
_JAWS = tuple((p.center[0], p.center[1], p.radius + 2 * R) for p in TABLE.pockets.values())
"""A ball resting beyond the cloth (past a cushion's nose line) is in a pocket's jaws,
on the table, only this near its pocket's centre (x, y, reach); anywhere else beyond
the cloth it rests on a rail or off the table."""


def group_of_ball(ball: str) -> Group | None:
    return Group.SOLID if ball in SOLIDS else Group.STRIPE if ball in STRIPES else None


def _area(kitchen: bool) -> tuple[tuple[float, float], tuple[float, float]]:
    (x0, x1), (y0, y1) = SURFACE
    return (x0, x1), (y0, HEAD_STRING if kitchen else y1)


@attrs.frozen
class Standard:
    """Standard (WPA-style) 8-ball (see the module docstring).

    Attributes:
        max_shots: shots after which a game without a result is truncated (200).
    """

    max_shots: int = MAX_SHOTS
    name: str = "standard"
    extended_observation: bool = True

    # -- the game's start ------------------------------------------------------------
    def initial_state(self, rng: np.random.Generator, options: Mapping[str, Any]) -> TableState:
        """The rack, an open table, player_0 to break with the cue ball in hand in the
        kitchen (the cue's row holds where the rack put it until it is placed).

        ``options['layout']`` instead starts from a position (an open table, no break;
        ``options['ball_in_hand']`` ``"anywhere"`` / ``"kitchen"`` gives player_0 ball
        in hand). The classroom's ``group`` option is ignored: groups are decided by play.
        """
        layout = options.get("layout")
        if layout is None:
            return rack(rng, groups=(None, None), ball_in_hand=BallInHand.KITCHEN, break_shot=True, rules=self.name)
        if not isinstance(layout, Mapping):
            raise ValueError(f"layout must map ball ids to (x, y), got {type(layout).__name__}")
        in_hand = options.get("ball_in_hand")
        try:
            in_hand = None if in_hand is None else BallInHand(in_hand)
        except ValueError:
            raise ValueError(f"ball_in_hand must be 'anywhere' or 'kitchen', got {in_hand!r}") from None
        return TableState.from_layout(layout, groups=(None, None), ball_in_hand=in_hand, rules=self.name)

    # -- the action ------------------------------------------------------------------
    def action_space(self) -> spaces.Dict:
        (x0, x1), (y0, y1) = SURFACE
        return spaces.Dict({
            "shot": spaces.Box(LOW, HIGH, dtype=np.float64),
            "cue": spaces.Box(np.array([x0, y0]), np.array([x1, y1]), dtype=np.float64),
            "pocket": spaces.Discrete(len(POCKET_IDS)),
        })

    def parse(self, action: Any) -> Action:
        """An :class:`Action` from a ``Dict`` action (``shot`` required, ``cue`` and
        ``pocket`` optional; ``pocket`` an index into ``POCKET_IDS`` or an id), an
        :class:`Action`, or five numbers. Raises ``ValueError`` naming the field."""
        if isinstance(action, Action):
            arr = parse_action(action)
            cue, pocket = action.cue, action.pocket
            if cue is not None:
                cue = parse_point(cue, "action.cue")
        elif isinstance(action, Mapping):
            unknown = [k for k in action if k not in KEYS]
            if unknown:
                raise ValueError(f"action: unknown keys {unknown} (use {KEYS})")
            if "shot" not in action:
                raise ValueError(f"action['shot']: missing (the five numbers V0, phi, theta, a, b)")
            arr = parse_action(action["shot"], "action['shot']")
            cue = action.get("cue")
            cue = None if cue is None else parse_point(cue, "action['cue']")
            pocket = action.get("pocket")
        else:
            arr, cue, pocket = parse_action(action), None, None
        return Action(*arr.tolist(), cue=cue, pocket=_pocket_id(pocket))

    def prepare(self, state: TableState, action: Any, *, clip: bool) -> tuple[TableState, Action]:
        """Validate the action; place the cue ball under ball in hand. The returned
        state has the cue at its placement (``ball_in_hand`` kept, to mark the shot);
        the returned action keeps the placement as asked and the call (on the 8 only).

        Raises:
            ValueError: a bad field (named); out-of-range shot numbers or an illegal
                placement unless ``clip`` (then clipped / moved to the nearest legal
                point); a missing placement under ball in hand or call on the 8.
        """
        asked = self.parse(action)
        arr = asked.to_array()
        if clip:
            arr = clip_action(arr)
        else:
            check_bounds(arr)
        cue, pocket = None, None
        if state.ball_in_hand is not None:
            if asked.cue is None:
                raise ValueError(f"action['cue']: missing; ball in hand ({state.ball_in_hand}), place the cue ball (x, y)")
            cue = asked.cue
            state = self._place(state, cue, clip)
        if self.on_eight(state):
            if asked.pocket is None:
                raise ValueError(f"action['pocket']: missing; shooting the 8, call a pocket {POCKET_IDS}")
            pocket = asked.pocket
        return state, Action(*arr.tolist(), cue=cue, pocket=pocket)

    # -- ball in hand ----------------------------------------------------------------
    def placement_problem(self, state: TableState, xy: tuple[float, float]) -> str | None:
        """Why the cue ball may not be placed at ``xy`` under ``state``'s ball in hand,
        or None if it may."""
        kitchen = state.ball_in_hand is BallInHand.KITCHEN
        (x0, x1), (y0, y1) = _area(kitchen)
        x, y = xy
        if not (SURFACE[0][0] <= x <= SURFACE[0][1] and SURFACE[1][0] <= y <= SURFACE[1][1]):
            return (f"off the playing surface (x in [{x0:.4f}, {x1:.4f}], "
                    f"y in [{SURFACE[1][0]:.4f}, {SURFACE[1][1]:.4f}]: the centre at least R + 1 mm "
                    "from every cushion)")
        if kitchen and y > y1:
            return f"outside the kitchen (y <= {y1:.4f}, the head string)"
        reach = 2 * R * (1 + 1e-9)  # only a ball this close on both axes can touch
        pocketed = state.pocketed.tolist()
        if not any(abs(bx - x) <= reach and abs(by - y) <= reach
                   for (bx, by), off in zip(state.xy.tolist()[1:], pocketed[1:]) if not off):  # row 0: the cue
            return None
        idx, centres = _obstacles(state)
        d = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
        if len(d) and d.min() <= 2 * R:
            ball = BALL_IDS[idx[int(np.argmin(d))]]
            return f"touches ball {ball!r} (centres {d.min():.4f} m apart, <= 2R)"
        return None

    def nearest_placement(self, state: TableState, xy: tuple[float, float]) -> tuple[float, float]:
        """The legal placement nearest ``xy`` (``xy`` itself if legal)."""
        p = np.asarray(xy, dtype=np.float64)
        if self.placement_problem(state, (float(p[0]), float(p[1]))) is None:
            return float(p[0]), float(p[1])
        (x0, x1), (y0, y1) = _area(state.ball_in_hand is BallInHand.KITCHEN)
        cands = [np.clip(p, (x0, y0), (x1, y1))]
        if self.placement_problem(state, (float(cands[0][0]), float(cands[0][1]))) is None:
            return float(cands[0][0]), float(cands[0][1])  # the area's point nearest p is free
        centres = _obstacles(state)[1]
        rho = 2 * R + _GAP
        cands += [np.array(c) for c in itertools.product((x0, x1), (y0, y1))]
        cands += [np.array([x0, np.clip(p[1], y0, y1)]), np.array([x1, np.clip(p[1], y0, y1)]),
                  np.array([np.clip(p[0], x0, x1), y0]), np.array([np.clip(p[0], x0, x1), y1])]
        # Each ball's point nearest p (its disc's edge on the line to p), all at once.
        u = p - centres
        n = np.array([math.hypot(*v) for v in u])
        unit = np.where((n > 0)[:, None], u / np.where(n > 0, n, 1.0)[:, None], np.array([1.0, 0.0]))
        rim = centres + rho * unit
        reach = rho * (1 + 1e-9)  # a cheap test first: only balls this close to an edge meet it
        for c, r in zip(centres, rim):
            cands.append(r)
            for x in (x0, x1):  # circle meets a vertical edge
                if abs(x - c[0]) <= reach:
                    h = rho**2 - (x - c[0]) ** 2
                    if h >= 0:
                        cands += [np.array([x, c[1] + s * math.sqrt(h)]) for s in (-1, 1)]
            for y in (y0, y1):  # ... a horizontal edge
                if abs(y - c[1]) <= reach:
                    h = rho**2 - (y - c[1]) ** 2
                    if h >= 0:
                        cands += [np.array([c[0] + s * math.sqrt(h), y]) for s in (-1, 1)]
        gap2 = ((centres[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2)
        for i, j in zip(*np.nonzero(np.triu(gap2 <= (2 * reach) ** 2, 1))):  # two circles meet
            a, b = centres[i], centres[j]
            d = math.hypot(*(b - a))
            if 0 < d <= 2 * rho:
                mid, h = (a + b) / 2, math.sqrt(max(rho**2 - (d / 2) ** 2, 0.0))
                perp = np.array([a[1] - b[1], b[0] - a[0]]) / d
                cands += [mid + h * perp, mid - h * perp]
        pts = np.array(cands)
        ok = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
        if len(centres):
            dist = np.hypot(pts[:, None, 0] - centres[None, :, 0], pts[:, None, 1] - centres[None, :, 1])
            ok &= (dist > 2 * R).all(axis=1)
        if not ok.any():
            raise ValueError("action['cue']: no legal placement exists on this table")
        pts = pts[ok]
        best = pts[int(np.argmin(np.hypot(*(pts - p).T)))]
        return float(best[0]), float(best[1])

    def place_cue(self, state: TableState, xy: Any, *, clip: bool) -> TableState:
        """``state`` with the cue ball placed at ``xy`` (moved to the nearest legal
        point if ``clip``, else ``ValueError`` naming ``action['cue']``)."""
        if state.ball_in_hand is None:
            raise ValueError("action['cue']: the shooter does not have ball in hand")
        return self._place(state, parse_point(xy, "action['cue']"), clip)

    def _place(self, state: TableState, xy: tuple[float, float], clip: bool) -> TableState:
        """:meth:`place_cue` of a parsed point under ball in hand."""
        problem = self.placement_problem(state, xy)
        if problem is not None:
            if not clip:
                raise ValueError(f"action['cue']={xy}: {problem}")
            xy = self.nearest_placement(state, xy)
        i = BALL_INDEX[CUE]
        pos, pk = state.xy.copy(), state.pocketed.copy()
        pos[i], pk[i] = xy, False
        return state.replace(xy=pos, pocketed=pk)

    def placement_grid(self, state: TableState, nx: int = 5, ny: int = 9) -> list[tuple[float, float]]:
        """Legal placements on an ``nx`` x ``ny`` grid over the area ball in hand
        allows (points touching a ball moved to the nearest legal one, duplicates
        dropped): the spots a planner searches."""
        (x0, x1), (y0, y1) = _area(state.ball_in_hand is BallInHand.KITCHEN)
        out: list[tuple[float, float]] = []
        for x in np.linspace(x0, x1, nx):
            for y in np.linspace(y0, y1, ny):
                q = self.nearest_placement(state, (float(x), float(y)))
                if all(math.hypot(q[0] - a, q[1] - b) > R for a, b in out):
                    out.append(q)
        return out

    # -- what the shooter may aim at -------------------------------------------------
    def on_eight(self, state: TableState) -> bool:
        """The shooter plays the 8 (its group cleared before the shot): call a pocket."""
        return not state.break_shot and state.is_cleared(state.shooter)

    def legal_targets(self, state: TableState) -> tuple[str, ...]:
        """Balls the shooter may contact first: any object ball on the break; any
        solid or stripe on an open table; its own group; the 8 once that is cleared."""
        on = [b for b in state.balls_on_table() if b != CUE]
        if state.break_shot:
            return tuple(on)
        group = state.groups[state.shooter]
        if group is None:
            open_ = tuple(b for b in on if b != EIGHT)
            return open_ or ((EIGHT,) if EIGHT in on else ())
        return state.remaining(group) or (EIGHT,)

    # -- the judge -------------------------------------------------------------------
    def judge(self, state: TableState, shot: ShotEvents) -> ShotOutcome:
        me = state.shooter
        breaking = state.break_shot
        new = shot.pocketed_ids
        objs = tuple(b for b in new if b != CUE)
        off = () if shot.error else _off_table(shot.final)
        first = shot.first_contact
        on_eight = self.on_eight(state)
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
                if first not in self.legal_targets(state):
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
            elif not on_eight:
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
        truncated = end is None and count >= self.max_shots
        if truncated:
            end = EndReason.SHOT_LIMIT
        return ShotOutcome(me, shot, tuple(fouls), own, opp, on_eight, nxt, end, winner,
                           truncated=truncated, was_break=breaking, placed=placed, extended=True)


def _pocket_id(pocket: Any) -> str | None:
    if pocket is None:
        return None
    if isinstance(pocket, str):
        if pocket in POCKET_IDS:
            return pocket
    elif isinstance(pocket, (int, np.integer)) and not isinstance(pocket, (bool, np.bool_)):
        if 0 <= int(pocket) < len(POCKET_IDS):
            return POCKET_IDS[int(pocket)]
    elif isinstance(pocket, np.ndarray) and pocket.shape == () and np.issubdtype(pocket.dtype, np.integer):
        return _pocket_id(int(pocket))
    raise ValueError(f"action['pocket']: unknown pocket {pocket!r} (use one of {POCKET_IDS} or its index 0-5)")


_OBJECT_BALL = np.arange(16) != BALL_INDEX[CUE]


def _obstacles(state: TableState) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """The object balls on the table (what a placed cue ball must not touch): their
    indices into :data:`BALL_IDS` and their centres."""
    idx = np.flatnonzero(~state.pocketed & _OBJECT_BALL)
    return idx, state.xy[idx]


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
