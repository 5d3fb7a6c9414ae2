"""Data cannot run code or crash the tools: a player directory names only a checkpoint
kind, a broken checkpoint is refused before the first game, a pickled learner state
loads only with the digest written beside it, and a hostile record or config in a
results folder is one line naming the file (and the line), exit code 2."""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
from pathlib import Path

import numpy as np
import pytest
from arena_helpers import SERIAL, SMALL, SMALL_SETTINGS

import agents
import evaluation
from evaluation.cli import main
from pool_marl.wrappers import LearnerView
from training import pickled, ppo, selfplay
from training.learned import LearnedPlayer, save_checkpoint

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ["training/checkpoints/ppo_pot", *(f"benchmarks/results/selfplay/gen_00{k}" for k in range(1, 5))]
VIEW = LearnerView("shots", "discrete")


def _player_dir(tmp_path: Path, meta) -> Path:
    d = tmp_path / "ck"
    d.mkdir()
    (d / "keep.txt").write_text("data")
    (d / "player.json").write_text(json.dumps(meta))
    return d


def _checkpoint(tmp_path: Path) -> Path:
    rng = np.random.default_rng(0)
    layers = [(rng.normal(size=(12, 8)), rng.normal(size=8)), (rng.normal(size=(8, 1)), np.zeros(1))]
    return save_checkpoint(tmp_path / "good", layers, VIEW, {})


def test_a_player_json_naming_shutil_rmtree_deletes_nothing(tmp_path):
    d = _player_dir(tmp_path, {"player": "shutil:rmtree"})
    with pytest.raises(ValueError, match="not a checkpoint kind"):
        agents.make(str(d))
    assert (d / "keep.txt").read_text() == "data"


def test_a_player_json_naming_os_chmod_changes_nothing(tmp_path):
    d = _player_dir(tmp_path, {"player": "os:chmod", "params": {"mode": 0}})
    before = stat.S_IMODE(os.stat(d).st_mode)
    with pytest.raises(ValueError, match="not a checkpoint kind"):
        agents.make(str(d))
    assert stat.S_IMODE(os.stat(d).st_mode) == before


def test_a_player_json_naming_a_module_does_not_import_it(tmp_path, capsys):
    d = _player_dir(tmp_path, {"player": "this:X"})
    with pytest.raises(ValueError, match="not a checkpoint kind"):
        agents.make(str(d))
    assert "Beautiful is better" not in capsys.readouterr().out  # `import this` prints the Zen


def test_a_self_referencing_player_directory_is_one_error(tmp_path):
    d = tmp_path / "ck"
    d.mkdir()
    (d / "player.json").write_text(json.dumps({"player": str(d)}))
    with pytest.raises(ValueError, match="not a checkpoint kind"):
        agents.make(str(d))


@pytest.mark.parametrize("meta", [[1, 2], {"params": {}}, {"player": "learned", "params": [1]},
                                  {"player": "learned", "params": {"path": "/"}},
                                  {"player": "learned", "schema_version": 2}], ids=str)
def test_a_malformed_player_json_is_one_error(tmp_path, meta):
    d = _player_dir(tmp_path, meta)
    with pytest.raises(ValueError, match="player.json"):
        agents.make(str(d))


def test_the_cli_refuses_a_hostile_player_directory_in_one_line(tmp_path, capsys):
    d = _player_dir(tmp_path, {"player": "shutil:rmtree"})
    assert main(["match", str(d), "random", "--games", "4", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "not a checkpoint kind" in err
    assert (d / "keep.txt").exists() and not (tmp_path / "out").exists()


@pytest.mark.parametrize("path", SHIPPED)
def test_shipped_checkpoints_load_by_their_kind(path):
    assert json.loads((ROOT / path / "player.json").read_text()) == {"player": "learned"}
    assert isinstance(agents.make(str(ROOT / path), seed=0), LearnedPlayer)


def test_the_old_module_class_form_of_a_shipped_kind_still_loads(tmp_path):
    d = _checkpoint(tmp_path)
    assert json.loads((d / "player.json").read_text()) == {"schema_version": 1, "player": "learned"}
    (d / "player.json").write_text(json.dumps({"player": "training.learned:LearnedPlayer"}))
    assert isinstance(agents.make(str(d), seed=0), LearnedPlayer)


class _Kind:
    """A checkpoint kind registered at run time: its check refuses a folder without ``ok``."""

    def __init__(self, path, seed=None, scale=1.0):
        self.path, self.scale = path, scale

    def act(self, observation):
        return np.array([self.scale, 0.0, 0.0, 0.0, 0.0])

    @staticmethod
    def check_checkpoint(path):
        if not (Path(path) / "ok").exists():
            raise ValueError("no ok file")


def test_a_kind_registered_at_run_time_is_allowed_and_checked(tmp_path):
    d = _player_dir(tmp_path, {"player": "test_kind", "params": {"scale": 2.0}})
    with pytest.raises(ValueError, match="not a checkpoint kind"):
        agents.make(str(d))
    agents.registry.register_checkpoint("test_kind", _Kind)
    try:
        with pytest.raises(ValueError, match="broken checkpoint.*no ok file"):
            agents.make(str(d))
        (d / "ok").write_text("")
        p = agents.make(str(d), seed=0)
        assert isinstance(p, _Kind) and p.scale == 2.0 and p.path == str(d)
    finally:
        agents.registry.CHECKPOINTS.pop("test_kind")


def _truncate(d: Path) -> None:
    data = (d / "weights.npz").read_bytes()
    (d / "weights.npz").write_bytes(data[: len(data) // 2])


def _reshape(d: Path) -> None:
    with np.load(d / "weights.npz") as z:
        arrays = dict(z)
    arrays["w0"] = np.zeros((13, 8), dtype=np.float32)  # the shots view has 12 features a candidate
    np.savez(d / "weights.npz", **arrays)


def _drop_output(d: Path) -> None:
    with np.load(d / "weights.npz") as z:
        arrays = {k: v for k, v in z.items() if k in ("w0", "b0")}
    np.savez(d / "weights.npz", **arrays)  # 8 outputs where the view needs one logit a candidate


BREAKS = {"missing": lambda d: (d / "weights.npz").unlink(), "truncated": _truncate, "wrong shape": _reshape,
          "wrong outputs": _drop_output, "no settings": lambda d: (d / "settings.json").unlink(),
          "garbled settings": lambda d: (d / "settings.json").write_text("{\"view\": 3}")}


@pytest.mark.parametrize("how", sorted(BREAKS))
def test_a_broken_checkpoint_is_refused_before_the_first_game(tmp_path, capsys, how):
    d = _checkpoint(tmp_path)
    agents.make(str(d), seed=0)  # intact, it loads
    BREAKS[how](d)
    out = tmp_path / "out"
    assert main(["match", str(d), "random", "--games", "4", "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "broken checkpoint" in err, err
    assert not (out / "games.jsonl").exists()


# -- pickled learner states ------------------------------------------------------------------------------


def _pickle(tmp_path: Path, digest: bool) -> Path:
    d = tmp_path / "run"
    d.mkdir(parents=True)
    (d / ppo.AGENT_FILE).write_bytes(b"not really a pickle")
    if digest:
        pickled.write_sidecar(d / ppo.AGENT_FILE, timestep=8)
    return d


def test_a_pickle_with_its_digest_passes_and_one_without_is_refused(tmp_path):
    ours = _pickle(tmp_path / "a", digest=True)
    pickled.check_pickle(ours / ppo.AGENT_FILE)
    assert pickled.read_sidecar(ours / ppo.AGENT_FILE)["timestep"] == 8
    foreign = _pickle(tmp_path / "b", digest=False)
    with pytest.raises(ValueError, match="executes code.*--trust"):
        pickled.check_pickle(foreign / ppo.AGENT_FILE)
    pickled.check_pickle(foreign / ppo.AGENT_FILE, trust=True)


def test_an_altered_pickle_is_refused(tmp_path):
    d = _pickle(tmp_path, digest=True)
    (d / ppo.AGENT_FILE).write_bytes(b"changed since")
    with pytest.raises(ValueError, match="differs"):
        pickled.check_pickle(d / ppo.AGENT_FILE)


def test_the_shipped_learner_state_matches_its_digest():
    pickled.check_pickle(ROOT / "training/checkpoints/ppo_pot" / ppo.AGENT_FILE)


@pytest.mark.parametrize("command", ["selfplay --init", "ppo --resume"])
def test_training_refuses_a_foreign_pickle_in_one_line(tmp_path, capsys, command):
    d = _pickle(tmp_path, digest=False)
    if command == "selfplay --init":
        rc = selfplay.main(["--init", str(d), "--out", str(tmp_path / "sp")])
    else:
        rc = ppo.main(["--resume", "--out", str(d)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.count("\n") == 0 and "executes code" in err and "--trust" in err
    assert not (tmp_path / "sp").exists()


# -- records read back -----------------------------------------------------------------------------------


def _copy(played: Path, tmp_path: Path) -> Path:
    out = tmp_path / "m"
    shutil.copytree(played, out)
    return out


def _edit_line(line: int, edit):
    """Edit record ``line`` (1-based) of games.jsonl: ``edit(text) -> text``."""
    def apply(folder: Path) -> None:
        lines = (folder / "games.jsonl").read_text().splitlines()
        lines[line - 1] = edit(lines[line - 1])
        (folder / "games.jsonl").write_text("\n".join(lines) + "\n")
    return apply


def _edit_record(line: int, edit):
    def text(t: str) -> str:
        d = json.loads(t)
        edit(d)
        return json.dumps(d)
    return _edit_line(line, text)


def _game(value: str):
    return _edit_line(2, lambda t: t.replace('"game":1,', f'"game":{value},', 1))


def _other_labels(d):
    """The record of another match (its labels consistent within the record)."""
    rename = {"random#1": "basic", "random#2": "new"}
    d["players"] = {seat: rename[label] for seat, label in d["players"].items()}
    d["meta"]["agents"] = [rename[label] for label in d["meta"]["agents"]]


def _match_json(edit):
    def apply(folder: Path) -> None:
        d = json.loads((folder / "match.json").read_text())
        edit(d)
        (folder / "match.json").write_text(json.dumps(d))
    return apply


RECORD_CASES = {
    # a hostile edit of a match folder: (edit, what the one-line error says)
    "meta.game 1e400": (_game("1e400"), "games.jsonl:2: record.meta.game: expected a game index"),
    "meta.game null": (_game("null"), "games.jsonl:2: record.meta.game: expected a game index"),
    "meta.game -5": (_game("-5"), "games.jsonl:2: record.meta.game: expected a game index"),
    "meta.game 10**30": (_game(str(10**30)), "games.jsonl:2: record.meta.game: expected a game index"),
    "meta.game 1.5": (_game("1.5"), "games.jsonl:2: record.meta.game: expected a game index"),
    "winner not a seat": (_edit_record(3, lambda d: d.update(winner="player_7")), "games.jsonl:3: record.winner"),
    "labels not match.json's": (_edit_record(1, _other_labels), "games.jsonl:1: record: players"),
    "another match's seed": (_edit_record(1, lambda d: d.update(seed=d["seed"] + 1)), "games.jsonl:1: record: seed"),
    "another ruleset": (_edit_record(2, lambda d: d.update(rules="standard")), "games.jsonl:2: record: rules"),
    "a line 42": (_edit_line(2, lambda t: "42"), "games.jsonl:2: record: expected an object"),
    "meta missing": (_edit_record(4, lambda d: d.pop("meta")), "games.jsonl:4: record: missing field 'meta'"),
    "shots 5": (_edit_record(1, lambda d: d.update(shots=5)), "games.jsonl:1: record.shots: expected a list"),
    "a shot's fouls a number": (_edit_record(1, lambda d: d["shots"][0].update(fouls=3)),
                                r"games.jsonl:1: record.shots\[0\].fouls"),
    "deep nesting": (_edit_line(1, lambda t: "[" * 100_000 + "]" * 100_000), "games.jsonl:1:"),
    "match.json games a string": (_match_json(lambda d: d.update(games="4")), "match.json: not a match config"),
    "match.json games 1e400": (_match_json(lambda d: d.update(games=float("inf"))), "match.json: not a match"),
    "match.json seed null": (_match_json(lambda d: d.update(seed=None)), "match.json: not a match config"),
    "match.json three players": (_match_json(lambda d: d["players"].append(d["players"][0])), "match.json: not a"),
    "match.json same labels": (_match_json(lambda d: d["players"][1].update(label=d["players"][0]["label"])),
                               "match.json: not a match config"),
    "match.json a player 42": (_match_json(lambda d: d["players"].__setitem__(0, 42)), "match.json: not a match"),
    "match.json newer schema": (_match_json(lambda d: d.update(schema_version=9)), "schema_version 9"),
    "match.json a list": (lambda f: (f / "match.json").write_text("[]"), "match.json: not a match config"),
}


@pytest.mark.parametrize("case", sorted(RECORD_CASES))
def test_a_hostile_match_folder_is_one_line_naming_file_and_line(played, tmp_path, capsys, case):
    edit, msg = RECORD_CASES[case]
    folder = _copy(played, tmp_path)
    assert main(["report", str(folder)]) == 0
    capsys.readouterr()
    edit(folder)
    assert main(["report", str(folder)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and re.search(msg, err), err


def test_resuming_on_hostile_records_plays_nothing(played, tmp_path, capsys):
    folder = _copy(played, tmp_path)
    _game("-5")(folder)
    before = (folder / "games.jsonl").read_bytes()
    rc = main(["match", "random", "random", "--games", "8", "--seed", "5", "--workers", "1",
               "--layout", json.dumps({k: list(v) for k, v in SMALL.items()}), "--out", str(folder)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "games.jsonl:2: record.meta.game" in err
    assert (folder / "games.jsonl").read_bytes() == before


def test_a_replay_of_a_hostile_record_is_one_line(played, tmp_path, capsys):
    folder = _copy(played, tmp_path)
    _edit_record(1, lambda d: d.update(winner=0))(folder)
    assert main(["replay", str(folder), "--game", "0", "--out", str(tmp_path / "g.html")]) == 2
    assert "games.jsonl:1: record.winner" in capsys.readouterr().err


def test_a_hostile_league_json_is_one_line(tmp_path, capsys):
    (tmp_path / "league.json").write_text(json.dumps({"kind": "league", "players": [{"spec": "random"}],
                                                      "games": 4, "seed": 0, "settings": {}}))
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "league.json: not a league config" in err


def test_written_records_and_configs_carry_the_schema_version(played):
    for name in ("match.json", "summary.json"):
        assert json.loads((played / name).read_text())["schema_version"] == 1
    assert all(json.loads(line)["schema_version"] == 1 for line in (played / "games.jsonl").read_text().splitlines())


def test_a_league_pair_folder_of_another_match_is_one_line(tmp_path, capsys):
    out = tmp_path / "lg"
    evaluation.run_league(["random", "random", "random"], games=4, seed=2, settings=SMALL_SETTINGS, runner=SERIAL,
                          out=out, progress=False)
    assert main(["report", str(out)]) == 0
    capsys.readouterr()
    pair = out / "random#1-vs-random#2"
    cfg = json.loads((pair / "match.json").read_text())
    cfg["settings"]["decision_timeout"] = 7.0  # the pair's folder claims a match the league did not play
    (pair / "match.json").write_text(json.dumps(cfg))
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "random#1-vs-random#2/match.json: not the match league.json gives" in err
