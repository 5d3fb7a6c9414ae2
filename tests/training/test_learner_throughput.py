"""benchmarks/learner_throughput.py at its smallest sizes: a table with every run's row."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "benchmarks" / "learner_throughput.py"
SMALL = ["--rounds", "1", "--games", "4", "--budget", "5"]


def rows(text: str) -> dict[str, list[str]]:
    """The table rows of ``text``: run label -> its cells."""
    cells = [[c.strip() for c in line.strip("|").split("|")] for line in text.splitlines() if line.startswith("| ")]
    return {c[0]: c[1:] for c in cells if c[0] != "run"}


def run(args: list[str], tmp_path: Path) -> tuple[str, str]:
    out = tmp_path / "table.md"
    done = subprocess.run([sys.executable, str(SCRIPT), *args, "--out", str(out)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr
    assert out.read_text() in done.stdout  # what it printed is what it wrote
    return out.read_text(), done.stderr


def positive(cells: list[str]) -> bool:
    rate, _, games, wall, cpu, _, ratio = cells
    return float(rate) > 0 and float(wall) > 0 and float(cpu) > 0 and float(ratio.rstrip("x")) > 0 \
        and (games == "-" or float(games) > 0)


@pytest.mark.slow
def test_one_small_round_measures_self_play_on_1_and_2_cores(tmp_path):
    text, err = run([*SMALL, "--no-ppo"], tmp_path)
    table = rows(text)
    assert list(table) == ["1 worker, 1 core", "2 workers, 2 cores"]
    assert all(positive(cells) for cells in table.values())
    assert table["1 worker, 1 core"][-1] == "1.00x"
    assert "Every run of a round played the same games" in text  # the pool plays what this process plays
    assert re.search(r"Load average \(1, 5, 15 min\) [\d.]+, [\d.]+, [\d.]+ at the start", text)
    assert "cores" in text and "benchmarks/learner_throughput.py --rounds 1" in text
    assert err.count("self-play 0: 4 of 4 games") == 2
    assert list(tmp_path.iterdir()) == [tmp_path / "table.md"]  # its self-play folders were temporary


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("skrl") is None, reason="the rl extra is not installed")
def test_with_the_rl_extra_it_also_measures_ppo_num_envs(tmp_path):
    text, _ = run([*SMALL, "--ppo-steps", "16", "--ppo-stage", "8"], tmp_path)
    table = rows(text)
    assert list(table)[2:] == ["num_envs 1, 1 core", "num_envs 2, 2 cores"]
    assert all(positive(cells) for cells in table.values())


def test_sizes_it_cannot_run_are_refused_in_one_line(monkeypatch, capsys):
    monkeypatch.syspath_prepend(str(SCRIPT.parent))  # its helpers' folder, as when run as a script
    spec = importlib.util.spec_from_file_location("learner_throughput", SCRIPT)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    for args, message in ((["--games", "6"], "multiple of 4"), (["--rounds", "0"], "--rounds"),
                          (["--ppo-steps", "24", "--ppo-stage", "16"], "twice --ppo-stage"),
                          (["--player", "no/such/player"], "unknown player")):
        assert bench.main(args) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1 and "Traceback" not in err
