"""The pool-arena command line."""

from __future__ import annotations

import json

import pytest

from evaluation.cli import _lazy, main


def test_match_then_report(tmp_path, capsys):
    out = tmp_path / "res"
    rc = main(["match", "arena_helpers:Crasher", "random", "--games", "4", "--workers", "1", "--seed", "3",
               "--out", str(out), "--no-progress"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "as breaker" in printed and "| arena_helpers:Crasher | 4 | 0 | 0 | 4 |" in printed
    for f in ("games.jsonl", "match.json", "summary.md", "summary.json", "winrate.png"):
        assert (out / f).exists(), f
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["stats"]["agents"][1]["overall"]["wins"] == 4
    assert main(["report", str(out)]) == 0
    assert "| arena_helpers:Crasher | 4 | 0 | 0 | 4 |" in capsys.readouterr().out


def test_league_command(tmp_path, capsys):
    rc = main(["league", "arena_helpers:Crasher", "random", "--games", "4", "--workers", "1", "--seed", "1",
               "--out", str(tmp_path), "--no-progress"])
    assert rc == 0
    assert "Bradley-Terry" in capsys.readouterr().out
    assert (tmp_path / "arena_helpers_Crasher-vs-random" / "games.jsonl").exists()


def test_bad_arguments_exit_cleanly(tmp_path, capsys):
    assert main(["match", "random", "random", "--games", "6", "--out", str(tmp_path)]) == 2
    assert "multiple of 4" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "nothing")]) == 2
    assert main(["match", "no_such_player", "random", "--games", "4", "--workers", "1",
                 "--out", str(tmp_path / "x")]) == 2
    assert "unknown player 'no_such_player'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_missing_render_module_gives_a_clear_error():
    with pytest.raises(SystemExit, match="replay needs no_such_pkg.replay"):
        _lazy("no_such_pkg.replay", "write_replay_html", "replay")


def test_replay_and_html_report_are_wired(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["match", "arena_helpers:Crasher", "random", "--games", "4", "--workers", "1", "--seed", "3",
                 "--out", str(out), "--no-progress"]) == 0
    assert main(["replay", str(out), "--game", "1", "--out", str(tmp_path / "g1.html")]) == 0
    assert (tmp_path / "g1.html").stat().st_size > 0
    assert main(["replay", str(out / "games.jsonl"), "--game", "9"]) == 2
    assert "no game 9" in capsys.readouterr().err
    assert main(["report", str(out), "--html", "--out", str(tmp_path / "r.html")]) == 0
    assert (tmp_path / "r.html").stat().st_size > 0
    assert main(["report", str(out), "--out", str(tmp_path / "s.html")]) == 2  # --out without --html
    assert "only --html writes" in capsys.readouterr().err and not (tmp_path / "s.html").exists()


def test_play_prints_a_game_shot_by_shot(capsys):
    layout = '{"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.5], "8": [0.7, 1.6]}'
    assert main(["play", "--random", "--seed", "3", "--layout", layout]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("8-ball, classroom rules, seed 3: random#1 (player_0, solids, breaks)")
    assert lines[1].startswith("# 1 player_0") and "[random#1, " in lines[1]
    assert lines[-1].startswith("result: ") and "GAME OVER" in lines[-2]
    assert main(["play", "arena_helpers:Crasher", "random", "--layout", layout]) == 0
    assert "player_0 forfeited: RuntimeError: boom" in capsys.readouterr().out
    assert main(["play", "random"]) == 2
