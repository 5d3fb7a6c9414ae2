"""A player needs only ``act``; a summary's tables stay well formed whatever was played."""

from __future__ import annotations

import json
import re

import pytest

from arena_helpers import SERIAL, TINY, OnlyAct

import evaluation
from evaluation import GameSettings
from evaluation.cli import main
from evaluation.game import play_game
from pool_marl.config import GameConfig


def test_a_player_with_only_act_plays_a_game():
    r = play_game((OnlyAct(), evaluation.config.PlayerSpec("random").build()), 3, GameSettings(GameConfig(layout=TINY)))
    assert r.forfeit is None and r.shots
    assert r.players["player_0"] == "OnlyAct"


@pytest.mark.parametrize("isolation", ["none", "auto"])  # auto: the CLI's default, a player process each
def test_a_class_with_only_act_plays_a_match_from_the_command_line(tmp_path, capsys, isolation):
    out = tmp_path / "m"
    rc = main(["match", "arena_helpers:OnlyAct", "random", "--games", "4", "--workers", "1", "--seed", "1",
               "--layout", json.dumps(TINY), "--out", str(out), "--no-progress", "--isolation", isolation])
    assert rc == 0
    records = [json.loads(line) for line in (out / "games.jsonl").read_text().splitlines()]
    assert len(records) == 4 and not any(r["forfeit"] for r in records)
    assert "Forfeit reasons" not in capsys.readouterr().out


def _cells(row: str) -> int:
    return len(re.split(r"(?<!\\)\|", row.strip())) - 2


def test_every_summary_table_row_has_its_header_s_columns(tmp_path):
    # Both players crash at their first decision: no shot played, so no foul kind either.
    crasher = evaluation.PlayerSpec("arena_helpers:Crasher", {"crash_at": 0})
    m = evaluation.play_match(crasher, crasher, games=4, seed=2, runner=SERIAL, out=tmp_path,
                              settings=GameSettings(GameConfig(layout=TINY)))
    assert all(r.forfeit and not r.shots for r in m.records)
    text = (tmp_path / "summary.md").read_text()
    tables = re.findall(r"(?m)^(\|.*\|\n\|[-|]+\|\n(?:\|.*\|\n?)*)", text)
    assert any("shots with a foul" in t for t in tables)
    for t in tables:
        rows = t.strip().splitlines()
        assert {_cells(r) for r in rows} == {_cells(rows[0])}, t


def test_league_progress_lines_name_the_pair(tmp_path, capsys):
    evaluation.run_league(["random", "arena_helpers:OnlyAct", "arena_helpers:Crasher"], games=4, seed=1, out=tmp_path,
                          settings=GameSettings(GameConfig(layout=TINY)), runner=SERIAL, progress=True)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 12
    pairs = {"random vs arena_helpers:OnlyAct", "random vs arena_helpers:Crasher",
             "arena_helpers:OnlyAct vs arena_helpers:Crasher"}
    for line in lines:
        assert line.startswith("league: ") and any(f"({p}: " in line for p in pairs), line
    assert "(random vs arena_helpers:Crasher: 4/4 random " in "\n".join(lines)
