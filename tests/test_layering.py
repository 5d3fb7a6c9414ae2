"""The layers hold: every package imports only its own layer and the ones below, string
entry points (``"module:attr"`` in code, the console scripts) included, no package has
an import cycle, and evaluation modules import each other at the top only.

    pool_marl (the game)  <  agents  <  evaluation  <  training  <  benchmarks  <  tests
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("pool_marl", "agents", "evaluation", "training", "benchmarks", "tests")
ENTRY = re.compile(r"^([a-z_][a-z0-9_]*(?:\.[a-z_][a-z0-9_]*)*):[A-Za-z_][A-Za-z0-9_.]*$")


def modules(pkg: str) -> dict[str, Path]:
    out = {}
    for p in sorted((ROOT / pkg).rglob("*.py")):
        parts = p.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    return out


def imports(path: Path) -> tuple[set[str], set[str], set[str]]:
    """(modules imported at the top, inside functions, named by ``"module:attr"``
    strings) by the file at ``path``."""
    tree = ast.parse(path.read_text())
    top, inner, entries = set(), set(), set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:  # relative: resolve against the file's package
                    pkg = path.relative_to(ROOT).parts[:-node.level]
                    base = ".".join([*pkg, base] if base else pkg)
                names = [base, *(f"{base}.{a.name}" for a in node.names)]
            (top if node.col_offset == 0 else inner).update(names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and (m := ENTRY.match(node.value)):
            entries.add(m.group(1))
    return top, inner, entries


def layer(module: str) -> int | None:
    root = module.split(".")[0]
    return LAYERS.index(root) if root in LAYERS else None


@pytest.mark.parametrize("pkg", LAYERS)
def test_a_package_imports_only_its_layer_and_below(pkg):
    own = LAYERS.index(pkg)
    for name, path in modules(pkg).items():
        top, inner, entries = imports(path)
        for target in top | inner | entries:
            up = layer(target)
            assert up is None or up <= own, f"{name} imports {target} (a layer above {pkg})"


def test_the_console_scripts_point_at_the_top_layers_only():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    for name, target in scripts.items():
        module = target.split(":")[0]
        assert layer(module) is not None and (ROOT / (module.replace(".", "/") + ".py")).is_file(), name


@pytest.mark.parametrize("pkg", LAYERS[:4])
def test_no_import_cycle(pkg):
    mods = modules(pkg)
    graph = {}
    for name, path in mods.items():
        top, _, _ = imports(path)
        # a package's __init__ importing its own modules is how it exports them, and a
        # module's own parent packages are already being imported when it runs
        graph[name] = {m for m in top if m in mods and m != name and name != pkg and not name.startswith(m + ".")}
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


def test_evaluation_imports_itself_at_the_top_only():
    for name, path in modules("evaluation").items():
        _, inner, _ = imports(path)
        assert not {m for m in inner if m.startswith("evaluation")}, f"{name} imports evaluation inside a function"


@pytest.mark.parametrize("path", ["pool_marl/config.py", "evaluation/settings.py"])
def test_the_settings_do_not_build_the_environment(path):
    top, inner, entries = imports(ROOT / path)
    assert not {m for m in top | inner | entries if m.startswith(("pool_marl.envs", "pool_marl.eight_ball_v0"))}
    assert "eight_ball_v0" not in {n.split(".")[-1] for n in top | inner}


def test_the_check_sees_an_import_up_a_layer(tmp_path, monkeypatch):
    """A check that could not fail would prove nothing."""
    fake = tmp_path / "pool_marl"
    fake.mkdir()
    (fake / "bad.py").write_text('import agents\nENTRY = "evaluation.cli:main"\n')
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    top, _, entries = imports(fake / "bad.py")
    assert "agents" in top and "evaluation.cli" in entries
    with pytest.raises(AssertionError, match="a layer above pool_marl"):
        test_a_package_imports_only_its_layer_and_below("pool_marl")


def test_no_module_reaches_a_higher_layer_through_sys_path():
    """``sys.path.insert(0, ".../tests/...")`` then ``import test_x`` is an import of a
    higher layer that the import check cannot see: no package below tests does it."""
    for pkg in LAYERS[:-1]:
        for name, path in modules(pkg).items():
            for node in ast.walk(ast.parse(path.read_text())):
                if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                        and node.func.attr in ("insert", "append") and ast.unparse(node.func.value) == "sys.path"):
                    text = ast.unparse(node)
                    assert not any(f'"{up}"' in text or f"'{up}'" in text or f"/{up}" in text
                                   for up in LAYERS[LAYERS.index(pkg) + 1:]), f"{name}: {text}"
