"""The commands the README and docs show, and the paths each writes as written.

A command is a line of a shell block or an inline code span that starts with ``uv run``
(or ``pool-arena``). What it writes comes from its own option parser where that is at
hand (``pool-arena``'s) and otherwise from the script's source: the ``default=`` of its
``--out`` / ``--write`` option, read with :mod:`ast`, or a shell script's
``${1:-DEFAULT}``. ``tests/test_doc_outputs.py`` checks that every such path is ignored
by git, so that running the pages' commands leaves ``git status`` clean.
"""

from __future__ import annotations

import ast
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGES = ("README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")))
OUT_OPTIONS = ("--out", "--write", "--into")
_FENCE = re.compile(r"^\s*```(\w*)\s*$")
_SPAN = re.compile(r"`([^`]+)`")
_STARTS = ("uv run ", "pool-arena ")


@dataclass(frozen=True)
class Command:
    """One command of a page: where, and its words (after ``uv run [--extra X] [--with Y]``)."""

    page: str
    line: int
    words: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.page}:{self.line}: {' '.join(self.words)}"


def _program(words: list[str]) -> list[str]:
    """``words`` without ``uv run`` and its own options."""
    if words[:2] == ["uv", "run"]:
        words = words[2:]
        while words and words[0].startswith("--"):
            words = words[1 if "=" in words[0] else 2:]
    return words


def _split(text: str) -> list[list[str]]:
    """A shell line's commands (split at ``&&``, ``;``, ``|``), as words."""
    try:
        words = shlex.split(text, comments=True)
    except ValueError:
        return []
    out, cur = [], []
    for w in words:
        if w in ("&&", "||", ";", "|"):
            out.append(cur)
            cur = []
        else:
            cur.append(w)
    return [c for c in out + [cur] if c]


def commands(page: str) -> list[Command]:
    """Every ``uv run`` / ``pool-arena`` command of ``page`` (relative to the root)."""
    lines = (ROOT / page).read_text().splitlines()
    found, fence, text_lines = [], None, []
    for i, line in enumerate(lines, 1):
        m = _FENCE.match(line)
        if m:
            fence = None if fence is not None else m.group(1)
            continue
        if fence is None:
            text_lines.append((i, line))
        elif fence in ("bash", "sh", "shell"):
            for words in _split(line.replace("\\", " ")):
                if words[0] in ("uv", "pool-arena"):
                    found.append(Command(page, i, tuple(_program(words))))
    # inline spans may wrap: join the prose, keeping where each line starts
    prose = "\n".join(l for _, l in text_lines)
    starts = [0]
    for _, l in text_lines:
        starts.append(starts[-1] + len(l) + 1)
    for m in _SPAN.finditer(prose):
        span = " ".join(m.group(1).split())
        if not span.startswith(_STARTS):
            continue
        line = text_lines[max(k for k, s in enumerate(starts[:-1]) if s <= m.start())][0]
        for words in _split(span):
            if words[0] in ("uv", "pool-arena"):
                found.append(Command(page, line, tuple(_program(words))))
    return [c for c in found if c.words]


def _option(words: tuple[str, ...], name: str) -> str | None:
    for k, w in enumerate(words):
        if w == name and k + 1 < len(words):
            return words[k + 1]
        if w.startswith(name + "="):
            return w.split("=", 1)[1]
    return None


def source_defaults(path: Path) -> dict[str, str | None]:
    """The ``default=`` of each ``--out`` / ``--write`` / ``--into`` option ``add_argument``
    declares in a Python file (None when it has none; a module-level ``NAME = "literal"``
    is read through); ``ValueError`` for any other default (its path cannot be checked
    without running the script)."""
    tree = ast.parse(path.read_text())
    constants = {t.id: n.value.value for n in tree.body if isinstance(n, ast.Assign) and isinstance(n.value, ast.Constant)
                 for t in n.targets if isinstance(t, ast.Name)}  # NAME = "literal" at module level
    found: dict[str, str | None] = {}
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "add_argument" and node.args
                and isinstance(node.args[0], ast.Constant) and node.args[0].value in OUT_OPTIONS):
            continue
        default = next((k.value for k in node.keywords if k.arg == "default"), None)
        if isinstance(default, ast.Name) and default.id in constants:
            found[node.args[0].value] = constants[default.id]
            continue
        if default is not None and not isinstance(default, ast.Constant):
            raise ValueError(f"{path}: {node.args[0].value}'s default is not a literal ({ast.unparse(default)})")
        found[node.args[0].value] = None if default is None else default.value
    return found


def _script(words: tuple[str, ...]) -> Path | None:
    """The Python file a ``python SCRIPT`` / ``python -m MODULE`` command runs."""
    if not words or words[0] != "python" or len(words) < 2:
        return None
    if words[1] == "-m" and len(words) > 2:
        base = ROOT / Path(*words[2].split("."))
        return base.with_suffix(".py") if base.with_suffix(".py").is_file() else base / "__main__.py"
    return ROOT / words[1] if words[1].endswith(".py") else None


def _arena_writes(words: tuple[str, ...]) -> list[str]:
    from evaluation.cli import REPLAY_DEFAULT, _parser, report_default

    if {"-h", "--help"} & set(words):
        return []
    try:
        args = _parser().parse_args(list(words[1:]))
    except ValueError:  # a template the parser refuses (``pool-arena replay`` alone): nothing to check
        return []
    if args.command in ("match", "league", "render"):
        return [args.out]
    if args.command == "replay":
        return [args.out or REPLAY_DEFAULT.format(game=args.game)]
    if args.command == "report" and args.html:
        return [args.out or report_default(args.results)]
    if args.command == "screenshot":
        return [args.png]
    if args.command == "migrate":
        return [args.results]
    return []


def writes(command: Command) -> list[str]:
    """The paths ``command`` writes as written (its options, else its defaults)."""
    words = command.words
    if words[0] == "pool-arena":
        return _arena_writes(words)
    if words[0] == "bash" and len(words) > 1 and words[1].endswith(".sh"):
        given = [w for w in words[2:] if not w.startswith("-")]
        if given:
            return given[:1]
        m = re.search(r"\$\{1:-([^}]+)\}", (ROOT / words[1]).read_text())
        return [m.group(1)] if m else []
    script = _script(words)
    if script is None or not script.is_file():
        return []
    out = []
    for name, default in source_defaults(script).items():
        given = _option(words, name)
        if given is not None or default is not None:
            out.append(given if given is not None else default)
    return out
