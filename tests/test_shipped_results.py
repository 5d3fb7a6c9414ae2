"""Every committed result folder ships what its command needs to resume, or
``benchmarks/results/README.md`` names it and the command that plays it again.

A match folder resumes when it holds ``match.json``, a command line for it, and every
game's checked record (then the command plays no game again; ``-m slow`` runs each on
a copy and checks just that). A checkpoint of ``training.ppo`` resumes when its
``config.json``, learner state and digest pass the checks ``--resume`` makes.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from evaluation.config import MatchConfig, load_config
from evaluation.records import read_records, unique_by_game

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
INDEX = RESULTS / "README.md"
PPO_POT = ROOT / "training" / "checkpoints" / "ppo_pot"


def tracked_folders() -> list[Path]:
    names = subprocess.run(["git", "ls-files", "benchmarks/results", "training/checkpoints"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    folders = {(ROOT / n).parent for n in names}
    return sorted(f for f in folders if f not in (RESULTS, ROOT / "training" / "checkpoints"))


def listed() -> set[Path]:
    """The folders the index says cannot be resumed: those a list item starts with
    (``- `a/`, `b/`: why and the command``)."""
    heads = [line[2:].split("`:")[0] for line in INDEX.read_text().splitlines() if line.startswith("- `")]
    return {RESULTS / m.rstrip("/") for head in heads for m in re.findall(r"`([\w./-]+/)", head)}


def match_folders() -> list[Path]:
    return [f for f in tracked_folders() if (f / "match.json").is_file()]


def ppo_checkpoint(folder: Path) -> bool:
    settings = folder / "settings.json"
    return settings.is_file() and "training.ppo" in json.loads(settings.read_text()).get("command", "")


def checkpoint_kind(folder: Path) -> str | None:
    meta = folder / "player.json"
    return json.loads(meta.read_text()).get("player") if meta.is_file() else None


def expert_run(folder: Path) -> bool:
    """A ``training.expert`` run folder: it resumes with its ``config.json`` (finished
    self-play games, fits and matches kept), so everything inside it is covered."""
    return (folder / "config.json").is_file() and (folder / "best.json").is_file()


def expert_seeds(folder: Path) -> bool:
    """A ``training.expert --seeds`` folder: its seeds' runs resume (``--resume``)."""
    return any(expert_run(f) for f in folder.glob("seed_*"))


def value_checkpoint_problem(folder: Path) -> str | None:
    """Why a shipped learned-value checkpoint is not a generation of a shipped run:
    its ``run.json`` names the run folder and generation, whose weights must be its own."""
    run_file = folder / "run.json"
    if not run_file.is_file():
        return "no run.json naming the training.expert run it is a generation of"
    made = json.loads(run_file.read_text())
    run = ROOT / made["run"]
    if not expert_run(run):
        return f"{made['run']} is not a shipped training.expert run"
    gen = run / f"gen_{int(made['generation']):03d}"
    if (gen / "weights.npz").read_bytes() != (folder / "weights.npz").read_bytes():
        return f"weights.npz differs from {gen.relative_to(ROOT)}'s"
    return None


def resumes_match(folder: Path) -> str | None:
    """Why the match in ``folder`` does not resume without playing, or None."""
    config = load_config(folder, "match")
    assert isinstance(config, MatchConfig)
    if config.command() is None:
        return "its players cannot be named on a command line"
    done = unique_by_game(read_records(folder, config))
    if "sprt" not in json.loads((folder / "match.json").read_text()) and len(done) != config.games:
        return f"{len(done)} of {config.games} games recorded"
    return None


def test_every_result_folder_resumes_or_is_listed_with_its_command():
    skip = listed()
    covered = lambda f: f in skip or any(p in skip or expert_run(p) for p in f.parents)  # noqa: E731
    problems = []
    for folder in tracked_folders():
        rel = folder.relative_to(ROOT)
        if covered(folder):
            continue
        if (folder / "match.json").is_file():
            why = resumes_match(folder)
        elif (folder / "league.json").is_file():
            config = load_config(folder, "league")
            missing = [config.pair_dir(i, j) for i, j in config.pairs() if not (folder / config.pair_dir(i, j)).is_dir()]
            why = f"pair folders missing: {missing}" if missing else None
        elif (folder / "measure.json").is_file():
            opponents = json.loads((folder / "measure.json").read_text())["games"]
            why = next((f"no vs-{o}/" for o in opponents if not (folder / f"vs-{o}" / "match.json").is_file()), None)
        elif expert_run(folder) or expert_seeds(folder):
            why = None
        elif checkpoint_kind(folder) == "value":
            why = value_checkpoint_problem(folder)
        elif ppo_checkpoint(folder):
            why = None if (folder / "config.json").is_file() else "no config.json"
        else:
            why = "nothing to resume from"
        if why:
            problems.append(f"{rel}: {why} (ship it, or list the folder and its command in {INDEX.relative_to(ROOT)})")
    assert not problems, "\n".join(problems)


def test_the_index_lists_only_folders_that_exist_and_cannot_resume():
    for folder in listed():
        assert folder.is_dir(), f"{INDEX}: no folder {folder.relative_to(ROOT)}"
        assert not ((folder / "match.json").is_file() and resumes_match(folder) is None), \
            f"{folder.relative_to(ROOT)} resumes: do not list it"


def test_shipped_ppo_checkpoint_passes_every_check_of_resume(tmp_path, monkeypatch):
    """``training.ppo --resume`` on a copy of the shipped player gets past its stored
    configuration, the pickle's digest and the folder checks: all but training."""
    import training.ppo as ppo

    copy = tmp_path / "ppo_pot"
    shutil.copytree(PPO_POT, copy)

    class ChecksPassed(Exception):
        pass

    def stop() -> None:
        raise ChecksPassed

    monkeypatch.setattr(ppo, "require_extra", stop)
    with pytest.raises(ChecksPassed):
        ppo.main(["--resume", "--steps", "40256", "--no-progress", "--out", str(copy)])
    # the stored configuration is the one the checkpoint says it was trained with
    from training.config import stored

    config, settings = stored(copy), json.loads((PPO_POT / "settings.json").read_text())
    assert config is not None
    assert (config.seed, list(config.hidden), config.rollouts, config.learning_rate, config.epochs,
            config.mini_batches, config.entropy, config.noise_ramp, config.observation, config.steps) == \
        (settings["seed"], settings["hidden"], settings["rollouts"], settings["learning_rate"], settings["epochs"],
         settings["mini_batches"], settings["entropy"], settings["noise_ramp"], settings["view"]["observation"],
         settings["steps_trained"])


def test_ppo_checkpoint_without_its_config_is_refused_on_resume(tmp_path, capsys):
    import training.ppo as ppo

    copy = tmp_path / "ppo_pot"
    shutil.copytree(PPO_POT, copy)
    (copy / "config.json").unlink()
    assert ppo.main(["--resume", "--steps", "40256", "--no-progress", "--out", str(copy)]) == 2
    assert "no run to resume" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("folder", match_folders(), ids=lambda f: str(f.relative_to(RESULTS.parent.parent)))
def test_a_shipped_match_resumed_plays_no_game(tmp_path, folder):
    """The folder's own command on a copy: every game is there, so none is played and
    the records stay as shipped."""
    from evaluation.cli import main

    copy = tmp_path / folder.name
    shutil.copytree(folder, copy)
    argv = load_config(folder, "match").command()
    assert argv is not None
    assert main([*argv, "--workers", "1", "--no-progress", "--out", str(copy)]) == 0
    assert (copy / "games.jsonl").read_bytes() == (folder / "games.jsonl").read_bytes()
