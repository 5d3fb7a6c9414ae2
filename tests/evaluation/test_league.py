"""Leagues: Bradley-Terry ratings with intervals, the head-to-head matrix, resume."""

from __future__ import annotations

import math

import numpy as np
import pytest
from arena_helpers import SERIAL, SMALL, SMALL_SETTINGS

import evaluation
from evaluation import runner
from evaluation.results import ELO, bradley_terry, load_league
from evaluation.report import report_text


def test_bradley_terry_two_players_matches_the_closed_form():
    # A took 3 of 4 points from B; with one virtual draw: p = 3.5 / 5.
    score = np.array([[0, 3.0], [1.0, 0]])
    games = np.array([[0, 4], [4, 0]])
    (ra, sa), (rb, sb) = bradley_terry(["A", "B"], score, games)
    p = 3.5 / 5
    assert ra - rb == pytest.approx(400 * math.log10(p / (1 - p)), abs=1e-6)
    assert ra == pytest.approx(-rb)
    assert sa == pytest.approx(sb) == pytest.approx(ELO * 0.5 / math.sqrt(5 * p * (1 - p)), rel=1e-6)


def test_bradley_terry_orders_players_and_keeps_the_unbeaten_finite():
    # C beats everyone always, A and B are even.
    score = np.array([[0, 5, 0], [5, 0, 0], [10, 10, 0]], dtype=float)
    games = np.array([[0, 10, 10], [10, 0, 10], [10, 10, 0]], dtype=float)
    (ra, _), (rb, _), (rc, sc) = bradley_terry("ABC", score, games)
    assert ra == pytest.approx(rb, abs=1e-6) and rc > ra + 300 and math.isfinite(rc)
    assert ra + rb + rc == pytest.approx(0, abs=1e-6) and sc > 0


def test_league_round_robin(tmp_path, monkeypatch):
    players = ["random", "random", "arena_helpers:Crasher"]
    res = evaluation.run_league(players, games=4, seed=5, runner=SERIAL, out=tmp_path, settings=SMALL_SETTINGS)
    labels = res.config.labels
    assert labels == ("random#1", "random#2", "arena_helpers:Crasher")
    assert sorted(res.matches) == [(0, 1), (0, 2), (1, 2)]
    assert all(len(m.records) == 4 for m in res.matches.values())
    h = res.head_to_head
    for i in range(3):
        assert h[i][i] is None
        for j in range(3):
            if i != j:
                assert h[i][j] + h[j][i] == pytest.approx(1.0)
    assert h[0][2] == 1.0 and h[1][2] == 1.0  # the crasher forfeits every game
    assert res.ratings[-1].label == "arena_helpers:Crasher"
    assert all(r.lo < r.rating < r.hi for r in res.ratings)
    assert sum(r.tally.games for r in res.ratings) == 2 * 12
    for f in ("league.json", "summary.md", "summary.json", "random#1-vs-random#2/games.jsonl",
              "random#1-vs-random#2/summary.md"):
        assert (tmp_path / f).exists(), f
    again = load_league(tmp_path)
    assert [r.rating for r in again.ratings] == pytest.approx([r.rating for r in res.ratings])
    text = report_text(tmp_path)
    assert "Bradley-Terry" in text and "Head to head" in text
    assert "random#1 vs random#2" in report_text(tmp_path / "random#1-vs-random#2")

    played = []
    monkeypatch.setattr(runner, "run_task", lambda t: played.append(t) or {})
    evaluation.run_league(players, games=4, seed=5, runner=SERIAL, out=tmp_path, settings=SMALL_SETTINGS)
    assert played == []  # a finished league resumes to nothing to play
    assert len((tmp_path / "random#1-vs-random#2" / "games.jsonl").read_text().splitlines()) == 4
