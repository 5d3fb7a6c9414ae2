"""Mistakes a user makes on the command line: one line on stderr, exit code 2, nothing written."""

from __future__ import annotations

import pytest

from evaluation.cli import main


def _one_line_error(capsys) -> str:
    cap = capsys.readouterr()
    err = cap.err.strip()
    assert "Traceback" not in cap.err and len(err.splitlines()) == 1, cap.err
    return err


@pytest.mark.parametrize("command", ["match", "league"])
def test_a_negative_seed_is_refused_before_anything_is_written(tmp_path, capsys, command):
    out = tmp_path / "run"
    assert main([command, "random", "random", "--games", "4", "--seed", "-1", "--out", str(out), "--no-progress"]) == 2
    assert "--seed: a non-negative integer, got '-1'" in _one_line_error(capsys)
    assert not out.exists()
    assert main(["play", "--random", "--seed", "-1"]) == 2
    assert "--seed: a non-negative integer" in _one_line_error(capsys)


def test_a_negative_seed_from_python_is_refused_before_anything_is_written(tmp_path):
    import evaluation

    with pytest.raises(ValueError, match="seed: a non-negative integer, got -1"):
        evaluation.play_match("random", "random", games=4, seed=-1, out=tmp_path / "run")
    assert not (tmp_path / "run").exists()


def test_a_layout_nested_too_deep_is_one_line(tmp_path, capsys):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    assert main(["match", "random", "random", "--games", "4", "--layout", str(deep), "--out", str(tmp_path / "x")]) == 2
    assert "nested too deep" in _one_line_error(capsys)
    assert main(["play", "--random", "--layout", "[" * 100_000]) == 2
    _one_line_error(capsys)


@pytest.mark.parametrize(("source", "expected"), [
    ('raise RuntimeError("broken at import")\n', "RuntimeError: broken at import at "),
    ("def (\n", "SyntaxError: invalid syntax"),
    ("import sys\nsys.exit(3)\n", "SystemExit: 3"),
])
def test_a_player_module_that_fails_to_import_is_one_line(tmp_path, monkeypatch, capsys, source, expected):
    (tmp_path / "broken_player.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    for argv in (["match", "broken_player:P", "random", "--games", "4", "--out", str(tmp_path / "x")],
                 ["play", "broken_player:P", "random"]):
        assert main(argv) == 2
        err = _one_line_error(capsys)
        assert "cannot load player 'broken_player:P': importing broken_player raised " + expected in err
    assert not (tmp_path / "x").exists()


def test_match_and_league_default_to_the_ignored_runs_folder(tmp_path, monkeypatch, capsys):
    import json

    from arena_helpers import TINY

    monkeypatch.chdir(tmp_path)
    common = ["--games", "4", "--workers", "1", "--seed", "1", "--layout", json.dumps(TINY), "--no-progress"]
    assert main(["match", "random", "random", *common]) == 0
    assert (tmp_path / "runs" / "match" / "games.jsonl").is_file()
    assert main(["league", "random", "random", *common]) == 0
    assert (tmp_path / "runs" / "league" / "league.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs"]


@pytest.mark.parametrize("command", ["play", "match", "league"])
def test_rules_has_help_text(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--rules RULES the ruleset: classroom or standard" in text
