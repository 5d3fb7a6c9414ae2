"""The README's command, as a user runs it (full racks: slow)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from evaluation.records import read_records


@pytest.mark.slow
def test_readme_match_command(tmp_path):
    exe = Path(sys.executable).parent / "pool-arena"
    cmd = [str(exe), "match", "random", "random", "--games", "8", "--workers", "2", "--out", "results/"]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    out = tmp_path / "results"
    assert len(read_records(out)) == 8
    assert all((out / f).exists() for f in ("match.json", "summary.md", "summary.json", "winrate.png"))
    assert "| random#1 | 8 |" in done.stdout
    again = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)  # resumes: nothing to do
    assert again.returncode == 0 and len(read_records(out)) == 8
