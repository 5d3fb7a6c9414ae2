"""Data cannot run code or crash the tools: a player directory names only a checkpoint
kind, a broken checkpoint is refused before the first game, a pickled learner state
loads only with the digest written beside it."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

import agents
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
                                  {"player": "learned", "params": {"path": "/"}}], ids=str)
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
    (d / "player.json").write_text(json.dumps({"player": "training.learned:LearnedPlayer"}))
    assert isinstance(agents.make(str(d), seed=0), LearnedPlayer)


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
