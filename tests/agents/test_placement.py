"""The ball-in-hand placement search: the fast pre-score equals the pair analysis it
short-cuts, and the players' chosen spots and actions on seeded ball-in-hand positions
are the ones the search gave before the pre-score was made fast (values stored below,
computed with the earlier code; any change of a decision fails here)."""

from __future__ import annotations

import attrs
import numpy as np
import pytest

import agents
from agents.pairs import analyse_pairs
from agents.placement import choose_spot, geometric_score, lookahead_score
from pool_marl import Action, encode_observation, get_ruleset, simulate
from pool_marl.rewards import BASIC, BASIC_PRO, NEW_AGENT
from pool_marl.table_state import BALL_IDS, BALL_INDEX, CUE, TABLE, BallInHand, Group, R, TableState

RULES = get_ruleset("standard")
TABLES = {"basic": BASIC, "basic_pro": BASIC_PRO, "new": NEW_AGENT}


def random_position(rng: np.random.Generator, n: int, kitchen: bool) -> TableState:
    """``n`` object balls (the 8 among them) at random, the cue ball in hand."""
    ids = ["8", *rng.choice([b for b in BALL_IDS if b not in (CUE, "8")], n - 1, replace=False)]
    pts: list[np.ndarray] = []
    while len(pts) < n + 1:  # the first point holds the cue ball until it is lifted
        p = rng.uniform((2 * R, 2 * R), (TABLE.w - 2 * R, TABLE.l - 2 * R))
        if all(np.hypot(*(p - q)) > 2.2 * R for q in pts):
            pts.append(p)
    s = TableState.from_layout(dict(zip([CUE, *ids], map(tuple, pts))), groups=(None, None))
    xy, pk = s.xy.copy(), s.pocketed.copy()
    xy[0], pk[0] = 0.0, True
    return attrs.evolve(s.with_balls(xy, pk), ball_in_hand=BallInHand.KITCHEN if kitchen else BallInHand.ANYWHERE)


def broken_rack(rng: np.random.Generator) -> TableState:
    """A rack broken hard from the kitchen (noise off), then a scratch: ball in hand."""
    s = RULES.place_cue(RULES.initial_state(rng, {}), (float(rng.uniform(0.2, TABLE.w - 0.2)), 0.4), clip=True)
    cue, apex = s.xy[BALL_INDEX[CUE]], min(s.xy[1:], key=lambda p: p[1])
    phi = np.degrees(np.arctan2(*(apex - cue)[::-1])) + rng.uniform(-2, 2)
    final = simulate(s, Action(8.0, float(phi) % 360, cue=s.position(CUE))).final
    xy, pk = final.xy.copy(), final.pocketed.copy()
    xy[0], pk[0] = 0.0, True
    return attrs.evolve(final.with_balls(xy, pk), ball_in_hand=BallInHand.ANYWHERE, break_shot=False, shooter=0)


def positions() -> list[TableState]:
    """Eight seeded ball-in-hand positions: six random layouts (3 to 15 balls, one in
    the kitchen), two broken racks; groups open on the even ones, decided on the odd."""
    rng = np.random.default_rng(2026)
    out = [random_position(rng, n, kitchen=(n == 9)) for n in (3, 5, 7, 9, 12, 15)]
    out += [broken_rack(rng) for _ in range(2)]
    return [attrs.evolve(s, groups=[(None, None), (Group.SOLID, Group.STRIPE)][k % 2]) for k, s in enumerate(out)]


POSITIONS = positions()

# the three best pre-scored spots (in order) per position, from the earlier code
EXPECTED_RANKED: dict[int, tuple[tuple[float, float], ...]] = {
    0: ((0.4953, 0.5100875), (0.7281625, 0.7503437500000001), (0.7281625, 0.029575)),
    1: ((0.4953, 0.9906000000000001), (0.7281625, 0.9906000000000001), (0.7281625, 1.23085625)),
    2: ((0.7281625, 1.23085625), (0.4953, 1.4711125), (0.4953, 0.26983125)),
    3: ((0.2624375, 0.4953), (0.2624375, 0.437084375), (0.2624375, 0.37886875000000003)),
    4: ((0.2624375, 0.5100875), (0.4953, 1.71136875), (0.7281625, 0.26983125)),
    5: ((0.2624375, 0.5100875), (0.7281625, 0.5100875), (0.4953, 0.26983125)),
    6: ((0.4953, 0.9906000000000001), (0.7281625, 1.23085625), (0.2624375, 0.9906000000000001)),
    7: ((0.2624375, 1.4711125), (0.4953, 1.4711125), (0.2624375, 0.029575)),
}
# chosen spot (x, y) per (position, the player's look-ahead), from the earlier code
EXPECTED_SPOTS: dict[tuple[int, str], tuple[float, float]] = {
    (0, 'basic'): (0.7281625, 0.7503437500000001),
    (0, 'basic_pro'): (0.7281625, 0.7503437500000001),
    (0, 'new'): (0.7281625, 0.7503437500000001),
    (1, 'basic'): (0.7281625, 0.9906000000000001),
    (1, 'basic_pro'): (0.7281625, 0.9906000000000001),
    (1, 'new'): (0.7281625, 0.9906000000000001),
    (2, 'basic'): (0.7281625, 1.23085625),
    (2, 'basic_pro'): (0.7281625, 1.23085625),
    (2, 'new'): (0.7281625, 1.23085625),
    (3, 'basic'): (0.2624375, 0.4953),
    (3, 'basic_pro'): (0.2624375, 0.4953),
    (3, 'new'): (0.2624375, 0.4953),
    (4, 'basic'): (0.4953, 1.71136875),
    (4, 'basic_pro'): (0.4953, 1.71136875),
    (4, 'new'): (0.4953, 1.71136875),
    (5, 'basic'): (0.2624375, 0.5100875),
    (5, 'basic_pro'): (0.2624375, 0.5100875),
    (5, 'new'): (0.2624375, 0.5100875),
    (6, 'basic'): (0.4953, 0.9906000000000001),
    (6, 'basic_pro'): (0.4953, 0.9906000000000001),
    (6, 'new'): (0.4953, 0.9906000000000001),
    (7, 'basic'): (0.2624375, 1.4711125),
    (7, 'basic_pro'): (0.2624375, 1.4711125),
    (7, 'new'): (0.2624375, 1.4711125),
}
# (V0, phi, theta, a, b, cue, pocket) of the whole decision, from the earlier code
EXPECTED_ACTIONS: dict[tuple[int, str], tuple] = {
    (1, 'new'): (1.7232726266138225, 172.25386443693924, 0.0, 0.0, 0.0, (0.7281625, 0.9906000000000001), 'lc'),
    (4, 'new'): (1.5895638267994097, 163.01117869393042, 0.0, 0.0, 0.0, (0.4953, 1.71136875), 'lt'),
    (6, 'new'): (1.5563910310542983, 185.2449713240427, 0.0, 0.0, 0.0, (0.4953, 0.9906000000000001), 'lc'),
    (2, 'basic_pro'): (3.32873282604241, 190.14708309173525, 0.0, 0.0, 0.0, (0.7281625, 1.23085625), 'lb'),
    (7, 'basic_pro'): (3.120107233575109, 56.4422745268651, 0.0, 0.0, 0.0, (0.2624375, 1.4711125), 'rt'),
    (5, 'basic'): (6.279481876326155, 124.16894810381851, 35.01740822764973, -0.4402149924443264, -0.4969950724241595, (0.2624375, 0.5100875), 'lc'),
}
FAST_BASIC = {"init_points": 4, "n_iter": 1}


def test_positions_are_ball_in_hand_with_legal_spots():
    assert len({s.xy.tobytes() for s in POSITIONS}) == len(POSITIONS)
    for s in POSITIONS:
        assert s.ball_in_hand is not None and not s.on_table(CUE) and len(RULES.placement_grid(s)) > 20


@pytest.mark.parametrize("k", range(len(POSITIONS)))
def test_fast_pre_score_equals_the_pair_analysis(k):
    s = POSITIONS[k]
    for xy in RULES.placement_grid(s):
        placed = RULES.place_cue(s, xy, clip=False)
        plans = analyse_pairs(placed, RULES.legal_targets(placed))
        assert geometric_score(placed, RULES) == (plans[0].s_geo if plans else -np.inf)


@pytest.mark.parametrize("key", sorted(EXPECTED_SPOTS))
def test_chosen_spot_is_unchanged(key):
    k, name = key
    table = TABLES[name]
    placed = choose_spot(POSITIONS[k], RULES, lambda p: lookahead_score(p, RULES, table))
    assert placed.position(CUE) == EXPECTED_SPOTS[key]


def decision(k: int, name: str) -> tuple:
    kw = FAST_BASIC if name == "basic" else {}
    a = agents.make(name, seed=k, rules=RULES, **kw).act(encode_observation(POSITIONS[k], 0, extended=True))
    return (*map(float, a.to_array()), tuple(map(float, a.cue)), a.pocket)


@pytest.mark.parametrize("key", sorted(EXPECTED_ACTIONS))
def test_decision_is_unchanged(key):
    assert decision(*key) == EXPECTED_ACTIONS[key]


@pytest.mark.parametrize("k", range(len(POSITIONS)))
def test_pre_score_ranking_is_unchanged(k):
    looked: list[tuple[float, float]] = []
    choose_spot(POSITIONS[k], RULES, lambda p: looked.append(p.position(CUE)) or 0.0)
    assert tuple(looked) == EXPECTED_RANKED[k]
