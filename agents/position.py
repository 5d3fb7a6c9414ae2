"""The champion's table values: how likely a shot is to drop under Table I noise, and
what a table at rest is worth to the seat that shoots next.

Pure geometry, no simulation: the champion uses it to rank shot ideas and to value the
table a simulated shot leaves (position play for the shooter, safety against the
opponent). Probabilities are estimates; the simulations decide.
"""

from __future__ import annotations

import math
from functools import lru_cache

import attrs
import numpy as np

from pool_marl.geometry import aim_phi, cut_angle, distance, ghost_ball, min_path_distance, pot_lines
from pool_marl.noise import TABLE_I
from pool_marl.rules import Ruleset
from pool_marl.table_state import BALL_INDEX, CUE, POCKETS, TABLE, R, TableState

W, L = TABLE.w, TABLE.l
SIGMA_PHI = math.radians(TABLE_I["phi"])
"""The execution noise of the aim (rad)."""
SIGMA_MODEL = 0.012
"""Object-ball direction error (rad) the ghost-ball picture leaves unmodelled (throw,
cut-induced spin), added in quadrature to the aim noise's share."""
TOLERANCE = {"corner": 0.030, "side": 0.022}
"""Half-width (m) of the lane an object ball coming straight in may use."""
MAX_CUT = 78.0
CLEARANCE = 2.05 * R
"""A path is blocked by a ball whose centre is nearer than this."""
CUSHION_LINES = (("x", R), ("x", W - R), ("y", R), ("y", L - R))
"""Where a ball's centre is when it touches each cushion (for mirror images)."""


def _mouth(pocket: str) -> tuple[str, np.ndarray]:
    """The pocket's kind and the unit direction a ball should enter it along."""
    px, py = POCKETS[pocket]
    sx = 1.0 if px > W / 2 else -1.0
    if pocket.endswith("c"):
        return "side", np.array([sx, 0.0])
    sy = 1.0 if py > L / 2 else -1.0
    return "corner", np.array([sx, sy]) / math.sqrt(2)


MOUTHS = {p: _mouth(p) for p in POCKETS}


def mirror(p: np.ndarray, line: tuple[str, float]) -> np.ndarray:
    """The image of point ``p`` in a cushion line."""
    axis, c = line
    q = np.array(p, dtype=np.float64)
    k = 0 if axis == "x" else 1
    q[k] = 2 * c - q[k]
    return q


def pot_probability(cue: np.ndarray, target: np.ndarray, pocket: str, obstacles: np.ndarray,
                    bank: tuple[str, float] | None = None) -> float:
    """Estimated chance that a ghost-ball shot drops ``target`` into ``pocket``.

    The aim noise shifts the contact point by ``d_cue * sigma_phi``, which turns the
    object ball by that over ``2R cos(cut)``; at the pocket the ball is off line by
    ``d_pocket`` times that angle (plus :data:`SIGMA_MODEL`). The pocket's lane narrows
    with the entry angle. Blocked paths or cuts over :data:`MAX_CUT` give 0.
    ``bank``: the cushion line the object ball is banked off (it is sent at the
    pocket's mirror image; the leg after the cushion is not checked for balls).
    """
    pk = np.asarray(POCKETS[pocket]) if bank is None else mirror(POCKETS[pocket], bank)
    ghost = ghost_ball(target, pk)
    cut = cut_angle(cue, ghost, target, pk)
    if cut > MAX_CUT:
        return 0.0
    if min_path_distance(cue, ghost, obstacles) < CLEARANCE:
        return 0.0
    if min_path_distance(target, pk, obstacles) < CLEARANCE:
        return 0.0
    d_cue, d_pocket = distance(cue, ghost), distance(target, pk)
    c = max(math.cos(math.radians(cut)), 0.15)
    sig = d_pocket * math.hypot(d_cue * SIGMA_PHI / (2 * R * c), SIGMA_MODEL)
    kind, mouth = MOUTHS[pocket]
    u = (pk - target) / max(d_pocket, 1e-9)
    if bank is not None:
        u = mirror(u, (bank[0], 0.0))
    entry = math.degrees(math.acos(max(-1.0, min(1.0, float(u @ mouth)))))
    limit = 60.0 if kind == "side" else 80.0
    if entry >= limit:
        return 0.0
    tol = TOLERANCE[kind] * math.cos(math.radians(entry * 90.0 / limit))
    return math.erf(tol / (math.sqrt(2) * max(sig, 1e-6)))


@attrs.frozen
class ShotIdea:
    """One way to pot a ball: straight, a one-cushion bank, or a one-cushion kick.

    Attributes:
        target: the object ball.
        pocket: the pocket.
        kind: ``"direct"``, ``"bank"`` (object ball off a cushion) or ``"kick"`` (cue
            ball off a cushion first).
        phi: the aim angle (degrees).
        travel: cue-ball plus object-ball path length (m), for the base speed.
        p: the estimated chance it drops (:func:`pot_probability`, discounted for
            banks and kicks).
    """

    target: str
    pocket: str
    kind: str
    phi: float
    travel: float
    p: float


BANK_FACTOR, KICK_FACTOR = 0.35, 0.3
"""How much less a bank / a kick is trusted than the straight estimate of its image."""


def shot_ideas(state: TableState, targets: tuple[str, ...], *, banks: bool = True) -> list[ShotIdea]:
    """Every (target, pocket) straight shot, plus banks and kicks if ``banks``, with its
    estimated chance, best first."""
    cue = state.xy[BALL_INDEX[CUE]]
    ideas = []
    for t, tp, pid, pk, ghost, others in pot_lines(state, targets):
        travel = distance(cue, ghost) + distance(tp, pk)
        p = pot_probability(cue, tp, pid, others)
        ideas.append(ShotIdea(t, pid, "direct", aim_phi(cue, ghost), travel, p))
        if not banks:
            continue
        for line in CUSHION_LINES:
            img = mirror(pk, line)
            pb = pot_probability(cue, tp, pid, others, bank=line)
            if pb > 0:
                g = ghost_ball(tp, img)
                ideas.append(ShotIdea(t, pid, "bank", aim_phi(cue, g),
                                      distance(cue, g) + distance(tp, img), BANK_FACTOR * pb))
            gimg = mirror(ghost, line)  # kick: the cue ball's image path
            cue_img = mirror(cue, line)
            pk_ = pot_probability(cue_img, tp, pid, others)
            if pk_ > 0 and min_path_distance(cue, gimg, others) >= CLEARANCE:
                ideas.append(ShotIdea(t, pid, "kick", aim_phi(cue, gimg),
                                      distance(cue, gimg) + distance(tp, pk), KICK_FACTOR * pk_))
    ideas.sort(key=lambda i: -i.p)
    return ideas


def best_chance(state: TableState, targets: tuple[str, ...]) -> float:
    """The best straight shot's estimated chance for the seat to shoot in ``state``."""
    cue = state.xy[BALL_INDEX[CUE]]
    return max((pot_probability(cue, tp, pid, others) for _, tp, pid, _, _, others in pot_lines(state, targets)),
               default=0.0)


def pots_needed(state: TableState, seat: int) -> int:
    """Pots ``seat`` still needs: its group balls left (7 on an open table), plus the 8."""
    g = state.groups[seat]
    return (len(state.remaining(g)) if g is not None else 7) + 1


@lru_cache(maxsize=None)
def race(q: float, n: int = 8) -> np.ndarray:
    """``W[a, b]``: the chance the seat to shoot wins when it needs ``a`` more pots (its
    group then the 8) and the other ``b``, if every shot drops with chance ``q`` and a
    miss passes the turn: ``W[a, b] = q W[a-1, b] + (1 - q)(1 - W[b, a])``."""
    w = np.full((n + 1, n + 1), 0.5)
    w[0, :] = 1.0
    w[1:, 0] = 0.0
    for _ in range(500):
        for a in range(1, n + 1):
            for b in range(1, n + 1):
                w[a, b] = q * w[a - 1, b] + (1 - q) * (1 - w[b, a])
    w.flags.writeable = False
    return w


SPOT_GRID = (3, 5)
"""The grid (nx, ny) over which a leave with ball in hand is valued."""


@attrs.frozen
class LeaveValue:
    """What a table at rest is worth to the seat about to shoot: its chance to win,
    from its best shot's estimated chance ``p`` (under ball in hand: from its best
    spot) and the race table :func:`race`:
    ``p W[a-1, b] + (1 - p)(1 - W[b, a])``.

    Attributes:
        rules: the ruleset (its ``legal_targets``).
        q: the race table's generic per-shot pot chance.
        geometric: use the table's best shot (position play); False uses ``q`` itself,
            so a leave is valued by the ball counts alone.
        floor: the least chance any table gives (banks, kicks, luck).
    """

    rules: Ruleset
    q: float = 0.55
    geometric: bool = True
    floor: float = 0.05

    def needs(self, state: TableState, seat: int) -> int:
        """Pots ``seat`` still needs (:func:`pots_needed`)."""
        return pots_needed(state, seat)

    def chance(self, state: TableState) -> float:
        """The mover's best shot's estimated chance; under ball in hand the best over
        the ruleset's coarse grid of legal spots (:data:`SPOT_GRID`)."""
        if self.rules.constraints(state).ball_in_hand is None:
            return best_chance(state, self.rules.legal_targets(state))
        placed = (self.rules.place_cue(state, xy, clip=False) for xy in self.rules.placement_grid(state, *SPOT_GRID))
        return max((best_chance(s, self.rules.legal_targets(s)) for s in placed), default=0.0)

    def __call__(self, state: TableState) -> float:
        me = state.shooter
        a, b = self.needs(state, me), self.needs(state, 1 - me)
        p = max(self.floor, self.chance(state)) if self.geometric else self.q
        w = race(self.q)
        return p * w[a - 1, b] + (1 - p) * (1 - w[b, a])
