"""The toolkit's modules import one another without a cycle (imports under ``TYPE_CHECKING`` are
for the type checker and left out; imports inside functions count)."""

from __future__ import annotations

import ast
from pathlib import Path

from conftest import ROOT


def _modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for path in (ROOT / "toolkit").rglob("*.py"):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if package else parts)] = (path, package)
    return out


def _imports(tree: ast.AST, name: str, package: bool, known: dict) -> set[str]:  # type: ignore[type-arg]
    """The toolkit modules ``tree`` imports at run time."""
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                here = name.split(".") if package else name.split(".")[:-1]
                here = here[:len(here) - (node.level - 1)]
                base = ".".join(here + ([node.module] if node.module else []))
            subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in known]
            # ``from . import playback`` imports the submodule, not the names of its package's
            # ``__init__`` (which is only being initialised, as for any submodule import)
            targets = subs if subs and len(subs) == len(node.names) else [base] + subs
        else:
            continue
        found |= {t for t in targets if t in known and t != name}
    return found


def import_graph() -> dict[str, set[str]]:
    known = _modules()
    return {name: _imports(ast.parse(path.read_text()), name, package, known)
            for name, (path, package) in known.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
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
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_among_toolkit_modules():
    assert cycles(import_graph()) == []


def test_the_cycle_finder_finds_a_cycle_and_the_graph_sees_planning():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    graph = import_graph()
    assert "toolkit.planning.ends" in graph["toolkit.planning.core"]  # relative imports resolved
    assert "toolkit.planning.planner" not in graph["toolkit.planning.batch"]  # the batch driver: tables only
