"""The replay data re-plays the recorded shots exactly; the page is self-contained."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

import agents
from evaluation.game import play_game
from pool_marl.config import GameConfig
from pool_marl.replay import REST_TOLERANCE, replay_data, replay_html, write_replay_html
from evaluation.settings import GameSettings
from pool_marl.table_state import POCKETS, R


def _track(shot, ball):
    t = np.asarray(shot["tracks"][ball], dtype=float).reshape(-1, 2)
    return t / 1e5


def test_resimulated_shots_end_where_the_record_says(random_record):
    data = replay_data(random_record)
    shots = random_record["shots"]
    assert len(data["shots"]) == len(shots) >= 3
    assert data["warnings"] == []
    before = random_record["initial"]
    for rec, s in zip(shots, data["shots"]):
        assert s["rest_error"] <= REST_TOLERANCE
        assert s["after"] == rec["after"] and s["action"] == rec["action"]
        assert s["tracks"], "every shot moves at least the cue ball"
        for b in s["tracks"]:
            xy = _track(s, b)
            assert np.abs(xy[0] - before[b]).max() <= 1e-5  # starts where the table was
            if b not in s["pocketed_frame"]:
                assert np.abs(xy[-1] - rec["rest"][b]).max() <= 1e-5  # stops where it rested
        # fixed time steps: frame k at k * dt, plus the end of the shot
        assert s["n_frames"] == int(s["duration"] // s["dt"]) + 2
        before = rec["after"]


def test_a_pocketed_ball_is_animated_into_its_pocket(pot_record):
    first = pot_record["shots"][0]
    assert first["pocketed"] == [["1", "lb"]]
    s = replay_data(pot_record)["shots"][0]
    assert "1" in s["pocketed_frame"] and "1" not in s["after"]
    end = _track(s, "1")[-1]
    assert np.hypot(*(end - POCKETS["lb"])) < 0.062 + R  # inside the pocket's mouth
    assert s["left"] == {"solid": 0, "stripe": 1, "8": 1}


def test_a_record_that_does_not_replay_is_reported(pot_record):
    bad = copy.deepcopy(pot_record)
    bad["shots"][1]["rest"]["cue"][0] += 1e-6
    with pytest.warns(UserWarning, match="shot 2"):
        data = replay_data(bad)
    assert data["shots"][1]["rest_error"] == pytest.approx(1e-6, rel=1e-3)
    with pytest.warns(UserWarning):
        assert "Re-simulation differs" in replay_html(bad)


def test_page_is_one_self_contained_file(random_record, tmp_path):
    out = write_replay_html(random_record, tmp_path / "sub" / "game.html")
    page = out.read_text()
    assert not re.search(r"""(src|href)\s*=|<link|@import|url\(|https?://""", page)
    blob = re.search(r'<script type="application/json" id="replay-data">(.*?)</script>', page, re.S)
    data = json.loads(blob.group(1))
    assert len(data["shots"]) == len(random_record["shots"])
    assert data["shots"][-1]["after"] == random_record["shots"][-1]["after"]


def test_a_standard_game_replays_with_its_placements_and_calls():
    rec = play_game((agents.make("random", rules="standard"), agents.make("random", rules="standard")), 5,
                    GameSettings(GameConfig(rules="standard"))).to_dict()
    data = replay_data(rec)
    assert data["warnings"] == [] and all(s["rest_error"] <= REST_TOLERANCE for s in data["shots"])
    placed = [s for s in data["shots"] if s["placed"] is not None]
    assert placed and placed[0]["n"] == 1  # the break, from the kitchen
    for s in placed:  # the cue ball starts where it was placed
        assert np.abs(_track(s, "cue")[0] - s["placed"]).max() <= 1e-5
    assert all("called" in s for s in data["shots"])
    last = rec["shots"][-1]["groups"]  # the groups decided at the table, not the rotation's
    assert data["game"]["groups"] == {"player_0": last[0], "player_1": last[1]}
