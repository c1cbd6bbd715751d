"""What the command line loads: its help no engine, ``siro simulate`` only what a planar run needs.

Each case runs in a fresh Python and reads ``sys.modules`` at its end: which packages
were imported is a fact of the code, not a timing. Why it matters: numpy, numba and
the engine take half a second to load, xarray, pandas or matplotlib each another.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest
from child_processes import SOURCE

#: Packages that no planar run written as CSV needs.
NOT_FOR_A_RUN = ("xarray", "pandas", "pyarrow", "netCDF4", "matplotlib", "mujoco", "sympy", "dask", "rich")
#: Packages that the command line's help and option checks need neither.
NOT_FOR_THE_HELP = ("numpy", "numba", "scipy", *NOT_FOR_A_RUN)


def _loaded(code: str, packages: tuple[str, ...]) -> list[str]:
    """The ``packages`` a fresh Python has imported after running ``code``."""
    report = f"\nimport json, sys\nprint(json.dumps([p for p in {list(packages)!r} if p in sys.modules]))\n"
    done = subprocess.run([sys.executable, "-c", code + report], capture_output=True, text=True, check=True,
                          env={**os.environ, "PYTHONPATH": SOURCE})
    return json.loads(done.stdout.splitlines()[-1])


def test_importing_the_command_line_loads_no_engine():
    assert _loaded("import siro.cli.app", NOT_FOR_THE_HELP) == []


def test_the_help_of_simulate_loads_no_engine():
    code = ("from siro.cli.app import app\n"
            "try:\n    app(['simulate', '--help'])\nexcept SystemExit:\n    pass\n")
    assert _loaded(code, NOT_FOR_THE_HELP) == []


def test_the_public_api_loads_the_engine_on_first_use():
    assert _loaded("import siro", NOT_FOR_THE_HELP) == []
    assert "numba" in _loaded("import siro\nsiro.simulate", ("numba",))


@pytest.mark.parametrize("engine_first", [False, True], ids=["function first", "submodule first"])
def test_siro_simulation_simulate_is_the_function_however_it_is_first_imported(engine_first):
    """The package's name ``simulate`` stays the function even when its submodule of that name loads first."""
    first = "import siro.simulation.simulate\n" if engine_first else ""
    code = first + ("import siro, siro.simulation\nfrom siro.simulation import simulate\n"
                    "assert callable(simulate) and simulate is siro.simulation.simulate is siro.simulate\n"
                    "assert simulate.__module__ == 'siro.simulation.simulate'\n")
    _loaded(code, ())


def test_a_planar_run_written_as_csv_loads_no_table_or_plot_library(tmp_path: pathlib.Path):
    out = tmp_path / "run.csv"
    code = ("from siro.cli.app import app\n"
            "try:\n"
            f"    app(['simulate', '--theta0', '2.5', '--psi0', '0', '--duration', '0.5', '--out', {str(out)!r}])\n"
            "except SystemExit as end:\n"
            "    assert end.code == 0, end.code\n")
    assert _loaded(code, NOT_FOR_A_RUN) == []
    assert out.exists()
