"""The ball-in-hand placement search on seeded ball-in-hand positions, checked against
references computed in the same run (never against stored floats: the players' float
paths go through numpy's CPU-dispatched vector math, whose last bits differ between
machines): the fast pre-score equals the pair analysis it short-cuts, the ranking and
the chosen spot are the ones the pair analysis and the look-ahead give, and each
player's whole decision is legal, reproducible, and close to the one recorded when the
fast pre-score was written (discrete parts equal, numbers within 1e-9)."""

from __future__ import annotations

import attrs
import numpy as np
import pytest

import agents
from agents.pairs import analyse_pairs
from agents.placement import BREAK_SPEEDS, choose_break, choose_spot, geometric_score, lookahead_score
from pool_marl import Action, encode_observation, get_ruleset, simulate
from pool_marl.rewards import BASIC, BASIC_PRO, NEW_AGENT
from pool_marl.table_state import BALL_IDS, BALL_INDEX, CUE, POCKET_IDS, TABLE, BallInHand, Group, R, TableState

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

# (V0, phi, theta, a, b, cue, pocket) of whole decisions, recorded on another machine when
# the fast pre-score was written; compared within RTOL (the discrete parts exactly)
RECORDED_ACTIONS: dict[tuple[int, str], tuple] = {
    (1, 'new'): (1.7232726266138225, 172.25386443693924, 0.0, 0.0, 0.0, (0.7281625, 0.9906000000000001), 'lc'),
    (4, 'new'): (1.5895638267994097, 163.01117869393042, 0.0, 0.0, 0.0, (0.4953, 1.71136875), 'lt'),
    (6, 'new'): (1.5563910310542983, 185.2449713240427, 0.0, 0.0, 0.0, (0.4953, 0.9906000000000001), 'lc'),
    (2, 'basic_pro'): (3.32873282604241, 190.14708309173525, 0.0, 0.0, 0.0, (0.7281625, 1.23085625), 'lb'),
    (7, 'basic_pro'): (3.120107233575109, 56.4422745268651, 0.0, 0.0, 0.0, (0.2624375, 1.4711125), 'rt'),
}
RTOL = 1e-9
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


def pair_ranking(s: TableState) -> list[tuple[float, float]]:
    """Every legal grid spot, best first by the pair analysis's best ``s_geo`` (the
    reference the fast pre-score must reproduce; a stable sort, as choose_spot's)."""
    def s_geo(xy: tuple[float, float]) -> float:
        placed = RULES.place_cue(s, xy, clip=False)
        plans = analyse_pairs(placed, RULES.legal_targets(placed))
        return plans[0].s_geo if plans else -np.inf
    return sorted(RULES.placement_grid(s), key=lambda xy: -s_geo(xy))


@pytest.mark.parametrize("k", range(len(POSITIONS)))
def test_pre_score_ranking_is_the_pair_analysis(k):
    looked: list[tuple[float, float]] = []
    choose_spot(POSITIONS[k], RULES, lambda p: looked.append(p.position(CUE)) or 0.0)
    assert looked == pair_ranking(POSITIONS[k])[:3]


@pytest.mark.parametrize("name", sorted(TABLES))
@pytest.mark.parametrize("k", range(len(POSITIONS)))
def test_chosen_spot_is_the_best_looked_at(k, name):
    s, table = POSITIONS[k], TABLES[name]
    placed = choose_spot(s, RULES, lambda p: lookahead_score(p, RULES, table))
    scores = [lookahead_score(RULES.place_cue(s, xy, clip=False), RULES, table) for xy in pair_ranking(s)[:3]]
    assert placed.position(CUE) == pair_ranking(s)[int(np.argmax(scores))]


def decision(k: int, name: str) -> tuple:
    kw = FAST_BASIC if name == "basic" else {}
    a = agents.make(name, seed=k, rules=RULES, **kw).act(encode_observation(POSITIONS[k], 0, extended=True))
    return (*map(float, a.to_array()), tuple(map(float, a.cue)), a.pocket)


def assert_legal(k: int, d: tuple) -> None:
    """A decision the ruleset accepts as it is: in the action's bounds, a legal spot
    (no clipping), a named pocket."""
    s = POSITIONS[k]
    assert RULES.action_space()["shot"].contains(np.array(d[:5]))
    placed = RULES.place_cue(s, d[5], clip=False)
    assert placed.on_table(CUE) and d[6] in POCKET_IDS


@pytest.mark.parametrize("key", sorted(RECORDED_ACTIONS))
def test_decision_is_legal_reproducible_and_as_recorded(key):
    d = decision(*key)
    assert_legal(key[0], d)
    assert decision(*key) == d  # same seed, same decision: bit for bit within a machine
    rec = RECORDED_ACTIONS[key]
    assert d[5:] == rec[5:]  # the spot and the call
    assert d[:5] == pytest.approx(rec[:5], rel=RTOL, abs=RTOL)


def test_basic_decision_is_legal_and_reproducible():
    """BasicAgent's Gaussian process runs on BLAS, so its decision is compared only
    with itself (same seed, same run) and checked for legality."""
    d = decision(5, "basic")
    assert_legal(5, d)
    assert decision(5, "basic") == d


def test_the_break_search_places_along_the_rulesets_area_and_needs_ball_in_hand():
    s = RULES.initial_state(np.random.default_rng(0), {})
    placed, strike = choose_break(s, RULES, NEW_AGENT, spots=1)
    assert placed.position(CUE)[1] == RULES.constraints(s).area.y1 and strike[0] in BREAK_SPEEDS
    with pytest.raises(ValueError, match="no ball in hand"):
        choose_break(attrs.evolve(s, ball_in_hand=None), RULES, NEW_AGENT)
