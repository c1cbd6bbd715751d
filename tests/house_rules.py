"""The rules of the house, as a checker over a package folder (see docs/architecture.md).

Kept apart from its tests so that a test of the test can run it on a copy of the
package with a deliberate bad import and see it fail.
"""

from __future__ import annotations

import ast
import pathlib
from collections.abc import Iterator

#: The layers, lowest first: a module imports only from its own layer or lower ones.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("_files", "_interrupt", "_lazy", "_numba_cache", "_video"),
    ("description",),
    ("model",),
    ("simulation",),
    ("analysis",),
    ("sweeps", "engines", "control"),
    ("presentation",),
    ("", "studies"),  # "": the package's own __init__, the public API
    ("cli",),
)

#: Lazy imports of a higher layer that are deliberate facades, as python-control's
#: ``TimeResponseData.plot``: (importing module, imported module).
FACADES: frozenset[tuple[str, str]] = frozenset({
    ("siro.simulation.result", "siro.presentation.timeplot"),
})

#: Third-party packages held to one place: package -> module prefixes that may import it.
CONFINED: dict[str, tuple[str, ...]] = {
    "sympy": ("siro.model.derivation", "siro.model.codegen"),
    "mujoco": ("siro.engines.mujoco",),
    "matplotlib": ("siro.presentation", "siro.studies.paper.figures", "siro.studies.operation.figures",
                   "siro.studies.control.figures"),
}


def module_name(package: pathlib.Path, path: pathlib.Path) -> str:
    """``siro.a.b`` for ``a/b.py`` and ``siro.a`` for ``a/__init__.py``."""
    parts = list(path.relative_to(package).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([package.name, *parts])


def modules(package: pathlib.Path) -> dict[str, pathlib.Path]:
    """Every module of the package by dotted name."""
    return {module_name(package, path): path for path in sorted(package.rglob("*.py"))}


def _is_type_checking(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"))


def _walk_runtime(tree: ast.AST) -> Iterator[ast.AST]:
    """Every node at any depth, except what sits under ``if TYPE_CHECKING:``."""
    for node in ast.iter_child_nodes(tree):
        if _is_type_checking(node):
            yield from (n for child in node.orelse for n in _walk_runtime_node(child))
            continue
        yield from _walk_runtime_node(node)


def _walk_runtime_node(node: ast.AST) -> Iterator[ast.AST]:
    yield node
    yield from _walk_runtime(node)


def imports(path: pathlib.Path, name: str, known: set[str]) -> Iterator[tuple[str, int]]:
    """(imported module, line) for every run-time import in a module, lazy ones included.

    ``from a import b`` names the module ``a.b`` when that is a module of the package,
    else ``a``; relative imports are resolved against ``name``.
    """
    is_package = path.name == "__init__.py"
    for node in _walk_runtime(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = name.split(".")
                anchor = anchor[: len(anchor) - node.level + (1 if is_package else 0)]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                full = f"{base}.{alias.name}"
                yield (full if full in known else base), node.lineno


def layer_of(name: str) -> int:
    """The rank of a module's layer; raises for a module no layer names."""
    parts = name.split(".")
    top = parts[1] if len(parts) > 1 else ""
    for rank, members in enumerate(LAYERS):
        if top in members:
            return rank
    raise LookupError(f"{name} belongs to no layer of tests/house_rules.py")


def violations(package: pathlib.Path) -> list[str]:
    """Every broken rule of the house, one line each (empty when the house is in order)."""
    found: list[str] = []
    table = modules(package)
    known = set(table)
    root = package.name
    graph: dict[str, set[str]] = {name: set() for name in table}
    for name, path in table.items():
        for imported, line in imports(path, name, known):
            where = f"{name}:{line}"
            top_package = imported.split(".")[0]
            if top_package in CONFINED and not name.startswith(CONFINED[top_package]):
                found.append(f"{where} imports {top_package} outside {', '.join(CONFINED[top_package])}")
            if top_package != root:
                continue
            if imported == root and name != root:
                found.append(f"{where} imports the package's public API ('from {root} import'); name the module")
                continue
            if imported not in known:
                found.append(f"{where} imports {imported}, which is no module of the package")
                continue
            graph[name].add(imported)
            try:
                own, other = layer_of(name), layer_of(imported)
            except LookupError as error:
                found.append(str(error))
                continue
            if other > own and (name, imported) not in FACADES:
                found.append(f"{where} imports the higher layer {imported}")
            studies = [n.split(".")[2] for n in (name, imported) if n.startswith(f"{root}.studies.")]
            if len(studies) == 2 and studies[0] != studies[1]:
                found.append(f"{where}: the study {studies[0]} imports the study {studies[1]}")
    for name in table:
        try:
            layer_of(name)
        except LookupError as error:
            found.append(str(error))
    found += [f"import cycle: {' -> '.join(cycle)}" for cycle in cycles(graph)]
    return found


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle through each strongly connected group of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.append(member)
                if member == node:
                    break
            if len(group) > 1 or node in graph.get(node, ()):
                groups.append(group)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return [_path_through(group, graph) for group in groups]


def _path_through(group: list[str], graph: dict[str, set[str]]) -> list[str]:
    """The shortest closed walk start -> ... -> start inside one group, for the message."""
    members = set(group)
    start = min(group)
    parents: dict[str, str] = {}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for nxt in sorted(graph[node] & members):
                if nxt == start:
                    walk = [node]
                    while walk[-1] != start:
                        walk.append(parents[walk[-1]])
                    return [start, *reversed(walk[:-1]), start] if node != start else [start, start]
                if nxt not in parents:
                    parents[nxt] = node
                    following.append(nxt)
        frontier = following
    return [start, "...", start]
