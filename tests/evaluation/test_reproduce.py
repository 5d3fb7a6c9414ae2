"""The summary's "Resume or reproduce" command is generated from the stored settings:
parsed back it gives the same match, and run it resumes the folder or plays the same
games into another."""

from __future__ import annotations

import argparse
import json
import re
import shlex

import pytest
from arena_helpers import TINY, strip_times

import evaluation
from evaluation import GameSettings
from evaluation.cli import _parser, main
from evaluation.config import MatchConfig, PlayerSpec, load_config, prepare
from evaluation.records import read_records
from evaluation.results import load_match
from evaluation.report import SUMMARY_MD, reproduce_command
from evaluation.sprt import Sprt
from pool_marl.config import GameConfig, add_game_options


def printed_command(folder) -> list[str]:
    """The summary's command as argv (``pool-arena`` dropped)."""
    text = (folder / SUMMARY_MD).read_text()
    command = re.search(r"Resume or reproduce: `([^`]+)`", text).group(1)
    argv = shlex.split(command)
    assert argv[0] == "pool-arena"
    return argv[1:]


def parsed_config(argv: list[str]) -> MatchConfig:
    """The match the CLI builds from ``argv`` (as ``pool-arena match`` does, writing nothing)."""
    args = _parser().parse_args(argv)
    return prepare("match", args.players, args.games, args.seed, GameSettings.from_args(args), None)


SETTINGS = {
    "layout": GameSettings(GameConfig(layout=TINY)),
    "max_events": GameSettings(GameConfig(max_events=300)),
    "dict noise": GameSettings(GameConfig(noise={"V0": 0.2, "phi": 0.05})),
    "scaled noise": GameSettings(GameConfig(noise=0.5)),
    "noise off": GameSettings(GameConfig(noise=False)),
    "zero noise": GameSettings(GameConfig(noise=0.0)),
    "standard rules": GameSettings(GameConfig(rules="standard")),
    "clocks": GameSettings(decision_timeout=None, time_per_game=30.5),
    "all at once": GameSettings(GameConfig(noise={"b": 0.01}, layout=TINY, max_events=250, rules="standard"),
                                decision_timeout=7.25),
}


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_the_command_parses_back_to_the_stored_match(name):
    config = MatchConfig(players=(PlayerSpec("random"), PlayerSpec("basic")), games=8, seed=11,
                         settings=SETTINGS[name])
    stored = MatchConfig.from_dict(json.loads(json.dumps(config.to_dict())))  # as match.json gives it back
    command = reproduce_command(evaluation.MatchResult(config=stored, records=[], stats=None))
    argv = shlex.split(command)[1:]
    assert argv[-2:] == ["--out", "DIR"]
    assert parsed_config(argv) == config


def test_the_command_of_a_sprt_match_with_a_negative_bound_parses():
    config = MatchConfig(players=(PlayerSpec("random"), PlayerSpec("basic")), games=8, seed=1)
    sprt = type("Status", (), {"test": Sprt(-100.0, 0.0, 0.1, 0.05)})()
    argv = shlex.split(reproduce_command(evaluation.MatchResult(config=config, records=[], stats=None, sprt=sprt)))
    args = _parser().parse_args(argv[1:])
    assert Sprt.from_text(args.sprt, args.alpha, args.beta) == sprt.test


def test_players_the_command_line_cannot_name_get_no_command():
    with_params = MatchConfig(players=(PlayerSpec("random", {"seed": 3}), PlayerSpec("basic")), games=4, seed=1)
    spaced = MatchConfig(players=(PlayerSpec("random", label="my player"), PlayerSpec("basic")), games=4, seed=1)
    for config in (with_params, spaced):
        assert config.command() is None
    relabelled = MatchConfig(players=(PlayerSpec("random", label="me"), PlayerSpec("basic")), games=4, seed=1)
    assert relabelled.command()[1:3] == ["me=random", "basic"]  # LABEL=PLAYER
    assert parsed_config(relabelled.command()) == relabelled
    same_twice = MatchConfig(players=(PlayerSpec("random", label="random#1"), PlayerSpec("random", label="random#2")),
                             games=4, seed=1)
    assert same_twice.command() is not None  # the CLI labels them so itself


def test_the_printed_command_resumes_and_reproduces_a_real_run(tmp_path):
    """Layout, event cap and a dict noise: the command the summary prints resumes the
    folder (nothing refused, nothing played) and plays the same games into another."""
    out = tmp_path / "first"
    layout = json.dumps(TINY)
    noise = '{"V0": 0.2, "phi": 0.05}'
    assert main(["match", "random", "random", "--games", "4", "--seed", "3", "--layout", layout,
                 "--max-events", "400", "--noise", noise, "--backend", "serial", "--out", str(out),
                 "--no-progress"]) == 0
    argv = printed_command(out)
    assert {"--layout", "--max-events", "--noise"} <= set(argv)
    assert parsed_config([a if a != "DIR" else str(out) for a in argv]) == load_config(out)
    before = (out / "games.jsonl").read_bytes()
    assert main([a if a != "DIR" else str(out) for a in argv] + ["--backend", "serial", "--no-progress"]) == 0
    assert (out / "games.jsonl").read_bytes() == before  # resumed: nothing to play
    again = tmp_path / "again"
    assert main([a if a != "DIR" else str(again) for a in argv] + ["--backend", "serial", "--no-progress"]) == 0
    assert strip_times(read_records(again / "games.jsonl")) == strip_times(read_records(out / "games.jsonl"))


def test_the_training_and_arena_options_are_one_declaration():
    parser = argparse.ArgumentParser()
    add_game_options(parser, ("noise", "rules", "layout", "max_events", "reward", "shaped_scale"))
    config = GameConfig(noise=0.25, rules="standard", layout=TINY, max_events=99, reward="shaped", shaped_scale=0.5)
    assert GameConfig.from_args(parser.parse_args(config.to_args())) == config
    assert GameConfig.from_args(parser.parse_args([])) == GameConfig()


def test_a_summary_written_by_the_match_names_its_settings(played):
    assert load_match(played).config.command() is not None
    assert parsed_config([a if a != "DIR" else "x" for a in printed_command(played)]) == load_config(played)

