"""The modules of ``volterra_sym`` import downwards only: the import graph has no cycle.

Every ``import`` / ``from ... import`` of a ``volterra_sym`` module is an edge, wherever it
stands: at module level, inside a function (an import hidden there to break a circle is
still a circle), or under ``if TYPE_CHECKING:``. ``from .pkg import name`` counts as an
edge to ``pkg`` and, when ``pkg.name`` is a module, to it. A package's ``__init__`` is
the node ``pkg`` itself; importing a submodule does not add an edge to its package.

:data:`KNOWN_CYCLES` lists the circles left on purpose, each as the set of its modules (a
strongly connected component of the graph); empty it when the work that removes them lands
(a listed circle that is gone fails :func:`test_known_cycles_still_exist`, so the list
never goes stale).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGE = "volterra_sym"

#: circles known and left on purpose (none: every room imports downwards)
KNOWN_CYCLES: list[frozenset[str]] = []


def module_names(root: Path, package: str) -> dict[str, Path]:
    """``{dotted name: file}`` of every module of ``package`` under ``root`` (``__init__`` as the package)."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> str:
    """The absolute module name a ``from`` import names (relative levels resolved)."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph(root: Path, package: str) -> dict[str, set[str]]:
    """``{module: the package modules it imports}`` from every import statement in every module."""
    names = module_names(root, package)
    graph: dict[str, set[str]] = {m: set() for m in names}
    for module, path in names.items():
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(module, path, node)
                targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
            for target in targets:
                # ``import a.b.c`` imports a.b.c; the longest known prefix is the module
                while target and target not in names:
                    target = target.rpartition(".")[0]
                if target and target != module:
                    graph[module].add(target)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components with more than one module (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(frozenset(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found, key=sorted)


def one_cycle(graph: dict[str, set[str]], component: frozenset[str]) -> list[str]:
    """A closed path ``a -> b -> ... -> a`` through the first module of ``component`` (breadth first)."""
    start = min(component)
    paths = {start: [start]}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(graph[v] & component):
            if w == start:
                return paths[v] + [start]
            if w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    raise AssertionError(f"{sorted(component)} is not strongly connected")


def _describe(graph, components) -> str:
    return "\n".join(" -> ".join(one_cycle(graph, c)) for c in components)


def test_the_package_imports_downwards_only():
    graph = import_graph(SRC, PACKAGE)
    found = cycles(graph)
    print("import cycles of volterra_sym:\n" + (_describe(graph, found) or "(none)"))
    unexpected = [c for c in found if c not in KNOWN_CYCLES]
    assert not unexpected, "import cycles (break them by moving the shared piece down):\n" + _describe(graph, unexpected)


def test_known_cycles_still_exist():
    """A circle listed in :data:`KNOWN_CYCLES` that no longer exists is removed from the list."""
    found = cycles(import_graph(SRC, PACKAGE))
    gone = [sorted(c) for c in KNOWN_CYCLES if c not in found]
    assert not gone, f"these known import cycles are gone (or changed): remove them from KNOWN_CYCLES: {gone}"


def test_the_graph_sees_imports_inside_functions_and_relative_ones(tmp_path):
    """A circle closed by an import inside a function, written relatively, is found and printed."""
    pkg = tmp_path / "demo"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from .low import value\n")
    (pkg / "high.py").write_text("from .sub import low\n")
    (pkg / "sub" / "low.py").write_text("value = 1\n\ndef late():\n    from .. import high\n    return high\n")
    (pkg / "other.py").write_text("import demo.sub.low\n")
    graph = import_graph(tmp_path, "demo")
    assert graph["demo.high"] == {"demo.sub", "demo.sub.low"}
    assert graph["demo.sub.low"] == {"demo", "demo.high"}
    assert graph["demo.other"] == {"demo.sub.low"}
    found = cycles(graph)
    assert found == [frozenset({"demo.high", "demo.sub", "demo.sub.low"})]
    assert one_cycle(graph, found[0]) == ["demo.high", "demo.sub.low", "demo.high"]


@pytest.mark.parametrize("pair", [("volterra_sym._model", "volterra_sym._shift"),
                                  ("volterra_sym._equilibria", "volterra_sym._model"),
                                  ("volterra_sym._simulate", "volterra_sym._simulate_system")])
def test_the_removed_circles_stay_removed(pair):
    """The two circles issue 21 removed: the model and the single-equation simulation are the upper rooms."""
    upper, lower = pair
    graph = import_graph(SRC, PACKAGE)
    assert upper not in graph[lower]
    assert not any(frozenset(pair) <= c for c in cycles(graph))
