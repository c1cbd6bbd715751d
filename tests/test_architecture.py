"""The layers import only downward; sympy and matplotlib stay off the simulation path."""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

import siro

PACKAGE = pathlib.Path(siro.__file__).parent
LAYERS = ["_files", "description", "model", "simulation", "engines", "analysis", "operation", "presentation",
          "commands", "cli"]


def _layer(module: str) -> int:
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else -1


def _top_level_imports(path: pathlib.Path):
    """Module-level imports only: a lazy import inside a function is a deliberate facade."""
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("siro"):
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names if alias.name.startswith("siro"))


def test_no_layer_imports_a_higher_one():
    for path in PACKAGE.rglob("*.py"):
        module = "siro." + ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        own = _layer(module)
        if own < 0:
            continue
        for imported in _top_level_imports(path):
            assert _layer(imported) <= own, f"{module} imports the higher layer {imported}"


def test_simulating_loads_neither_sympy_nor_matplotlib():
    code = (
        "import sys, siro.cli, siro\n"
        "siro.simulate(siro.default_robot(), theta0=0.04, duration=0.5)\n"
        "bad = [m for m in ('sympy', 'matplotlib') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def _imports_anywhere(path: pathlib.Path, package: str) -> bool:
    """Whether ``path`` imports ``package`` at any depth (a lazy import counts too)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import) and any(a.name.split(".")[0] == package for a in node.names):
            return True
        if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").split(".")[0] == package:
            return True
    return False


def test_only_the_derivation_imports_sympy():
    for path in PACKAGE.rglob("*.py"):
        if path.name != "derivation.py":
            assert not _imports_anywhere(path, "sympy"), path


def test_only_the_mujoco_engine_imports_mujoco():
    engine = PACKAGE / "engines" / "mujoco"
    for path in PACKAGE.rglob("*.py"):
        if engine not in path.parents:
            assert not _imports_anywhere(path, "mujoco"), path


def test_only_presentation_imports_matplotlib():
    for path in PACKAGE.rglob("*.py"):
        if "presentation" not in path.parts:
            assert not _imports_anywhere(path, "matplotlib"), path


def test_every_compiled_module_keys_the_numba_cache():
    """A module with compiled functions missing from the list would keep stale caches."""
    from siro._numba_cache import COMPILED_SOURCES

    compiled = {str(path.relative_to(PACKAGE)) for path in PACKAGE.rglob("*.py")
                if "@numba.njit" in path.read_text() and path.name != "derivation.py"}
    assert compiled <= set(COMPILED_SOURCES)
