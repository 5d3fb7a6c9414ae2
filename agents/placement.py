"""Where to put the cue ball under ball in hand (searched, not fixed), and the break.

The ruleset says whether and where the cue ball may be placed (``constraints``,
``placement_grid``, ``place_cue``); the player
says how good a spot is: a geometric pre-score of every spot (how easy its best pots
look), then its own look-ahead (simulated and judged by the one judge, scored with its
own reward table) on the few best.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pool_marl.geometry import aim_phi, distance
from agents.lookahead import as_action, score_outcome, score_shots
from pool_marl import batch
from agents.pairs import analyse_pairs, base_speed, best_s_geo, pot_line_table
from pool_marl.physics import MAX_EVENTS
from pool_marl.rewards import RewardTable
from pool_marl.rules import Ruleset
from pool_marl.table_state import BALL_INDEX, CUE, EIGHT, TABLE, TableState


def geometric_score(state: TableState, rules: Ruleset) -> float:
    """The best pair's ``s_geo`` from a placed state (``-inf`` without a target), as
    ``analyse_pairs`` ranks it first."""
    lines = pot_line_table(state, rules.legal_targets(state))
    return best_s_geo(state.xy[BALL_INDEX[CUE]], lines, state.xy[BALL_INDEX[EIGHT]])


def lookahead_score(state: TableState, rules: Ruleset, table: RewardTable, *, n_pairs: int = 2,
                    max_events: int = MAX_EVENTS, threads: int | None = None) -> float:
    """The player's noise-free look-ahead from a placed state: the best score of the
    ghost-ball shot (NewAgent's base speed) at each of the ``n_pairs`` best pairs (one
    batch call on ``threads`` threads)."""
    plans = analyse_pairs(state, rules.legal_targets(state))[:n_pairs]
    actions = [as_action(state, np.array([base_speed(p), p.phi, 0, 0, 0]), p.pocket) for p in plans]
    return max(score_shots(state, actions, table, rules=rules, max_events=max_events, threads=threads),
               default=-np.inf)


def choose_spot(
    state: TableState,
    rules: Ruleset,
    look: Callable[[TableState], float],
    *,
    n_look: int = 3,
    nx: int = 5,
    ny: int = 9,
) -> TableState:
    """The placed state to shoot from: every legal spot of the ruleset's ``nx`` x ``ny``
    grid is pre-scored by :func:`geometric_score`; the ``n_look`` best are scored by
    ``look`` (the player's look-ahead) and the best of those is returned (ties: the
    better pre-score). ``state`` without ball in hand is returned as it is."""
    if rules.constraints(state).ball_in_hand is None:
        return state
    placed = [rules.place_cue(state, xy, clip=False) for xy in rules.placement_grid(state, nx, ny)]
    ranked = sorted(placed, key=lambda s: -geometric_score(s, rules))[:n_look]
    scores = [look(s) for s in ranked]
    return ranked[int(np.argmax(scores))]


BREAK_SPEEDS: tuple[float, ...] = (7.0, 8.0)
"""Cue speeds (m/s) of the break candidates."""


def choose_break(
    state: TableState,
    rules: Ruleset,
    table: RewardTable,
    *,
    spots: int = 3,
    max_events: int = MAX_EVENTS,
    threads: int | None = None,
) -> tuple[TableState, np.ndarray]:
    """The break, played with ball in hand: ``spots`` placements along the far edge of
    the area the ruleset allows (``constraints(state).area``: the kitchen's head
    string; the legal spots nearest them, the ruleset says), each with a centre-ball
    stroke at the object ball nearest the cue at every :data:`BREAK_SPEEDS` speed; the
    one the player's look-ahead (noise-free, its reward table, the one judge; one batch
    call on ``threads`` threads) scores best (the first of equals). Returns the placed
    state and the five numbers."""
    area = rules.constraints(state).area
    if area is None:
        raise ValueError("choose_break: the breaker has no ball in hand under these rules")
    tries = []  # (placed state, strike), in the order they are compared
    for x in np.linspace(TABLE.w / 2 - 0.25, TABLE.w / 2 + 0.25, spots):
        placed = rules.place_cue(state, (float(x), area.y1), clip=True)
        cue = placed.xy[BALL_INDEX[CUE]]
        apex = min((b for b in placed.balls_on_table() if b != CUE),
                   key=lambda b: distance(cue, placed.xy[BALL_INDEX[b]]))
        phi = aim_phi(cue, placed.xy[BALL_INDEX[apex]])
        tries += [(placed, np.array([v, phi, 0.0, 0.0, 0.0])) for v in BREAK_SPEEDS]
    outcomes = batch.simulate_batch([p for p, _ in tries], [as_action(p, a) for p, a in tries], rules=rules,
                                    max_events=max_events, threads=threads)
    best, best_score = (state, np.array([BREAK_SPEEDS[-1], 90.0, 0, 0, 0])), -np.inf
    for tried, outcome in zip(tries, outcomes):
        score = score_outcome(table, outcome)
        if score > best_score:
            best, best_score = tried, score
    return best
