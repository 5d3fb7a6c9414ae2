"""Statistics: draws count half, Wilson intervals, per-seat splits add up."""

from __future__ import annotations

import math

import pytest
import attrs
from arena_helpers import SERIAL, SMALL, SMALL_SETTINGS, synthetic_record

import evaluation
from evaluation.markdown import match_tables
from evaluation.stats import MatchStats, Tally, wilson


def _rec(game, winner, p0="A", group0="solid", end="eight_legal"):
    p1 = "B" if p0 == "A" else "A"
    return synthetic_record(meta={"game": game}, players={"player_0": p0, "player_1": p1},
                            groups={"player_0": group0, "player_1": "stripe" if group0 == "solid" else "solid"},
                            winner=winner, end=end, forfeit=None,
                            shots=[{"agent": "player_0", "fouls": ["no_rail"], "decision_time": 0.5},
                                   {"agent": "player_1", "fouls": [], "decision_time": 1.5}])


def test_draws_count_half():
    recs = [_rec(0, "player_0"), _rec(1, None, end="shot_limit"), _rec(2, None, end="shot_limit"),
            _rec(3, "player_1")]
    a, b = MatchStats.from_records(recs, ("A", "B")).agents
    assert (a.overall.wins, a.overall.draws, a.overall.losses) == (1, 2, 1)
    assert a.overall.score == 2.0 and a.overall.win_rate == 0.5
    assert a.overall.score + b.overall.score == 4
    assert Tally(games=2, draws=2).win_rate == 0.5


def test_wilson_interval():
    lo, hi = wilson(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    lo, hi = wilson(0, 5)
    assert lo == 0 and 0 < hi < 0.5
    assert wilson(3.5, 7) == pytest.approx(tuple(1 - x for x in reversed(wilson(3.5, 7))))


def test_seat_group_and_timing_stats_of_synthetic_records():
    recs = [_rec(0, "player_0", "A", "solid"), _rec(1, "player_0", "B", "solid"),
            _rec(2, "player_1", "A", "stripe"), _rec(3, None, "B", "stripe", end="shot_limit")]
    st = MatchStats.from_records(recs, ("A", "B"))
    a = st.agents[0]
    assert (a.as_breaker.wins, a.as_breaker.losses) == (1, 1)     # games 0 (won), 2 (lost)
    assert (a.as_trailer.losses, a.as_trailer.draws) == (1, 1)    # games 1, 3
    assert (a.as_solids.games, a.as_solids.wins) == (2, 1)         # games 0 (solid), 3 (B stripe)
    assert st.ends == {"eight_legal": 3, "shot_limit": 1}
    assert a.fouls == {"no_rail": 2} and a.fouled_shots == 2 and a.shots == 4
    assert a.decision_time["median"] == 1.0 and a.decision_time["max"] == 1.5
    assert [c[0] for c in st.curve] == [1, 2, 3, 4] and st.curve[-1][1] == pytest.approx(0.375)


def test_decision_time_per_game_sums_each_players_shots():
    recs = [_rec(g, "player_0") for g in range(4)]
    recs[0].shots.append(attrs.evolve(recs[0].shots[0], fouls=(), decision_time=2.0))
    st = MatchStats.from_records(recs, ("A", "B"))
    a, b = st.agents  # A's games: 0.5 + 2.0, then 0.5 three times; B's: 1.5 each
    assert a.game_time["n"] == 4 and a.game_time["median"] == 0.5 and a.game_time["max"] == 2.5
    assert a.game_time["p95"] == pytest.approx(2.2)  # 0.5 + 0.85 * (2.5 - 0.5)
    assert b.game_time["median"] == b.game_time["max"] == 1.5
    assert "| 0.5 / 2.2 / 2.5 |" in match_tables(st)


def test_per_seat_counts_add_up_to_totals_in_a_played_match():
    res = evaluation.play_match("random", "random", games=8, seed=5, runner=SERIAL, settings=SMALL_SETTINGS)
    st = res.stats
    assert st.games == 8 and sum(st.ends.values()) == 8
    total = 0.0
    for s in st.agents:
        o = s.overall
        assert o.games == 8 and o.wins + o.draws + o.losses == 8
        for x, y in ((s.as_breaker, s.as_trailer), (s.as_solids, s.as_stripes)):
            assert x.games == y.games == 4
            assert (x.wins + y.wins, x.draws + y.draws, x.losses + y.losses) == (o.wins, o.draws, o.losses)
            assert x.score + y.score == o.score
        assert s.shots == sum(1 for r in res.records for sh in r.shots if r.players[sh.agent] == s.label)
        assert s.decision_time["n"] == s.shots
        total += o.score
    assert total == 8
    assert st.agents[0].overall.wins == st.agents[1].overall.losses
    assert st.shots_per_game["n"] == 8
    assert not math.isnan(res.win_rate)
