"""The house rules of docs/architecture.md, checked on the source tree.

- every module holds one concept and at most 500 lines;
- imports only go down the layers (a module may import its own room and the rooms below it);
- there is no import cycle between modules, counting the imports inside functions;
- the transient engine's ``simulate()`` wires its parts together in under 60 lines.

Imports under ``if TYPE_CHECKING:`` are annotations only and are not counted.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "bhadyn"

#: The rooms from the bottom up; "" is the package's top-level base modules.
LAYERS = ("", "model", "fe", "physics", "solve", "analysis", "io", "plot", "studies", "cli")
#: Top-level modules below every room (the public facade ``bhadyn/__init__.py`` is above all).
BASE = {"bhadyn.errors", "bhadyn.version", "bhadyn.jsonable", "bhadyn.jit"}
MAX_LINES = 500
MAX_SIMULATE_LINES = 60


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(path: Path, name: str) -> set[str]:
    """Modules of the package that ``name`` imports at run time (module or function level)."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            for alias in node.names:  # `from bhadyn.x import y` where y is a module
                if f"{module}.{alias.name}" in MODULES:
                    found.add(f"{module}.{alias.name}")
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return {m for m in found if m == "bhadyn" or m.startswith("bhadyn.")} & set(MODULES) - {name}


GRAPH = {name: _imports(path, name) for name, path in MODULES.items()}


def _layer(name: str) -> int:
    parts = name.split(".")
    if name == "bhadyn":
        return len(LAYERS)  # the public facade sits on top
    if len(parts) == 2 and name in BASE:
        return 0
    room = parts[1]
    assert room in LAYERS, f"{name}: module outside the rooms {LAYERS[1:]} (or add it to BASE)"
    return LAYERS.index(room)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_is_at_most_500_lines(name: str) -> None:
    n = len(MODULES[name].read_text().splitlines())
    assert n <= MAX_LINES, f"{name} has {n} lines (at most {MAX_LINES})"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_only_go_down_the_layers(name: str) -> None:
    own = _layer(name)
    up = sorted(m for m in GRAPH[name] if _layer(m) > own)
    assert not up, f"{name} (layer {LAYERS[own] or 'base'}) imports from above: {up}"


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as a list of nodes (first repeated at the end), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def walk(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state and (found := walk(nxt)) is not None:
                return found
        stack.pop()
        state[node] = 2
        return None

    for name in sorted(graph):
        if name not in state and (found := walk(name)) is not None:
            return found
    return None


def test_no_import_cycle() -> None:
    cycle = _find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_the_checks_can_fail() -> None:
    """The rules must be able to fail: a cycle in a fake graph, the order of the layers, and
    a function-level import of a real module seen by the parser."""
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _find_cycle({"a": {"b"}, "b": set()}) is None
    order = ["bhadyn.errors", "bhadyn.model.mesh", "bhadyn.solve.transient.engine",
    "bhadyn.cli.app"]
    assert [_layer(m) for m in order] == sorted(_layer(m) for m in order)
    assert len({_layer(m) for m in order}) == len(order)
    # bhadyn/__init__.py imports the rooms below it: the graph must see those edges
    assert "bhadyn.solve" in GRAPH["bhadyn"] and "bhadyn.model" in GRAPH["bhadyn"]


def test_simulate_is_under_60_lines() -> None:
    path = PACKAGE / "solve" / "transient" / "engine.py"
    tree = ast.parse(path.read_text())
    fn = next(
        n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "simulate"
    )
    body = fn.body[1:] if isinstance(fn.body[0], ast.Expr) else fn.body  # without docstring
    n = body[-1].end_lineno - fn.lineno + 1 - (fn.body[0].end_lineno - fn.body[0].lineno + 1)
    assert n < MAX_SIMULATE_LINES, f"simulate() is {n} lines without its docstring"
