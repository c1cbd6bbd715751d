"""The command line as a user runs it, through typer's CliRunner on the real ``siro`` app."""

from __future__ import annotations

import pathlib
from collections.abc import Callable

import pytest
from typer.testing import CliRunner, Result

from siro.cli.app import app


def invoke(*args: object) -> Result:
    """``siro ARGS...``: stdout and stderr in ``output``, stderr alone in ``stderr``."""
    return CliRunner().invoke(app, [str(arg) for arg in args])


@pytest.fixture
def run() -> Callable[..., Result]:
    return invoke


@pytest.fixture(scope="module")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """A 0.5 s planar run written as CSV, for the commands that read a result."""
    out = tmp_path_factory.mktemp("result") / "run.csv"
    done = invoke("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "0.5", "--out", out)
    assert done.exit_code == 0, done.output
    return out


def _one_error_line(result: Result) -> str:
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    return lines[0]


@pytest.fixture
def error_line() -> Callable[[Result], str]:
    """The single line a refused command prints, checked to be alone and to start with ``error: ``."""
    return _one_error_line


@pytest.fixture(scope="module")
def mujoco_state(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """FILE.3d.nc of a 0.5 s run of the full robot in MuJoCo, for the render command."""
    out = tmp_path_factory.mktemp("mujoco") / "mj.csv"
    done = invoke("simulate", "--engine", "mujoco", "--theta0", "2.5", "--psi0", "0", "--duration", "0.5",
                  "--sample-rate", "50", "--out", out)
    assert done.exit_code == 0, done.output
    return out.with_suffix(".3d.nc")
