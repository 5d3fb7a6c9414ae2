"""A match under standard rules: players handed the ruleset, records with placements and
calls, the summary's standard-only table."""

from __future__ import annotations

from evaluation.records import read_records
from arena_helpers import synthetic_record

from evaluation.markdown import match_tables
from evaluation.stats import MatchStats, standard_stats
from evaluation.cli import main


def _shot(agent, **kw):
    base = {"agent": agent, "shooter": int(agent[-1]), "fouls": [], "pocketed": [], "keeps_turn": False,
            "winner": None, "break": False, "placed": None, "groups": [None, None], "decision_time": 0.1}
    return {**base, **kw}


def _record(shots, winner="player_0"):
    return synthetic_record(players={"player_0": "a", "player_1": "b"}, rules="standard", winner=winner,
                            end="eight_legal" if winner else None, shots=shots)


def test_standard_stats_count_breaks_groups_and_ball_in_hand():
    shots = [
        _shot("player_0", **{"break": True}, fouls=["illegal_break"], placed=[0.5, 0.3]),
        _shot("player_1", **{"break": True}, pocketed=[["3", "rt"], ["cue", "lb"]], fouls=["cue_pocketed"],
              placed=[0.4, 0.3]),
        _shot("player_0", placed=[0.5, 1.0], pocketed=[["12", "lc"]], keeps_turn=True, groups=["stripe", "solid"]),
        _shot("player_0", groups=["stripe", "solid"]),
        _shot("player_1", placed=[0.2, 0.2], groups=["stripe", "solid"]),
    ]
    r = _record(shots)
    a, b = standard_stats([r], "a"), standard_stats([r], "b")
    assert (a.breaks, a.legal_breaks, a.break_pocketed, a.break_scratches) == (1, 0, 0, 0)
    assert (b.breaks, b.legal_breaks, b.break_pocketed, b.break_scratches) == (1, 1, 1, 1)
    assert a.groups == {"stripe": 1} and b.groups == {"solid": 1}
    assert (a.in_hand_turns, a.in_hand_converted) == (1, 1) and (b.in_hand_turns, b.in_hand_converted) == (1, 0)
    assert r.final_group("player_0") == "stripe"
    stats = MatchStats.from_records([r], ("a", "b"))
    assert stats.agents[0].as_stripes.games == 1 and stats.agents[0].as_solids.games == 0
    assert "legal breaks" in match_tables(stats) and stats.to_dict()["standard"][1]["break_scratches"] == 1


def test_a_game_left_open_counts_in_neither_group():
    r = _record([_shot("player_0", **{"break": True}, placed=[0.5, 0.3])], winner=None)
    assert r.final_group("player_0") is None
    stats = MatchStats.from_records([r], ("a", "b"))
    assert stats.agents[0].as_solids.games == stats.agents[0].as_stripes.games == 0
    assert stats.standard[0].groups == {"open": 1}


def test_match_under_standard_rules(tmp_path):
    out = tmp_path / "m"
    assert main(["match", "random", "random", "--rules", "standard", "--games", "4", "--seed", "3",
                 "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    records = read_records(out)
    assert len(records) == 4 and all(r.rules == "standard" for r in records)
    breaks = [s for r in records for s in r.shots if s.extra["break"]]
    assert breaks and all(s.extra["placed"] is not None and s.action.cue for s in breaks)
    assert all("called" in s.extra and "groups" in s.extra for r in records for s in r.shots)
    summary = (out / "summary.md").read_text()
    assert "legal breaks" in summary and "ball-in-hand turns converted" in summary
