"""Growing a league from the command line: players named ``LABEL=PLAYER``, the stored
run's settings and games as the defaults, only the new pairs played."""

from __future__ import annotations

import json

from arena_helpers import TINY

from evaluation.cli import main
from evaluation.config import PlayerSpec, load_config

FIRST = ["--games", "4", "--seed", "2", "--layout", json.dumps(TINY), "--decision-timeout", "0",
         "--backend", "serial", "--no-progress"]


def lines(path):
    return path.read_text().splitlines()


def test_a_player_added_to_a_league_folder_plays_only_its_pairs_with_the_stored_settings(tmp_path, capsys):
    out = tmp_path / "league"
    assert main(["league", "random", "rand=agents.random_agent:RandomAgent", *FIRST, "--out", str(out)]) == 0
    old = (out / "random-vs-rand" / "games.jsonl").read_bytes()
    stored = load_config(out)
    assert stored.labels == ("random", "rand") and stored.settings.decision_timeout is None
    capsys.readouterr()
    # No --games, --layout, --decision-timeout or --seed: the stored run's.
    assert main(["league", "newcomer=random", "--backend", "serial", "--no-progress", "--out", str(out)]) == 0
    grown = load_config(out)
    assert grown.labels == ("random", "rand", "newcomer")
    assert (grown.games, grown.seed, grown.settings) == (stored.games, stored.seed, stored.settings)
    assert (out / "random-vs-rand" / "games.jsonl").read_bytes() == old  # not played again
    assert len(lines(out / "random-vs-newcomer" / "games.jsonl")) == 4
    assert len(lines(out / "rand-vs-newcomer" / "games.jsonl")) == 4
    assert "| newcomer |" in capsys.readouterr().out
    # The stored players named again (by label, or by spec without a label) resume it: nothing to play.
    before = {p: (out / p / "games.jsonl").read_bytes() for p in ("random-vs-newcomer", "rand-vs-newcomer")}
    assert main(["league", "random", "newcomer=random", "--backend", "serial", "--no-progress",
                 "--out", str(out)]) == 0
    assert {p: (out / p / "games.jsonl").read_bytes() for p in before} == before


def test_a_league_folder_refuses_other_settings_and_a_label_taken_by_another_player(tmp_path, capsys):
    out = tmp_path / "league"
    assert main(["league", "random", "rand=random", *FIRST, "--out", str(out)]) == 0
    capsys.readouterr()
    cases = [
        (["x=random", "--decision-timeout", "30"], "holds a different run (settings:"),
        (["x=random", "--games", "8", "--seed", "3"], "holds a different run (seed:"),
        (["rand=basic"], "'rand' is 'random' in the league"),
        (["solo="], "names no player after its label 'solo'="),
    ]
    for argv, message in cases:
        rc = main(["league", *argv, "--backend", "serial", "--no-progress", "--out", str(out)])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and message in err and err.splitlines() == [err], (argv, err)
    assert load_config(out).labels == ("random", "rand")  # nothing was added


def test_labels_on_the_command_line():
    assert PlayerSpec.from_text("gen_002=runs/sp/gen_002") == PlayerSpec("runs/sp/gen_002", label="gen_002")
    for text in ("runs/a=b", "./a=b", "exec:./engine --depth=2", "module:Class"):
        assert PlayerSpec.from_text(text) == PlayerSpec(text)  # a path or a command, never a label
    assert PlayerSpec.from_text("me=exec:./engine --depth=2") == PlayerSpec("exec:./engine --depth=2", label="me")
    for spec in (PlayerSpec("random"), PlayerSpec("random", label="me"), PlayerSpec("exec:./e --x=1", label="e#2")):
        assert PlayerSpec.from_text(spec.text()) == spec
    assert PlayerSpec("random", label="my player").text() is None
