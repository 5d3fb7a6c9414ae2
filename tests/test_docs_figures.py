"""benchmarks/docs_figures.py finds every figure and time it names in the text, and
says which times it leaves unmeasured and why (``--list``, measuring nothing)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _module():
    spec = importlib.util.spec_from_file_location("docs_figures", ROOT / "benchmarks" / "docs_figures.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


df = _module()


@pytest.mark.parametrize("item", [*df.FIGURES, *df.UNMEASURED], ids=lambda f: f"{f.doc}: {f.what}")
def test_every_figure_and_unmeasured_time_is_in_its_text(item):
    assert df.quoted(item.doc, item.pattern) != "(not in the text)", \
        f"{item.doc} no longer says {item.what!r} as {item.pattern!r}: update the text or the script"


def test_list_names_every_figure_and_why_a_time_is_not_measured_without_running_anything(monkeypatch, capsys):
    def no_run(*args, **kwargs):
        raise AssertionError("--list ran a command")

    monkeypatch.setattr(df, "run", no_run)
    assert df.main(["--list"]) == 0
    out = capsys.readouterr().out
    for f in df.FIGURES:
        assert f.what in out
    for u in df.UNMEASURED:
        assert f"| {u.what} | {u.doc} | {df.quoted(u.doc, u.pattern)} | {u.why} |" in out
    assert "with --long" in out
