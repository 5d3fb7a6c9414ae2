"""The project's own files install it: the pip lock matches uv's, the panda3d pin is
overridden, and pooltool 0.6 (not the 0.3.3 fallback) is what runs."""

from __future__ import annotations

import shutil
import subprocess
import tomllib
from importlib.metadata import version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_pooltool_is_0_6_with_pypi_panda3d():
    assert version("pooltool-billiards") == "0.6.0"
    assert version("panda3d") == "1.10.16"


def test_uv_overrides_the_panda3d_pin():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "panda3d==1.10.16" in cfg["tool"]["uv"]["override-dependencies"]


@pytest.mark.skipif(shutil.which("uv") is None, reason="uv not installed")
def test_requirements_txt_is_the_exported_lock():
    cmd = ["uv", "export", "--no-hashes", "--no-dev", "--no-emit-project", "--format", "requirements-txt", "--frozen"]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    pins = lambda text: sorted(l for l in text.splitlines() if l and not l.lstrip().startswith("#"))
    assert pins(out) == pins((ROOT / "requirements.txt").read_text()), (
        "requirements.txt is stale: re-run the uv export command in DEVELOPERS.md"
    )
