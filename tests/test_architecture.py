"""The package's structure, checked from its source: layers, cycles, privacy, sizes.

* the import graph of ``supertwist`` (every import at run time: module level and inside
  functions; ``if TYPE_CHECKING:`` blocks excluded) has no cycle, and imports point down the
  layers model -> estimation -> control -> simulation -> analysis/scenarios -> viz -> cli;
* no module imports a private name (``_x``) from another module, and no code reads or writes a
  private attribute of another object (``obj._x`` with ``obj`` not ``self``/``cls``);
* no function is longer than 80 lines, no module longer than 500 (except cohesive data,
  listed below with the reason).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import supertwist as st

SRC = Path(st.__file__).resolve().parent
PKG = "supertwist"

#: layer of each top-level module or subpackage (imports may only point to the same or lower)
LAYERS = {
    "errors": 0, "registry": 0, "_jit": 0, "_kernel_cache": 0, "_math": 0, "plugins": 0,
    "params": 0,
    "_urdf": 1, "_xml": 1, "_grippers": 1, "_arm_model": 1, "_second_reader": 1, "_inertia": 1,
    "robots": 1, "robot": 1,
    "paper_arm": 1,
    "uncertainty": 1, "dynamics": 1,
    "observers": 2, "estimation": 2,
    "control": 3,
    "sim": 4,
    "analysis": 5, "scenarios": 5, "compare": 5, "run": 5, "sweeps": 5, "latency": 5,
    "viz": 6, "ros2": 5,
    "cli": 7, "__init__": 8,
}  # fmt: skip

#: modules allowed over 500 lines, and why
LONG_MODULES: dict[str, str] = {}


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(SRC.rglob("*.py")):
        rel = p.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join([PKG, *parts])] = p
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _runtime_imports(tree: ast.AST, type_only: bool = False) -> list[ast.Import | ast.ImportFrom]:
    """The imports of a module: at run time (module level and inside functions), and with
    ``type_only`` also those under ``if TYPE_CHECKING:``."""
    found: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child) and not type_only:
                for sub in child.orelse:
                    visit(sub)
                continue
            if isinstance(child, ast.Import | ast.ImportFrom):
                found.append(child)
            visit(child)

    visit(tree)
    return found


def _resolve(mod: str, path: Path, node: ast.ImportFrom) -> str:
    base = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
    if node.level:
        base = base[: len(base) - (node.level - 1)]
        return ".".join([*base, node.module] if node.module else base)
    return node.module or ""


def _graph(type_only: bool = False) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for mod, path in MODULES.items():
        for node in _runtime_imports(ast.parse(path.read_text()), type_only):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                target = _resolve(mod, path, node)
                subs = [f"{target}.{a.name}" for a in node.names]
                targets = [x for x in subs if x in MODULES]
                if len(targets) < len(subs) or node.module:  # names from the module itself
                    targets.append(target)
            for t in targets:
                if t in MODULES and t != mod:
                    graph[mod].add(t)
    return graph


def _layer(mod: str) -> int:
    parts = mod.split(".")
    return LAYERS[parts[1] if len(parts) > 1 else "__init__"]


def _parents(mod: str) -> set[str]:
    parts = mod.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts))}


def test_import_graph_has_no_cycle():
    """No cycle, counting the imports for annotations (``if TYPE_CHECKING:``) too."""
    graph = _graph(type_only=True)
    # a submodule's own package __init__ imports it: that edge is the package's, not a cycle
    edges = {m: {t for t in ts if t not in _parents(m)} for m, ts in graph.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(edges[m]):
            if state.get(t) == 1:
                cycle = stack[stack.index(t) :] + [t]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if t not in state:
                dfs(t)
        stack.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            dfs(m)


def test_imports_point_down_the_layers():
    bad = [
        f"{m} (layer {_layer(m)}) imports {t} (layer {_layer(t)})"
        for m, ts in _graph().items()
        for t in ts
        if _layer(t) > _layer(m)
    ]
    assert not bad, "\n".join(bad)


def _private_imports(mod: str, path: Path) -> list[str]:
    """Private names imported from another module (a package-private module is fine)."""
    out = []
    for node in _runtime_imports(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(mod, path, node)
            for a in node.names:
                if f"{target}.{a.name}" in MODULES:
                    continue
                if a.name.startswith("_") and not a.name.startswith("__"):
                    out.append(f"{mod}: from {node.module or '.'} import {a.name}")
    return out


def _private_attribute_accesses(mod: str, path: Path) -> list[str]:
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.Attribute):
            continue
        a = node.attr
        if not a.startswith("_") or (a.startswith("__") and a.endswith("__")):
            continue
        v = node.value
        if isinstance(v, ast.Name) and v.id in ("self", "cls"):
            continue
        if isinstance(v, ast.Call) and isinstance(v.func, ast.Name) and v.func.id == "super":
            continue
        out.append(f"{mod}:{node.lineno}: .{a}")
    return out


def test_no_private_name_is_imported_across_modules():
    bad = [x for mod, path in MODULES.items() for x in _private_imports(mod, path)]
    assert not bad, "\n".join(bad)


def test_no_private_attribute_of_another_object_is_used():
    bad = [x for mod, path in MODULES.items() for x in _private_attribute_accesses(mod, path)]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("mod", sorted(MODULES))
def test_functions_and_modules_are_short(mod):
    text = MODULES[mod].read_text()
    if mod not in LONG_MODULES:
        assert len(text.splitlines()) <= 500, f"{mod}: {len(text.splitlines())} lines"
    long = [
        f"{n.name} ({n.end_lineno - n.lineno + 1} lines)"
        for n in ast.walk(ast.parse(text))
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)
        and n.end_lineno is not None
        and n.end_lineno - n.lineno + 1 > 80
    ]
    assert not long, f"{mod}: {long}"


def test_every_public_name_imports():
    for name in st.__all__:
        assert getattr(st, name) is not None, name
    assert len(set(st.__all__)) == len(st.__all__)


def test_deprecated_fast_path_switch_warns_and_names_the_replacement():
    from supertwist.control import base

    with pytest.warns(DeprecationWarning, match="use supertwist.use_compiled"):
        old = base.use_fast_path(True)
    st.use_compiled(old)
    with pytest.warns(DeprecationWarning, match="numba is required"):
        assert base.fast_path_available()
