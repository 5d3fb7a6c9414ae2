"""``pool-arena verify``: a real match's records replay to themselves; a hand edit is
caught at its first difference; a broken file is one line."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from evaluation.cli import main
from evaluation.verify import verify_folder


def _match(out: Path, *players: str) -> Path:
    assert main(["match", *players, "--games", "4", "--workers", "1", "--seed", "5", "--out", str(out),
                 "--no-progress"]) == 0
    return out


@pytest.fixture(scope="module")
def played(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("verify")
    assert main(["league", "random", "random", "--games", "4", "--workers", "1", "--seed", "2",
                 "--out", str(root / "league"), "--no-progress"]) == 0
    return {
        "match": _match(root / "match", "random", "random"),
        "forfeit": _match(root / "forfeit", "arena_helpers:Crasher", "random"),
        "league": root / "league",
    }


def _lines(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "games.jsonl").read_text().splitlines()]


def _edited(src: Path, tmp_path: Path, edit) -> Path:
    """A copy of ``src`` with ``edit(records)`` applied to its records."""
    dst = tmp_path / "edited"
    shutil.copytree(src, dst)
    records = _lines(dst)
    edit(records)
    (dst / "games.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    return dst


def test_a_real_match_verifies(played, capsys):
    assert main(["verify", str(played["match"])]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and "4 games" in out[0] and "agrees" in out[0]
    verdict = verify_folder(played["match"])
    assert verdict.ok and verdict.shots == sum(len(r["shots"]) for r in _lines(played["match"]))


def test_forfeited_games_verify_up_to_the_forfeit(played):
    records = _lines(played["forfeit"])
    assert any(r["forfeit"] for r in records)
    assert verify_folder(played["forfeit"]).ok


def test_a_league_folder_verifies_each_pair(played):
    verdict = verify_folder(played["league"])
    assert verdict.ok and verdict.games == 4


def _first_shot(records, where) -> tuple[int, int]:
    """(record index, shot index) of the first shot satisfying ``where``."""
    for i, r in enumerate(records):
        for k, s in enumerate(r["shots"]):
            if where(s):
                return i, k
    raise AssertionError("no such shot in the match")


def test_an_edited_pocketed_list_is_caught_at_its_shot(played, tmp_path, capsys):
    at = {}

    def edit(records):
        i, k = _first_shot(records, lambda s: s["pocketed"])
        records[i]["shots"][k]["pocketed"] = []
        at.update(game=records[i]["meta"]["game"], shot=k + 1)

    folder = _edited(played["match"], tmp_path, edit)
    verdict = verify_folder(folder)
    assert len(verdict.differences) == 1
    d = verdict.differences[0]
    assert (d.game, d.shot, d.field, d.recorded) == (at["game"], at["shot"], "pocketed", [])
    assert d.replayed
    assert main(["verify", str(folder)]) == 1
    out = capsys.readouterr().out
    assert f"game {at['game']} shot {at['shot']}: pocketed: recorded []" in out


def test_an_edited_winner_is_caught(played, tmp_path):
    def edit(records):
        r = next(r for r in records if r["winner"] is not None)
        r["winner"] = "player_1" if r["winner"] == "player_0" else "player_0"
        edit.game, edit.winner = r["meta"]["game"], r["winner"]

    verdict = verify_folder(_edited(played["match"], tmp_path, edit))
    [d] = verdict.differences
    assert (d.game, d.shot, d.field, d.recorded) == (edit.game, None, "winner", edit.winner)
    assert d.replayed != edit.winner


def test_an_edited_action_is_caught_as_not_the_seeded_noise(played, tmp_path):
    def edit(records):
        shot = records[1]["shots"][2]
        shot["action"]["V0"] = shot["action"]["V0"] + 0.01
        edit.game, edit.recorded = records[1]["meta"]["game"], shot["action"]

    [d] = verify_folder(_edited(played["match"], tmp_path, edit)).differences
    assert (d.game, d.shot, d.field, d.recorded) == (edit.game, 3, "action", edit.recorded)
    assert d.replayed["V0"] == pytest.approx(edit.recorded["V0"] - 0.01)


def test_an_edited_end_of_a_forfeit_is_caught(played, tmp_path):
    def edit(records):
        r = next(r for r in records if r["forfeit"] and r["shots"])
        r["forfeit"]["shot"] += 1
        edit.game = r["meta"]["game"]

    [d] = verify_folder(_edited(played["forfeit"], tmp_path, edit)).differences
    assert (d.game, d.shot, d.field) == (edit.game, None, "forfeit.shot")


@pytest.mark.parametrize("line", ["not json at all", '{"seed": 1}', "[1, 2, 3]"])
def test_a_garbage_record_is_one_line_on_stderr(played, tmp_path, capsys, line):
    folder = tmp_path / "garbage"
    shutil.copytree(played["match"], folder)
    with open(folder / "games.jsonl", "a") as f:
        f.write(line + "\n")
    assert main(["verify", str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pool-arena: ") and "games.jsonl:5" in err[0]


def test_not_a_results_folder_is_one_line(tmp_path, capsys):
    assert main(["verify", str(tmp_path)]) == 2
    assert "not a pool-arena results folder" in capsys.readouterr().err
    assert main(["verify", str(tmp_path / "missing")]) == 2


def test_an_edited_requested_action_is_caught_by_the_seeded_noise(played, tmp_path):
    """The played action must be requested + the seed's draw: a record claiming another
    request for the same played shot is caught."""
    def edit(records):
        records[0]["shots"][1]["requested"][0] += 0.01
        edit.game, edit.recorded = records[0]["meta"]["game"], records[0]["shots"][1]["action"]

    [d] = verify_folder(_edited(played["match"], tmp_path, edit)).differences
    assert (d.game, d.shot, d.field, d.recorded) == (edit.game, 2, "action", edit.recorded)


def test_a_moved_ball_is_caught_and_a_last_digit_is_not(played, tmp_path):
    def edit(by):
        def apply(records):
            shot = records[2]["shots"][0]
            ball = next(iter(shot["after"]))
            shot["after"][ball][0] += by
            apply.game = records[2]["meta"]["game"]
        return apply

    moved = edit(1e-6)
    [d] = verify_folder(_edited(played["match"], tmp_path / "a", moved)).differences
    assert (d.game, d.shot, d.field) == (moved.game, 1, "after")
    assert verify_folder(_edited(played["match"], tmp_path / "b", edit(1e-12))).ok


def test_a_record_without_rest_tables_is_checked_on_the_rest(played, tmp_path):
    """Older records kept no ``rest``: the other fields are still replayed and checked."""
    def drop_rest(records):
        for r in records:
            for s in r["shots"]:
                s["rest"] = None

    assert verify_folder(_edited(played["match"], tmp_path / "a", drop_rest)).ok

    def and_edit(records):
        drop_rest(records)
        records[0]["shots"][0]["fouls"] = ["no_rail"]

    [d] = verify_folder(_edited(played["match"], tmp_path / "b", and_edit)).differences
    assert (d.shot, d.field, d.recorded) == (1, "fouls", ["no_rail"])
