"""Run a Markdown page's shell and Python blocks in order, as a new user pastes them.

    uv run python tests/readme_runner.py                 # README.md, every block
    uv run python tests/readme_runner.py --fast          # only the blocks marked fast
    uv run python tests/readme_runner.py --list          # what would run, and how
    uv run python tests/readme_runner.py DEVELOPERS.md   # another page (opt-in blocks)

The page is copied (the files git tracks, plus new untracked ones) into a fresh
temporary folder, committed there as one snapshot, and its blocks run there one after
the other, so a block sees the files the blocks before it wrote. The first block that
fails stops the run with its command and output; so does a block after which
``git status`` is not clean (a command that writes into a tracked folder, or a file
git does not ignore: what a command makes belongs under the ignored ``runs/`` or a
folder its ``--out`` names, e.g. ``results/``). A `bash` block runs as one script under ``set -euo pipefail``; a
`python` block runs as a script with ``uv run python``, then once more pasted into the
interactive interpreter (``uv run python -i`` fed the block on stdin: a traceback or a
``SyntaxError`` there fails it too, e.g. a ``for`` block without the blank line after it),
or is saved as a file (see below). Other blocks (output listings, toml) are text.

A block is steered by an HTML comment on the line just before its fence (invisible
on the rendered page)::

    <!-- readme-test: fast games=4 file=my_player.py expect="winner:" -->

- ``skip`` (with a reason after it): not run. ``run``: run (on pages other than the
  README, only blocks marked ``run`` run).
- ``fast``: part of the fast subset (the default test run).
- ``games=N``: every ``--games M`` in the block runs as ``--games N`` (the block is
  long as written; the page says how long).
- ``file=NAME``: a Python block is written to NAME instead of being run.
- ``expect="TEXT"``: the block's output must contain TEXT.
- ``skip-lines=TEXT``: lines holding TEXT are not run (e.g. the test command itself).

The fast subset runs in the current environment (``uv run`` without syncing the copy),
so it needs no download or JIT compile of its own; the whole run starts from the
page's own set-up commands.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RUNNABLE = {"bash", "sh", "shell", "python"}
_FENCE = re.compile(r"^```(\w*)\s*$")
_DIRECTIVE = re.compile(r"^<!--\s*readme-test:(.*?)-->\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced block of a page and how to run it."""

    lang: str
    code: str
    line: int
    options: dict[str, str] = field(default_factory=dict)

    @property
    def runnable(self) -> bool:
        return self.lang in RUNNABLE and "skip" not in self.options and "file" not in self.options

    def describe(self) -> str:
        first = next((l for l in self.code.splitlines() if l.strip()), "")
        return f"line {self.line} ({self.lang}): {first[:90]}"


def parse_options(text: str) -> dict[str, str]:
    """``fast games=4 expect="a b"`` -> ``{"fast": "", "games": "4", "expect": "a b"}``."""
    out = {}
    for word in shlex.split(text):
        key, _, value = word.partition("=")
        out[key] = value
    return out


def parse_blocks(text: str) -> list[Block]:
    """Every fenced block of a Markdown text (indented ones too), in order."""
    blocks, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        m = _FENCE.match(lines[i].strip())
        if not m:
            i += 1
            continue
        indent = len(lines[i]) - len(lines[i].lstrip())
        d = _DIRECTIVE.match(lines[i - 1].strip()) if i > 0 else None
        j = i + 1
        while j < len(lines) and lines[j].strip() != "```":
            j += 1
        if j == len(lines):
            raise ValueError(f"line {i + 1}: a ``` block is never closed")
        code = "".join(l[indent:] + "\n" for l in lines[i + 1:j])
        blocks.append(Block(m.group(1), code, i + 1, parse_options(d.group(1)) if d else {}))
        i = j + 1
    return blocks


def with_games(code: str, games: str) -> str:
    return re.sub(r"--games[ =]\d+", f"--games {games}", code)


def fresh_copy(root: Path, dest: Path) -> Path:
    """The files of ``root``'s checkout (tracked and new, not ignored) copied to ``dest``."""
    names = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                           cwd=root, capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, names):
        src = root / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    git = ["git", "-c", "user.name=readme", "-c", "user.email=readme@localhost", "-c", "commit.gpgsign=false"]
    subprocess.run(["git", "init", "-q"], cwd=dest, check=True)
    subprocess.run(["git", "add", "-A"], cwd=dest, check=True)
    subprocess.run([*git, "commit", "-q", "--no-verify", "-m", "snapshot"], cwd=dest, check=True)
    return dest


def unclean(cwd: Path) -> list[str]:
    """``git status --porcelain`` of the copy: what changed since its snapshot and is
    not ignored (empty when clean)."""
    done = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=cwd,
                          capture_output=True, text=True, check=True)
    return done.stdout.splitlines()


def check_clean(block: Block, cwd: Path) -> None:
    """Raise :class:`BlockFailed` when ``block`` left ``git status`` unclean in ``cwd``."""
    left = unclean(cwd)
    if left:
        raise BlockFailed(f"{block.describe()}: git status is not clean after it (commands write under runs/ "
                          f"or their --out, never into tracked files):\n" + "\n".join(left[:20]))


class BlockFailed(Exception):
    pass


def block_code(block: Block) -> str:
    """The block's code as it runs: ``games`` and ``skip-lines`` applied."""
    code = with_games(block.code, block.options["games"]) if "games" in block.options else block.code
    if block.options.get("skip-lines"):
        code = "".join(l + "\n" for l in code.splitlines() if block.options["skip-lines"] not in l)
    return code


def block_env(here: bool) -> dict[str, str]:
    """The environment blocks run in: this one's virtualenv (``here``) or the copy's own."""
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    if here:
        env.update(UV_PROJECT_ENVIRONMENT=sys.prefix, UV_NO_SYNC="1")
    return env


def run_block(block: Block, cwd: Path, timeout: float, *, here: bool = False) -> str:
    """Run one block in ``cwd``; its combined output. Raises :class:`BlockFailed`."""
    code, env = block_code(block), block_env(here)
    script = cwd / f"_readme_line{block.line}.py"
    if block.lang == "python":
        script.write_text(code)
        cmd = ["uv", "run", "python", script.name]
    else:
        traced = "".join(
            f"echo {shlex.quote('+ ' + l)}\n{l}\n" if l.strip() and not l.lstrip().startswith("#") else f"{l}\n"
            for l in code.splitlines())
        cmd = ["bash", "-c", "set -euo pipefail\n" + traced]
    try:
        done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as e:
        raise BlockFailed(f"{block.describe()}: no end after {timeout:g} s\n{e.stdout or ''}") from None
    finally:
        script.unlink(missing_ok=True)  # the runner's own file, not the block's
    output = done.stdout + done.stderr
    if done.returncode != 0:
        raise BlockFailed(f"{block.describe()}: exit {done.returncode}\n{output[-4000:]}")
    if block.lang == "python":
        output += run_interactive(block, code, cwd, env, timeout)
    if "expect" in block.options and block.options["expect"] not in output:
        raise BlockFailed(f"{block.describe()}: output lacks {block.options['expect']!r}\n{output[-4000:]}")
    return output


_REPL_ERROR = re.compile(r'Traceback \(most recent call last\)|File "<stdin>", line \d+')


def run_interactive(block: Block, code: str, cwd: Path, env: dict[str, str], timeout: float) -> str:
    """``code`` pasted into ``python -i`` line by line, as into a terminal; its output.
    Raises :class:`BlockFailed` on a traceback or a syntax error (the interpreter itself
    goes on after one, so its exit code says nothing)."""
    try:
        done = subprocess.run(["uv", "run", "python", "-i", "-q"], cwd=cwd, env=env, input=code + "\n",
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise BlockFailed(f"{block.describe()}: pasted into python -i, no end after {timeout:g} s\n"
                          f"{e.stdout or ''}") from None
    output = done.stdout + done.stderr
    if done.returncode != 0 or _REPL_ERROR.search(output):
        raise BlockFailed(f"{block.describe()}: fails pasted into python -i\n{output[-4000:]}")
    return output


def select(blocks: list[Block], *, readme: bool, fast: bool) -> list[Block]:
    """The blocks a run executes or writes, in page order."""
    keep = []
    for b in blocks:
        if b.lang not in RUNNABLE or "skip" in b.options:
            continue
        if not readme and "run" not in b.options and "file" not in b.options:
            continue
        if fast and "fast" not in b.options and "file" not in b.options:
            continue
        keep.append(b)
    return keep


def run_page(page: Path, *, fast: bool = False, timeout: float = 1800, workdir: Path | None = None,
             log=print) -> int:
    """Run the selected blocks of ``page`` in a fresh copy of its checkout; blocks run."""
    blocks = select(parse_blocks(page.read_text()), readme=page.name == "README.md", fast=fast)
    tmp = Path(tempfile.mkdtemp(prefix="readme-")) if workdir is None else workdir
    try:
        cwd = fresh_copy(ROOT, tmp)
        for b in blocks:
            if "file" in b.options:
                (cwd / b.options["file"]).write_text(b.code)
                log(f"wrote {b.options['file']} from {page.name} {b.describe()}")
                continue
            t0 = time.perf_counter()
            run_block(b, cwd, timeout, here=fast)
            check_clean(b, cwd)
            log(f"ok {time.perf_counter() - t0:6.1f} s  {page.name} {b.describe()}")
        return sum(b.runnable for b in blocks)
    finally:
        if workdir is None:
            shutil.rmtree(tmp, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("pages", nargs="*", default=["README.md"], help="pages to run (default README.md)")
    p.add_argument("--fast", action="store_true", help="only the blocks marked fast")
    p.add_argument("--list", action="store_true", help="print what would run and exit")
    p.add_argument("--timeout", type=float, default=1800, help="seconds a block may take (default 1800)")
    args = p.parse_args(argv)
    for name in args.pages:
        page = (ROOT / name) if not Path(name).is_absolute() else Path(name)
        if not page.is_file():
            print(f"readme_runner: no page {name}", file=sys.stderr)
            return 2
        if args.list:
            for b in select(parse_blocks(page.read_text()), readme=page.name == "README.md", fast=args.fast):
                print(f"{page.name} {b.describe()}  {b.options or ''}")
            continue
        try:
            run_page(page, fast=args.fast, timeout=args.timeout)
        except BlockFailed as e:
            print(f"readme_runner: {page.name} {e}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
