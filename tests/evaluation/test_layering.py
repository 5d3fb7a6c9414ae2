"""The evaluation modules import each other at the top only, without a cycle, and
nothing in ``pool_marl`` or ``agents`` imports ``evaluation``."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _imports(path: Path) -> tuple[set[str], set[str]]:
    """(modules imported at the top, modules imported inside functions) by ``path``."""
    tree = ast.parse(path.read_text())
    top, inner = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            if isinstance(node, ast.ImportFrom) and node.module == "evaluation":
                names = [f"evaluation.{a.name}" for a in node.names]
            (top if node.col_offset == 0 else inner).update(names)
    return top, inner


def test_no_import_cycle_and_no_imports_inside_functions():
    mods = {f"evaluation.{p.stem}": p for p in (ROOT / "evaluation").glob("*.py") if p.stem != "__init__"}
    graph = {}
    for name, path in mods.items():
        top, inner = _imports(path)
        assert not {m for m in inner if m.startswith("evaluation")}, f"{name} imports evaluation inside a function"
        graph[name] = {m for m in top if m in mods}
    state: dict[str, int] = {}

    def visit(m: str, trail: list[str]) -> None:
        if state.get(m) == 1:
            raise AssertionError("import cycle: " + " -> ".join(trail + [m]))
        if state.get(m) == 2:
            return
        state[m] = 1
        for n in sorted(graph[m]):
            visit(n, trail + [m])
        state[m] = 2

    for m in sorted(graph):
        visit(m, [])


def test_lower_layers_do_not_import_evaluation():
    for pkg in ("pool_marl", "agents"):
        for path in (ROOT / pkg).rglob("*.py"):
            top, inner = _imports(path)
            assert not {m for m in top | inner if m.split(".")[0] == "evaluation"}, path
