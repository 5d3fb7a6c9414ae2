"""A fixed set of K candidate shots per table, with a legality mask (discrete mode).

Slot layout: 8 targets (the shooter's group in ball-id order, then the 8) x 6 pockets
(``lb lc lt rb rc rt``) x ``speeds`` x ``spins``; index
``((target * 6 + pocket) * len(speeds) + speed) * len(spins) + spin``. Each candidate
is a ghost-ball aim at the target for that pocket, with cue speed ``factor x (1.5 + 1.5
d)`` (d the cue-to-ghost distance, base clipped to [1, 6] m/s as BasicAgentPro does) and
the spin as the vertical tip offset ``b``. A slot is legal when its target is on the
table, is one of the ruleset's ``legal_targets`` and the cut is at most ``max_cut``
degrees (if no slot passes the cut test, every legal target's slots are). Every slot
holds a playable action.

Under ball in hand (the ruleset's ``constraints(state).ball_in_hand``, e.g. the standard
rules' break and every shot after a foul) each (target, pocket) slot also places the cue
ball: ``PLACE_BEHIND`` m behind the ghost ball on the pocket-target line (a straight
shot), moved by the ruleset's ``nearest_placement`` to the nearest legal point (off a
ball, into the kitchen), and the aim, the cut and the features are from there. When the
ruleset requires a call (the 8), a slot calls its own pocket.
"""

from __future__ import annotations

import attrs
import numpy as np
from numpy.typing import NDArray

from pool_marl.geometry import aim_phi, cut_angle, distance, ghost_ball, min_path_distance
from pool_marl.rules import Ruleset
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, POCKET_IDS, POCKETS, TABLE, R, TableState
from pool_marl.wrappers.canonical import groups_seen

N_TARGETS = 8
_POCKETS = np.array([POCKETS[pid] for pid in POCKET_IDS])
_SIDE = np.array([pid.endswith("c") for pid in POCKET_IDS])
_DIAG = float(np.hypot(TABLE.w, TABLE.l))
N_FEATURES = 12
FEATURES = ("legal", "cut", "cue_to_ghost", "target_to_pocket", "cue_path_clearance", "pot_path_clearance",
            "side_pocket_angle", "is_eight", "speed", "spin", "own_left", "their_left")
"""The columns of :meth:`CandidateShots.features`, every one in [-1, 1]."""
PLACE_BEHIND = 0.3
"""Under ball in hand, a slot places the cue ball this far (m) behind its ghost ball."""
_last: tuple | None = None  # (state, candidate set, rules, (actions, mask, cues)) of the last call


@attrs.frozen
class CandidateShots:
    """The discrete action set (see the module docstring).

    Attributes:
        speeds: cue-speed factors of the distance-based base speed.
        spins: vertical tip offsets ``b`` (fractions of R; + follow, - draw).
        max_cut: the widest cut angle (degrees) a legal slot may need.
    """

    speeds: tuple[float, ...] = (0.7, 1.0, 1.5)
    spins: tuple[float, ...] = (0.0,)
    max_cut: float = 75.0

    @property
    def n(self) -> int:
        return N_TARGETS * len(_POCKETS) * len(self.speeds) * len(self.spins)

    def targets(self, state: TableState) -> tuple[str, ...]:
        """The 8 target slots for the shooter: its group in id order, then the 8."""
        mine, _ = groups_seen(state, state.shooter)
        return (*mine.balls, EIGHT)

    def shots(self, state: TableState, rules: Ruleset) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """``(actions (K, 5), mask (K,))`` for the shooter of ``state``."""
        actions, mask, _ = self._cached(state, rules)
        return actions.copy(), mask.copy()

    def placements(self, state: TableState, rules: Ruleset) -> NDArray[np.float64] | None:
        """Where each slot places the cue ball ``(K, 2)`` under ball in hand, else None."""
        cues = self._cached(state, rules)[2]
        return None if cues is None else np.repeat(cues.reshape(-1, 2), len(self.speeds) * len(self.spins), axis=0)

    def pocket(self, index: int) -> str:
        """The pocket slot ``index`` aims at (its call when the ruleset requires one)."""
        return POCKET_IDS[(index // (len(self.speeds) * len(self.spins))) % len(_POCKETS)]

    def _cached(self, state: TableState, rules: Ruleset) -> tuple:
        """The last table's answer is kept: an adapter asks for the mask, the features
        and then the action of one table."""
        global _last
        if _last is not None and _last[0] is state and _last[1] == self and _last[2] is rules:
            return _last[3]
        out = self._shots(state, rules)
        _last = (state, self, rules, out)
        return out

    def _cue_positions(self, state: TableState, rules: Ruleset, targets: NDArray[np.float64]) -> NDArray | None:
        """``(N_TARGETS, 6, 2)`` cue ball positions of the (target, pocket) slots under
        ball in hand (see the module docstring), else None."""
        if rules.constraints(state).ball_in_hand is None:
            return None
        cues = np.zeros((N_TARGETS, len(_POCKETS), 2))
        for t, tp in enumerate(targets):
            for p, pocket in enumerate(_POCKETS):
                ghost = ghost_ball(tp, pocket)
                away = ghost - pocket
                ideal = ghost + PLACE_BEHIND * away / max(float(np.hypot(*away)), 1e-9)
                cues[t, p] = rules.nearest_placement(state, (float(ideal[0]), float(ideal[1])))
        return cues

    def features(self, state: TableState, rules: Ruleset) -> NDArray[np.float32]:
        """Per-candidate features ``(K, N_FEATURES)`` in [-1, 1] (columns: ``FEATURES``):
        the slot's mask bit; the cut angle / 90; the cue-to-ghost and target-to-pocket
        distances / the table's diagonal; the cue ball's and the object ball's path
        clearance (the nearest other ball's centre to the path, in units of 4R, capped at
        1; below 0.5 the path is blocked); for a side pocket the angle between the object
        ball's path and the rail's normal / 90 (0 at a corner); whether the target is
        the 8; the speed factor and the spin; the shooter's and the opponent's balls
        left / 7. Geometry only: a network scoring every row with the same weights
        learns one shot evaluator instead of one per slot."""
        _, mask, cues = self._cached(state, rules)
        mine, theirs = groups_seen(state, state.shooter)
        on = [b for b in state.balls_on_table() if b != CUE]
        per_slot = np.zeros((N_TARGETS, len(_POCKETS), 7))
        for t, ball in enumerate(self.targets(state)):
            if not state.on_table(ball):
                continue
            tp = state.xy[BALL_INDEX[ball]]
            others = np.array([state.xy[BALL_INDEX[b]] for b in on if b != ball]).reshape(-1, 2)
            for p, pocket in enumerate(_POCKETS):
                cue = state.xy[BALL_INDEX[CUE]] if cues is None else cues[t, p]
                ghost = ghost_ball(tp, pocket)
                d = pocket - tp
                side = abs(d[0]) / max(float(np.hypot(*d)), 1e-9) if _SIDE[p] else 1.0
                per_slot[t, p] = (cut_angle(cue, ghost, tp, pocket) / 90.0, distance(cue, ghost) / _DIAG,
                                  distance(tp, pocket) / _DIAG,
                                  min(1.0, min_path_distance(cue, ghost, others) / (4 * R)),
                                  min(1.0, min_path_distance(tp, pocket, others) / (4 * R)),
                                  np.degrees(np.arccos(np.clip(side, 0.0, 1.0))) / 90.0, float(ball == EIGHT))
        ns, nb = len(self.speeds), len(self.spins)
        out = np.zeros((N_TARGETS, len(_POCKETS), ns, nb, N_FEATURES), dtype=np.float32)
        out[..., 1:8] = per_slot[:, :, None, None, :]
        out[..., 8] = np.asarray(self.speeds)[:, None] / 2.0 - 0.5
        out[..., 9] = np.asarray(self.spins)[None, :]
        out[..., 10] = len(state.remaining(mine)) / 7.0
        out[..., 11] = len(state.remaining(theirs)) / 7.0
        out = out.reshape(-1, N_FEATURES)
        out[:, 0] = mask
        return np.clip(out, -1.0, 1.0)

    def _shots(self, state: TableState, rules: Ruleset) -> tuple[NDArray, NDArray[np.bool_], NDArray | None]:
        legal = set(rules.legal_targets(state))
        ns, nb = len(self.speeds), len(self.spins)
        actions = np.zeros((N_TARGETS, len(_POCKETS), ns, nb, 5))
        ok = np.zeros((N_TARGETS, len(_POCKETS)), dtype=bool)
        is_legal = np.zeros(N_TARGETS, dtype=bool)
        centre = np.array([0.5 * _POCKETS[:, 0].max(), 0.5 * _POCKETS[:, 1].max()])
        balls = self.targets(state)
        targets = np.array([state.xy[BALL_INDEX[b]] if state.on_table(b) else centre for b in balls])
        cues = self._cue_positions(state, rules, targets)
        for t, ball in enumerate(balls):
            is_legal[t] = state.on_table(ball) and ball in legal
            tp = targets[t]
            for p, pocket in enumerate(_POCKETS):
                cue = state.xy[BALL_INDEX[CUE]] if cues is None else cues[t, p]
                ghost = ghost_ball(tp, pocket)
                phi = aim_phi(cue, ghost)
                base = float(np.clip(1.5 + 1.5 * distance(cue, ghost), 1.0, 6.0))
                ok[t, p] = is_legal[t] and cut_angle(cue, ghost, tp, pocket) <= self.max_cut
                for s, f in enumerate(self.speeds):
                    for k, b in enumerate(self.spins):
                        actions[t, p, s, k] = (float(np.clip(f * base, 0.5, 8.0)), phi, 0.0, 0.0, b)
        if not ok.any():
            ok[is_legal] = True
        if not ok.any():  # no legal target at all (not under the classroom rules): allow all
            ok[:] = True
        mask = np.broadcast_to(ok[:, :, None, None], (N_TARGETS, len(_POCKETS), ns, nb))
        return actions.reshape(-1, 5), mask.reshape(-1).copy(), cues
