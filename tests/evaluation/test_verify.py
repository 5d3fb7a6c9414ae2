"""``pool-arena verify``: every recorded game replays from its seed and recorded actions
to its record; an edited record is caught, with its first difference."""

from __future__ import annotations

import json

from arena_helpers import SERIAL, SMALL

import evaluation
from evaluation import GameSettings
from evaluation.cli import main


def _match(folder, rules="classroom"):
    return evaluation.play_match("random", "random", games=4, seed=5, out=folder, runner=SERIAL,
                                 settings=GameSettings(layout=SMALL if rules == "classroom" else None, rules=rules))


def _edit(folder, edit):
    path = folder / "games.jsonl"
    lines = [json.loads(ln) for ln in path.read_text().splitlines()]
    edit(lines)
    path.write_text("".join(json.dumps(r) + "\n" for r in lines))


def test_a_played_match_verifies(tmp_path, capsys):
    _match(tmp_path / "m")
    assert main(["verify", str(tmp_path / "m")]) == 0
    assert "4 games replayed, every record matches its replay" in capsys.readouterr().out


def test_an_edited_shot_is_caught(tmp_path, capsys):
    _match(tmp_path / "m")

    def edit(records):
        shot = records[1]["shots"][0]
        shot["pocketed"] = [["8", "lb"]]

    _edit(tmp_path / "m", edit)
    assert main(["verify", str(tmp_path / "m")]) == 1
    out = capsys.readouterr().out
    assert "shot 0: pocketed: recorded [['8', 'lb']]" in out and "1 differ from their record" in out


def test_an_edited_result_is_caught(tmp_path, capsys):
    res = _match(tmp_path / "m")
    k = next(i for i, r in enumerate(res.records) if r["winner"] and not r["forfeit"])

    def edit(records):
        r = next(r for r in records if r["meta"]["game"] == res.records[k]["meta"]["game"])
        r["winner"] = "player_1" if r["winner"] == "player_0" else "player_0"

    _edit(tmp_path / "m", edit)
    assert main(["verify", str(tmp_path / "m")]) == 1
    assert "result: recorded" in capsys.readouterr().out


def test_standard_rules_and_noise_verify(tmp_path):
    _match(tmp_path / "s", rules="standard")
    assert main(["verify", str(tmp_path / "s")]) == 0
