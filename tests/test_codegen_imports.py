"""codegen imports downwards only (issue 21): no import circle among its modules, none hidden inside
functions. The module-level import graph is read from the source with ``ast``."""

from __future__ import annotations

import ast
from pathlib import Path

CODEGEN = Path(__file__).resolve().parents[1] / "src" / "volterra_sym" / "codegen"


def _imports() -> tuple[dict[str, set[str]], list[tuple[str, str]]]:
    """``(module -> codegen modules it imports at module level, [(module, import inside a function)])``."""
    names = {f.stem for f in CODEGEN.glob("*.py")}
    graph, hidden = {}, []
    for f in sorted(CODEGEN.glob("*.py")):
        tree = ast.parse(f.read_text(encoding="utf-8"))
        top = {id(n) for n in tree.body}
        graph[f.stem] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module in names:
                if id(node) in top:
                    graph[f.stem].add(node.module)
                else:
                    hidden.append((f.stem, node.module))
    return graph, hidden


def test_no_function_level_imports_of_codegen_modules():
    assert _imports()[1] == []


def test_the_module_level_graph_has_no_cycle():
    graph = _imports()[0]
    done, path = set(), []

    def visit(v):
        assert v not in path, f"import circle: {' -> '.join(path[path.index(v):] + [v])}"
        if v in done:
            return
        path.append(v)
        for w in sorted(graph[v]):
            visit(w)
        path.pop()
        done.add(v)

    for v in sorted(graph):
        visit(v)
    assert graph["_emit"] >= {"_build"} and "_emit" in graph["_output"]  # the flow: build -> emit -> output
