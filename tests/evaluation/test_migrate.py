"""``pool-arena migrate DIR``: the one reader of old record forms. The loaders refuse
those forms with a line naming the command; the command rewrites them atomically,
keeping a backup, and refuses what it cannot upgrade without changing anything."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import evaluation
from evaluation.cli import main
from evaluation.report import report_text


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _make_old(folder: Path) -> None:
    """The folder as an older pool_marl wrote it: no schema_version, the settings at
    the top of match.json, shots naming only their agent."""
    cfg = json.loads((folder / "match.json").read_text())
    del cfg["schema_version"]
    cfg.update(cfg.pop("settings"))
    (folder / "match.json").write_text(json.dumps(cfg, indent=2))
    lines = []
    for line in (folder / "games.jsonl").read_text().splitlines():
        d = json.loads(line)
        del d["schema_version"]
        for s in d["shots"]:
            del s["shooter"]
        lines.append(json.dumps(d, separators=(",", ":")))
    (folder / "games.jsonl").write_text("\n".join(lines) + "\n")


@pytest.fixture
def old(played, tmp_path):
    folder = tmp_path / "old"
    shutil.copytree(played, folder)
    _make_old(folder)
    return folder


def test_old_forms_are_refused_with_a_line_naming_the_migration(old, capsys):
    assert main(["report", str(old)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "match.json" in err and "pool-arena migrate DIR" in err
    cfg = json.loads((old / "match.json").read_text())
    (old / "match.json").write_text(json.dumps({**{k: v for k, v in cfg.items() if k not in
                                                   evaluation.GameSettings().to_dict()}, "settings": {}}))
    assert main(["report", str(old)]) == 2
    err = capsys.readouterr().err.strip()
    assert "games.jsonl:1: record.shots[0]: no 'shooter'" in err and "pool-arena migrate DIR" in err


def test_migrate_rewrites_an_old_folder_into_the_current_one_with_backups(played, old, capsys):
    before = _files(old)
    assert main(["migrate", str(old)]) == 0
    assert "migrated" in capsys.readouterr().out
    assert (old / "games.jsonl.bak").read_bytes() == before["games.jsonl"]
    assert (old / "match.json.bak").read_bytes() == before["match.json"]
    for name in ("games.jsonl", "match.json"):  # exactly what this version writes
        assert (old / name).read_text() == (played / name).read_text(), name
    assert report_text(old) == report_text(played)
    migrated = _files(old)
    assert main(["migrate", str(old)]) == 0  # a second run: nothing to do
    assert "already in the current format" in capsys.readouterr().out
    assert _files(old) == migrated


def test_migrate_refuses_what_it_cannot_upgrade_and_changes_nothing(old, capsys):
    lines = (old / "games.jsonl").read_text().splitlines()
    lines[2] = lines[2].replace('"winner":"player_', '"winner":"nobody_', 1).replace('"winner":null', '"winner":3')
    (old / "games.jsonl").write_text("\n".join(lines) + "\n")
    before = _files(old)
    assert main(["migrate", str(old)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "games.jsonl:3: cannot migrate" in err
    assert _files(old) == before  # no backup, no rewrite


def test_migrate_never_overwrites_an_earlier_backup(old, capsys):
    (old / "games.jsonl.bak").write_text("an earlier backup")
    before = _files(old)
    assert main(["migrate", str(old)]) == 2
    assert "games.jsonl.bak exists" in capsys.readouterr().err
    assert _files(old) == before


def test_migrate_refuses_a_folder_that_is_not_a_run(tmp_path, capsys):
    assert main(["migrate", str(tmp_path)]) == 2
    assert "not a pool-arena results folder" in capsys.readouterr().err
