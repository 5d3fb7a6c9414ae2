"""The README runs as written: its blocks, in order, in a fresh copy of the checkout.

The default run checks the page's directives and the runner itself; ``-m slow`` runs the
blocks marked ``fast`` (in this environment, about two minutes), every block from the
README's own set-up commands, and the pip route of DEVELOPERS.md. ``.ci/run`` runs the
whole page with ``tests/readme_runner.py`` (every block, and every Python block pasted
into ``python -i`` too).
"""

from __future__ import annotations

import re

import pytest

import readme_runner as rr

README = rr.ROOT / "README.md"
KNOWN = {"skip", "run", "fast", "games", "file", "expect", "skip-lines"}


def test_parse_blocks_reads_directives_and_indented_fences():
    text = 'x\n<!-- readme-test: fast games=4 expect="a b" -->\n```bash\nuv run x --games 120\n```\n' \
           "- item\n\n  ```python\n  print(1)\n  ```\n```\nplain\n```\n"
    a, b, c = rr.parse_blocks(text)
    assert (a.lang, a.options) == ("bash", {"fast": "", "games": "4", "expect": "a b"})
    assert rr.block_code(a) == "uv run x --games 4\n"
    assert (b.lang, b.code, b.runnable) == ("python", "print(1)\n", True)
    assert c.lang == "" and not c.runnable


@pytest.mark.parametrize(("code", "ok"), [
    ("for i in range(2):\n    x = i\n\nprint('x', x)\n", True),
    ("for i in range(2):\n    x = i\nprint('x', x)\n", False),  # runs as a script, not pasted
    ("import no_such_module_here\n", False),
])
def test_python_blocks_also_run_pasted_into_the_interactive_interpreter(tmp_path, code, ok):
    block = rr.Block("python", code, 1)
    if ok:
        assert "x 1" in rr.run_block(block, tmp_path, 60, here=True)
    else:
        with pytest.raises(rr.BlockFailed):
            rr.run_block(block, tmp_path, 60, here=True)


@pytest.mark.parametrize(("command", "clean"), [
    ("mkdir -p runs/x && echo 1 > runs/x/out.txt", True),   # under the ignored runs/
    ("echo 1 > out.txt", False),                            # a file git does not ignore
    ("echo changed > tracked.md", False),                   # a tracked file written over
])
def test_a_block_must_leave_git_status_clean(tmp_path, command, clean):
    src, dest = tmp_path / "src", tmp_path / "copy"
    src.mkdir(), dest.mkdir()
    (src / ".gitignore").write_text("/runs/\n")
    (src / "tracked.md").write_text("shipped\n")
    rr.subprocess.run(["git", "init", "-q"], cwd=src, check=True)
    cwd = rr.fresh_copy(src, dest)
    assert rr.unclean(cwd) == []
    block = rr.Block("bash", command + "\n", 1)
    rr.run_block(block, cwd, 60, here=True)
    if clean:
        rr.check_clean(block, cwd)
    else:
        with pytest.raises(rr.BlockFailed, match="git status is not clean"):
            rr.check_clean(block, cwd)


def test_python_block_leaves_no_file_of_the_runner(tmp_path):
    rr.run_block(rr.Block("python", "print(1)\n", 3), tmp_path, 60, here=True)
    assert list(tmp_path.iterdir()) == []


def test_unclosed_block_is_an_error():
    with pytest.raises(ValueError, match="never closed"):
        rr.parse_blocks("```bash\nls\n")


def test_readme_directives_and_commands_are_well_formed():
    blocks = rr.parse_blocks(README.read_text())
    assert blocks, "the README has no blocks"
    for b in blocks:
        assert set(b.options) <= KNOWN, f"{b.describe()}: unknown directive {set(b.options) - KNOWN}"
        if b.lang != "bash":
            continue
        for line in b.code.splitlines():
            cmd = line.split("#")[0].strip()
            # every project command goes through `uv run` (the README's install route)
            for part in re.split(r"&&|\|\|", cmd):
                word = part.split()[0] if part.split() else ""
                assert word in ("", "uv", "pip"), f"{b.describe()}: {part.strip()!r} without uv run"


@pytest.mark.slow
def test_readme_fast_blocks_run_in_order(tmp_path):
    ran = rr.run_page(README, fast=True, workdir=tmp_path, timeout=600, log=lambda *_: None)
    assert ran >= 5


@pytest.mark.slow
def test_readme_runs_whole_from_its_own_set_up(tmp_path):
    assert rr.run_page(README, workdir=tmp_path, log=print) >= 8


@pytest.mark.slow
@pytest.mark.parametrize("page", ["docs/environment.md", "docs/rendering.md"])
def test_the_docs_runnable_blocks_run_and_leave_git_status_clean(tmp_path, page):
    assert rr.run_page(rr.ROOT / page, fast=True, workdir=tmp_path, log=print) >= 1  # the runner's 30 min a block


def test_the_docs_blocks_marked_to_run_are_the_ones_the_slow_test_runs():
    marked = {p.relative_to(rr.ROOT).as_posix() for p in sorted((rr.ROOT / "docs").glob("*.md"))
              if any("run" in b.options for b in rr.parse_blocks(p.read_text()))}
    assert marked == {"docs/environment.md", "docs/rendering.md"}


@pytest.mark.slow
def test_developers_pip_route_runs(tmp_path):
    assert rr.run_page(rr.ROOT / "DEVELOPERS.md", workdir=tmp_path, log=print) >= 1
