"""The layering rule of CONTRIBUTING.md, checked on the imports of the source tree.

Read from the source with ``ast`` (every import, at module level or inside a function, counts),
so a cycle cannot hide behind a function-local import.
"""
from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("rotor_twin", "rotor_twin_msgs_py")

# what the pure-numerics layers may not import (prefix match on dotted module names)
FORBIDDEN = {
    "rotor_twin.models": ("rclpy", "rotor_twin_msgs_py", "rotor_twin.nodes", "rotor_twin.config",
                          "rotor_twin.bag", "rotor_twin.pipeline", "rotor_twin.report",
                          "rotor_twin.launch", "rotor_twin.cli", "rotor_twin.simulation"),
    "rotor_twin.integrate": ("rclpy", "rotor_twin_msgs_py", "rotor_twin.nodes", "rotor_twin.config",
                             "rotor_twin.models", "rotor_twin.bag", "rotor_twin.pipeline",
                             "rotor_twin.report", "rotor_twin.launch", "rotor_twin.cli",
                             "rotor_twin.analysis"),
    "rotor_twin.analysis": ("rclpy", "rotor_twin_msgs_py", "rotor_twin.nodes", "rotor_twin.config",
                            "rotor_twin.models", "rotor_twin.bag", "rotor_twin.pipeline",
                            "rotor_twin.report", "rotor_twin.launch", "rotor_twin.cli",
                            "rotor_twin.integrate"),
    "rotor_twin_msgs_py": ("rotor_twin.",),
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """Project modules (and outside top-level names) that ``name`` imports."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                base = base if is_pkg else base[:-1]
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            for a in node.names:  # `from pkg import module`
                if f"{mod}.{a.name}" in known:
                    out.add(f"{mod}.{a.name}")
    return out


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    return {n: _imports(n, p, known) for n, p in mods.items()}


def _project(graph: dict[str, set[str]], name: str) -> set[str]:
    return {m for m in graph[name] if m in graph}


def test_pure_layers_import_nothing_above_them(graph):
    bad = []
    for name, deps in graph.items():
        for layer, forbidden in FORBIDDEN.items():
            if name == layer or name.startswith(layer + "."):
                bad += [f"{name} -> {d}" for d in deps
                        if any(d == f.rstrip(".") or d.startswith(f.rstrip(".") + ".")
                               for f in forbidden)]
    assert not bad, "\n".join(sorted(bad))


def test_a_model_package_imports_no_other_model_package(graph):
    shared = {"base", "registry", "piecewise"}
    bad = []
    for name in graph:
        parts = name.split(".")
        if parts[:2] != ["rotor_twin", "models"] or len(parts) < 3 or parts[2] in shared:
            continue
        for d in _project(graph, name):
            dp = d.split(".")
            if dp[:2] == ["rotor_twin", "models"] and len(dp) > 2 and dp[2] not in shared \
                    and dp[2] != parts[2]:
                bad.append(f"{name} -> {d}")
    assert not bad, "\n".join(sorted(bad))


def test_no_import_cycles(graph):
    """No module reaches itself through project imports (Tarjan's strongly connected components)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    cycles: list[list[str]] = []
    counter = [0]
    edges = defaultdict(set, {n: _project(graph, n) for n in graph})
    # a module importing its own package's __init__ (for its public face) is not a cycle
    # through the package's own children: drop edges from a package's __init__ to its children
    for n in graph:
        edges[n] = {d for d in edges[n] if not d.startswith(n + ".")}

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not cycles, cycles
