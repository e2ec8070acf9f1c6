"""Imports flow one way: the import graph of platform/ and components/ (every import statement, module-level or
inside a function, read with `ast`) has no cycle, and every import inside a function in platform/ says why it is
there (a comment on its line or the line above: a slow import only one command needs, an optional backend, ...)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from conftest import ROOT

PACKAGES = ("platform", "components")


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(path): path for package in PACKAGES for path in sorted((ROOT / package).rglob("*.py"))}


def imported(node: ast.Import | ast.ImportFrom, importer: str, known: dict[str, Path]) -> set[str]:
    """The repository modules an import statement imports: `from platform import tracking` is platform.tracking
    (a module), `from platform.build import validate` is platform.build."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        base = node.module or ""
        if node.level:  # relative: from the importer's package
            package = importer.split(".")
            package = package[: len(package) - node.level + (1 if known[importer].name == "__init__.py" else 0)]
            base = ".".join([*package, *([base] if base else [])])
        names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base for alias in node.names]
    found = set()
    for name in names:
        while name and name not in known:
            name = name.rpartition(".")[0]
        if name and name != importer:
            found.add(name)
    return found


def import_graph() -> dict[str, set[str]]:
    known = modules()
    graph = {}
    for name, path in known.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        nodes = [node for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))]
        graph[name] = set().union(*(imported(node, name, known) for node in nodes)) if nodes else set()
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for successor in sorted(graph[node]):
            if successor not in index:
                visit(successor)
                low[node] = min(low[node], low[successor])
            elif successor in on_stack:
                low[node] = min(low[node], index[successor])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_cycle_finder_finds_a_cycle_and_only_cycles():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def test_imports_are_read_including_function_level_and_relative_ones():
    graph = import_graph()
    assert "platform.config" in graph["platform.sweep"]  # from platform.config import ...
    assert "platform.tracking" in graph["platform.config"]  # from platform import tracking
    assert "components.registry" in graph["platform.__main__"]  # inside list_components
    assert "platform.report" in graph["platform.sweep"]  # inside report()


def test_platform_and_components_import_without_cycles():
    assert cycles(import_graph()) == []


def test_no_upward_imports_from_families_into_the_command_line():
    graph = import_graph()
    assert not any("platform.__main__" in graph[name] for name in graph)


def uncommented_function_imports(path: Path) -> list[str]:
    lines = path.read_text().splitlines()
    tree = ast.parse("\n".join(lines))
    found = []
    for function in (n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))):
        for node in ast.walk(function):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                own = lines[node.lineno - 1 : node.end_lineno]
                above = node.lineno - 2  # the nearest line above that is not another import of the same block
                while above > 0 and (lines[above].strip().startswith(("import ", "from ")) or not lines[above].strip()):
                    above -= 1
                if not any("#" in line for line in own) and not lines[above].strip().startswith("#"):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {lines[node.lineno - 1].strip()}")
    return found


@pytest.mark.parametrize("path", sorted((ROOT / "platform").rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_function_level_import_in_platform_says_why(path):
    assert uncommented_function_imports(path) == []
