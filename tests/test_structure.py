"""The package's structure: imports run one way (no cycle among the modules of toolkit/, the
imports inside functions counted too), and the planner's modules hold no long function."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "toolkit"
NAME = "cortical"
PLANNER_MODULES = ("virtual_target", "descent", "finish", "record", "assemble", "planner")
MAX_LINES = 80


def import_graph(folder: Path = PACKAGE, name: str = NAME) -> dict[str, set[str]]:
    """module -> the package's modules it imports anywhere in its file (module level, inside
    functions, under TYPE_CHECKING): relative imports and absolute ``cortical.`` ones."""
    modules = {p.stem for p in folder.glob("*.py") if p.stem != "__init__"}
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for m in modules:
        tree = ast.parse((folder / f"{m}.py").read_text())
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.ImportFrom):
                if node.level == 1:  # from .x import y, from . import x
                    targets = ([node.module.split(".")[0]] if node.module
                               else [a.name for a in node.names])
                elif node.level == 0 and node.module and node.module.startswith(name + "."):
                    targets = [node.module.split(".")[1]]
                elif node.level == 0 and node.module == name:  # from cortical import x
                    targets = [a.name for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name.split(".")[1] for a in node.names
                           if a.name.startswith(name + ".")]
            graph[m].update(t for t in targets if t in modules and t != m)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as the modules along it (first == last), or None."""
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def visit(v: str) -> list[str] | None:
        state[v] = 1
        path.append(v)
        for w in sorted(graph[v]):
            if state.get(w) == 1:
                return path[path.index(w):] + [w]
            if w not in state:
                found = visit(w)
                if found:
                    return found
        state[v] = 2
        path.pop()
        return None

    for v in sorted(graph):
        if v not in state:
            found = visit(v)
            if found:
                return found
    return None


def long_functions(folder: Path = PACKAGE, modules=PLANNER_MODULES,
                   limit: int = MAX_LINES) -> list[str]:
    """``module:line name (N lines)`` for every function or method longer than ``limit``
    lines (its decorators and docstring included)."""
    out = []
    for m in modules:
        tree = ast.parse((folder / f"{m}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                n = node.end_lineno - first + 1
                if n > limit:
                    out.append(f"{m}:{node.lineno} {node.name} ({n} lines)")
    return out


def test_the_package_imports_run_one_way():
    graph = import_graph()
    assert "planner" in graph and graph["planner"]
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_a_cycle_is_found():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_the_planners_modules_hold_no_long_function():
    assert long_functions() == []


def test_the_public_api_resolves_each_name_to_its_home():
    import importlib

    import cortical

    for name in cortical.__all__:
        value = getattr(cortical, name)
        assert value.__name__ == name
        assert getattr(importlib.import_module(value.__module__), name) is value
    assert cortical.plan_task.__module__ == "cortical.assemble"
