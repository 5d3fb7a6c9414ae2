"""Running the README's and docs' commands as written leaves ``git status`` clean: each
writes (by its ``--out`` or its default) only where git ignores, ``runs/`` above all.

The README runner checks the same by running the README (``git status`` after every
block, ``tests/readme_runner.py``); here every command of every page is read without
running it (``tests/doc_commands.py``), and the cheap defaults are run.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

import doc_commands as dc
import readme_runner as rr

ROOT = dc.ROOT


def ignored(path: str) -> bool:
    """Whether git ignores ``path`` in this checkout (a tracked file is not ignored)."""
    p = Path(path)
    if p.is_absolute():
        try:
            p = p.relative_to(ROOT)
        except ValueError:
            return True  # outside the checkout (a temporary folder)
    return subprocess.run(["git", "check-ignore", "-q", str(p)], cwd=ROOT).returncode == 0


def placeholder(path: str) -> bool:
    """A template's path (``DIR``, ``RESULTS/report.html``, ``$OUT/x``): not a real one."""
    first = Path(path).parts[0] if Path(path).parts else ""
    return "$" in path or (first.isupper() and first.isalpha())


def test_the_pages_commands_are_found():
    found = {p: dc.commands(p) for p in dc.PAGES}
    readme = [" ".join(c.words) for c in found["README.md"]]
    assert any(c.startswith("pool-arena match random random --games 8") for c in readme)  # a block
    assert any(c.startswith("pool-arena match champion basic_pro --sprt 0,100") for c in readme)  # a wrapped span
    assert any(" ".join(c.words).startswith("python benchmarks/champion_break.py --stages 10 40 150")
               for c in found["docs/agents.md"])
    assert sum(map(len, found.values())) > 60


@pytest.mark.parametrize("page", dc.PAGES)
def test_every_command_of_a_page_writes_where_git_ignores(page):
    bad = [f"{c}  writes {w}" for c in dc.commands(page) for w in dc.writes(c)
           if not placeholder(w) and not ignored(w)]
    assert not bad, "these commands write into the checkout (default them to runs/, or name an ignored --out):\n" \
                    + "\n".join(bad)


@pytest.mark.parametrize(("words", "path"), [
    (("pool-arena", "render", "--seed", "7", "--out", "README.md"), "README.md"),
    (("pool-arena", "replay", "runs/m", "--game", "2", "--out", "docs/x.html"), "docs/x.html"),
    (("python", "benchmarks/selfplay_throughput.py", "--out", "benchmarks/results/selfplay_throughput.md"),
     "benchmarks/results/selfplay_throughput.md"),
    (("python", "-m", "training.measure", "p", "--out", "benchmarks/results/learned_player"),
     "benchmarks/results/learned_player"),
])
def test_a_command_writing_into_the_checkout_is_caught(words, path):
    assert dc.writes(dc.Command("page.md", 1, words)) == [path]
    assert not ignored(path)


def _scripts() -> list[Path]:
    return sorted([*ROOT.glob("benchmarks/*.py"), *ROOT.glob("training/*.py")])


@pytest.mark.parametrize("script", _scripts(), ids=lambda p: str(p.relative_to(ROOT)))
def test_a_scripts_default_output_is_ignored_by_git(script):
    for option, default in dc.source_defaults(script).items():
        assert default is None or ignored(default), f"{script.name} {option} defaults to {default}, in the checkout"


def test_a_default_output_that_is_not_a_literal_is_refused(tmp_path):
    script = tmp_path / "s.py"
    script.write_text("import argparse\nfrom x import OUT\nargparse.ArgumentParser().add_argument('--out', default=OUT)\n")
    with pytest.raises(ValueError, match="not a literal"):
        dc.source_defaults(script)
    script.write_text("import argparse\nOUT = 'runs/x'\nargparse.ArgumentParser().add_argument('--into', default=OUT)\n")
    assert dc.source_defaults(script) == {"--into": "runs/x"}


@pytest.mark.parametrize(("args", "default"), [
    (["match", "random", "random"], "runs/match"),
    (["league", "random", "random"], "runs/league"),
    (["render"], "runs/table.png"),
    (["replay", "some/records", "--game", "3"], "runs/game3.html"),
    (["report", "some/records", "--html"], "runs/report/some/records/report.html"),
    (["report", "/abs/records/", "--html"], "runs/report/abs/records/report.html"),
])
def test_pool_arena_writes_under_runs_by_default(args, default):
    assert dc.writes(dc.Command("page.md", 1, ("pool-arena", *args))) == [default]
    assert ignored(default)


def test_render_and_replay_as_written_leave_git_status_clean(tmp_path, monkeypatch, capsys):
    """``pool-arena render`` and ``replay`` with their defaults, in a checkout with the
    project's ``.gitignore``: what they write lands under ``runs/``."""
    from evaluation.cli import main

    src, copy = tmp_path / "src", tmp_path / "copy"
    src.mkdir(), copy.mkdir()
    shutil.copy(ROOT / ".gitignore", src / ".gitignore")
    shutil.copytree(ROOT / "benchmarks/results/strength/champion_vs_basic", src / "shipped")  # game 11: one shot
    subprocess.run(["git", "init", "-q"], cwd=src, check=True)
    cwd = rr.fresh_copy(src, copy)
    monkeypatch.chdir(cwd)
    assert main(["render", "--seed", "7"]) == 0
    assert main(["replay", "shipped", "--game", "11"]) == 0
    assert (cwd / "runs" / "table.png").is_file() and (cwd / "runs" / "game11.html").is_file()
    assert rr.unclean(cwd) == []


def test_an_html_report_of_a_tracked_folder_lands_under_runs(tmp_path, monkeypatch, capsys):
    """``pool-arena report DIR --html`` on a folder git tracks writes nothing into it:
    the report and its replay pages go to ``runs/report/DIR/``, and it says so."""
    from evaluation.cli import main

    src, copy = tmp_path / "src", tmp_path / "copy"
    src.mkdir(), copy.mkdir()
    shutil.copy(ROOT / ".gitignore", src / ".gitignore")
    shutil.copytree(ROOT / "benchmarks/results/strength/champion_vs_basic", src / "shipped")
    records = src / "shipped" / "games.jsonl"
    records.write_text("".join(line for line in records.read_text().splitlines(keepends=True)
                               if json.loads(line)["meta"]["game"] == 11))  # one shot: a replay page in a second
    subprocess.run(["git", "init", "-q"], cwd=src, check=True)
    cwd = rr.fresh_copy(src, copy)
    monkeypatch.chdir(cwd)
    before = sorted(p.name for p in (cwd / "shipped").iterdir())
    capsys.readouterr()
    assert main(["report", "shipped", "--html"]) == 0
    assert "html report: runs/report/shipped/report.html" in capsys.readouterr().out
    assert sorted(p.name for p in (cwd / "shipped").iterdir()) == before
    assert (cwd / "runs/report/shipped/report.html").is_file() and any((cwd / "runs/report/shipped/replays").iterdir())
    assert rr.unclean(cwd) == []
