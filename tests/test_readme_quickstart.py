"""The README's first-screen plug-in example works as written: the class, saved as
``my_player.py``, plays a match through ``pool-arena`` from the current folder."""

from __future__ import annotations

import json
import re
from pathlib import Path

from evaluation.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_quickstart_player_plays_a_match(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text.split("<!-- section:quickstart -->")[1].split("<!-- /section:quickstart -->")[0]
    (code,) = re.findall(r"```python\n(.*?)```", section, re.S)
    command = re.search(r"`uv run pool-arena (match [^`]*)`", section).group(1).split()
    (tmp_path / "my_player.py").write_text(code)
    monkeypatch.chdir(tmp_path)
    argv = command[:command.index("--games")] + ["--games", "4", "--workers", "1", "--out", "out"]
    assert main(argv) == 0
    games = [json.loads(line) for line in (tmp_path / "out" / "games.jsonl").read_text().splitlines()]
    assert len(games) == 4 and all(g["forfeit"] is None for g in games)
    assert {g["players"]["player_0"] for g in games} == {"my_player:StraightShooter", "random"}
