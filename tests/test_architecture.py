"""The house holds: layers import downward, no cycles, studies apart, heavy packages in one place each."""

from __future__ import annotations

import pathlib
import shutil
import subprocess
import sys

import pytest
from house_rules import violations

import siro

PACKAGE = pathlib.Path(siro.__file__).parent


def test_the_package_breaks_no_rule_of_the_house():
    assert violations(PACKAGE) == []


@pytest.fixture()
def package_copy(tmp_path: pathlib.Path) -> pathlib.Path:
    copy = tmp_path / "siro"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert violations(copy) == []
    return copy


def _add(copy: pathlib.Path, module: str, line: str) -> None:
    path = copy / module
    path.write_text(path.read_text() + "\n" + line + "\n")


@pytest.mark.parametrize(("module", "line", "expected"), [
    ("simulation/batch.py", "from siro.analysis import metrics", "imports the higher layer siro.analysis.metrics"),
    ("model/equations.py", "def lazy():\n    from siro.simulation import dop853", "higher layer"),
    ("studies/paper/study.py", "from siro.studies.operation import gait", "the study paper imports the study operation"),
    ("analysis/modes.py", "from siro import simulate", "public API"),
    ("simulation/simulate.py", "import matplotlib.pyplot", "imports matplotlib outside"),
    ("analysis/damping.py", "def lazy():\n    import sympy", "imports sympy outside"),
    ("description/silo.py", "import mujoco", "imports mujoco outside"),
    # a cycle inside one layer: simulation.result already imports simulation.simulate's layer-mates
    ("simulation/dop853.py", "from siro.simulation import hybrid", "import cycle"),
    ("analysis/lyapunov.py", "from siro.analysis import poincare", "import cycle"),
])
def test_a_bad_import_is_caught(package_copy: pathlib.Path, module: str, line: str, expected: str):
    _add(package_copy, module, line)
    if expected == "import cycle" and "poincare" in line:
        _add(package_copy, "analysis/poincare.py", "from siro.analysis import lyapunov")
    found = violations(package_copy)
    assert any(expected in v for v in found), found


def test_a_module_outside_every_layer_is_caught(package_copy: pathlib.Path):
    (package_copy / "_helpers.py").write_text('"""A module no layer names."""\n')
    assert any("belongs to no layer" in v for v in violations(package_copy))


def test_type_checking_imports_do_not_count(package_copy: pathlib.Path):
    _add(package_copy, "description/robot.py",
         "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from siro.simulation.result import SimulationResult")
    assert violations(package_copy) == []


def test_simulating_loads_neither_sympy_nor_matplotlib():
    code = (
        "import sys, siro.cli.app, siro\n"
        "siro.simulate(siro.default_robot(), theta0=0.04, duration=0.5)\n"
        "bad = [m for m in ('sympy', 'matplotlib', 'mujoco') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_every_compiled_module_keys_the_numba_cache():
    """A module with compiled functions missing from the list would keep stale caches."""
    from siro._numba_cache import COMPILED_SOURCES

    compiled = {str(path.relative_to(PACKAGE)) for path in PACKAGE.rglob("*.py")
                if "@numba.njit" in path.read_text() and path.name != "codegen.py"}
    assert compiled <= set(COMPILED_SOURCES)
