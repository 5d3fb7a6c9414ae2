"""Settings and folders: everything is checked before anything is written, a user error
is one line and exit code 2, a folder holds one kind of run, a huge match starts at
once, and a smaller ``--games`` than a folder holds is refused."""

from __future__ import annotations

import itertools
import json

import pytest
from arena_helpers import SERIAL, SMALL, SMALL_SETTINGS

import evaluation
from evaluation import GameSettings, Runner
from evaluation.cli import main
from evaluation.config import GameTask, MatchConfig, PlayerSpec, prepare
from pool_marl.config import GameConfig

LAYOUT = json.dumps(SMALL)


def _one_line_error(capsys, argv, *needles):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in err, err
    return err


@pytest.mark.parametrize("flags,needle", [
    (["--noise", "nan"], "noise: nan"),
    (["--noise", "-1"], "noise: -1.0"),
    (["--noise", "inf"], "noise: inf"),
    (["--layout", '{"cue": [0.5, 0.5], "1": [0.5, 0.51]}'], "overlap"),
    (["--layout", '{"cue": [5, 0.5]}'], "off the playing surface"),
    (["--layout", "[1, 2]"], "layout"),
    (["--rules", "nope"], "rules: unknown ruleset 'nope'"),
    (["--decision-timeout", "nan"], "decision_timeout: nan"),
    (["--decision-timeout", "-3"], "decision_timeout: -3.0"),
    (["--workers", "0"], "workers: "),
    (["--max-events", "0"], "max_events: "),
    (["--games", "6"], "multiple of 4"),
    (["--games", "x"], "--games"),
])
def test_a_bad_setting_is_one_line_and_writes_nothing(tmp_path, capsys, flags, needle):
    out = tmp_path / "m"
    _one_line_error(capsys, ["match", "random", "random", "--out", str(out), "--no-progress", *flags], needle)
    assert not out.exists()  # nothing written


def test_the_corrected_command_then_runs(tmp_path, capsys):
    out = tmp_path / "m"
    common = ["match", "random", "random", "--games", "4", "--workers", "1", "--backend", "serial",
              "--out", str(out), "--no-progress"]
    _one_line_error(capsys, [*common, "--noise", "nan", "--layout", LAYOUT], "noise: nan")
    assert main([*common, "--layout", LAYOUT]) == 0
    assert json.loads((out / "match.json").read_text())["settings"]["noise"] is True
    assert main([*common, "--layout", LAYOUT, "--max-events", "100", "--games", "8"]) == 2  # not this run's
    assert main(["match", "random", "random", "--games", "4", "--backend", "serial", "--out", str(tmp_path / "e"),
                 "--layout", LAYOUT, "--max-events", "100", "--no-progress"]) == 0
    assert {json.loads(line)["meta"]["max_events"] for line in (tmp_path / "e" / "games.jsonl").open()} == {100}


def test_an_unknown_player_is_one_line(tmp_path, capsys):
    _one_line_error(capsys, ["match", "no_such_player", "random", "--out", str(tmp_path / "x")],
                    "unknown player 'no_such_player'")
    assert not (tmp_path / "x").exists()


def test_out_that_is_a_file_or_unwritable(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("mine")
    _one_line_error(capsys, ["match", "random", "random", "--games", "4", "--out", str(f)], "is not a folder")
    assert f.read_text() == "mine"
    _one_line_error(capsys, ["match", "random", "random", "--games", "4", "--out", "/dev/null/results"],
                    "cannot write into /dev/null")
    _one_line_error(capsys, ["league", "random", "random", "--games", "4", "--out", str(f / "sub")],
                    "cannot write into")


def test_a_folder_holds_one_kind_of_run(tmp_path, capsys):
    match, league = tmp_path / "match", tmp_path / "league"
    common = ["--games", "4", "--workers", "1", "--backend", "serial", "--layout", LAYOUT, "--no-progress"]
    assert main(["match", "random", "random", "--out", str(match), *common]) == 0
    assert main(["league", "random", "random", "--out", str(league), *common]) == 0
    capsys.readouterr()
    before = {p: p.read_bytes() for p in [*match.iterdir(), *league.iterdir()] if p.is_file()}
    _one_line_error(capsys, ["league", "random", "random", "--out", str(match), *common], "holds a match, not a league")
    _one_line_error(capsys, ["match", "random", "random", "--out", str(league), *common], "holds a league, not a match")
    assert {p: p.read_bytes() for p in before} == before  # summaries untouched
    with pytest.raises(ValueError, match="holds a match"):
        evaluation.load_league(match)


def test_fewer_games_than_the_folder_holds_is_refused(tmp_path, capsys):
    common = ["match", "random", "random", "--workers", "1", "--backend", "serial", "--seed", "3",
              "--out", str(tmp_path), "--layout", LAYOUT, "--no-progress"]
    assert main([*common, "--games", "12"]) == 0
    capsys.readouterr()
    config = (tmp_path / "match.json").read_text()
    _one_line_error(capsys, [*common, "--games", "8"], "holds 4 recorded games beyond the first 8",
                    "--games 12 or more")
    assert (tmp_path / "match.json").read_text() == config
    assert main([*common, "--games", "12"]) == 0  # the same run still resumes (nothing to play)


def test_a_huge_match_is_scheduled_lazily():
    # 10^9 games: the schedule and the runner take one game at a time.
    config = prepare("match", ["random", "random"], 10**9, 5, SMALL_SETTINGS, None)
    tasks = config.tasks("m", skip={0})
    assert [t.index for t in itertools.islice(tasks, 3)] == [1, 2, 3]

    class Stop(Exception):
        pass

    seen = []

    def on_game(record):
        seen.append(record.index)
        if len(seen) == 3:
            raise Stop

    for runner in (SERIAL, Runner(workers=2)):
        seen.clear()
        with pytest.raises(Stop):
            evaluation.play_match("random", "random", games=10**9, seed=5, settings=SMALL_SETTINGS, runner=runner,
                                  on_game=on_game)
        assert len(seen) == 3


def test_settings_travel_with_every_game():
    # One settings value from the config to every task and record, max_events included.
    s = GameSettings(GameConfig(noise=False, layout=SMALL, max_events=300), decision_timeout=7)
    config = MatchConfig(players=(PlayerSpec("random"), PlayerSpec("random", label="b")), games=4, seed=1, settings=s)
    assert MatchConfig.from_dict(json.loads(json.dumps(config.to_dict()))) == config
    tasks = list(config.tasks("m"))
    assert all(isinstance(t, GameTask) and t.settings is s for t in tasks)
    res = evaluation.play_match("random", "random", games=4, seed=1, settings=s, runner=SERIAL)
    assert all(r.meta["max_events"] == 300 and r.noise is False for r in res.records)


def test_old_flat_match_json_is_refused_and_migrates(tmp_path):
    from evaluation.config import upgrade_config

    old = {"kind": "match", "players": [{"spec": "random", "params": {}, "label": "a"},
                                        {"spec": "random", "params": {}, "label": "b"}],
           "games": 4, "seed": 2, "noise": False, "rules": "classroom", "decision_timeout": 60.0, "layout": None}
    with pytest.raises(ValueError, match="settings at the top level.*pool-arena migrate DIR"):
        MatchConfig.from_dict(old)
    assert MatchConfig.from_dict(upgrade_config(old)).settings == GameSettings(GameConfig(noise=False), decision_timeout=60.0)


def test_a_folder_in_use_by_another_run_is_one_line_and_untouched(tmp_path, capsys):
    """A second run on a folder another run is writing (here: its records held open by a
    writer, as a running match holds them) stops at once, changing nothing there."""
    from evaluation.records import RecordWriter

    common = ["--games", "4", "--workers", "1", "--backend", "serial", "--layout", LAYOUT, "--no-progress"]
    match, league = tmp_path / "match", tmp_path / "league"
    assert main(["match", "random", "random", "--out", str(match), *common]) == 0
    assert main(["league", "random", "random", "--out", str(league), *common]) == 0
    capsys.readouterr()
    (pair,) = [p for p in league.iterdir() if p.is_dir()]
    for argv, held in ((["match", "random", "random", "--games", "8"], match),
                       (["league", "random", "random", "--games", "8"], pair)):
        out = match if argv[0] == "match" else league
        before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
        with RecordWriter(held / "games.jsonl"):
            _one_line_error(capsys, [*argv, "--out", str(out), *common[2:]], "being written by another run")
        assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert main(["match", "random", "random", "--out", str(match), *common[:1], "8", *common[2:]]) == 0  # free again
