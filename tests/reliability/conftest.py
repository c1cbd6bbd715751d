"""The reliability suite: each class of issue 10 replayed as tests that failed on main."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from typer.testing import CliRunner, Result

from siro.cli.app import app


def _invoke(*args: object) -> Result:
    """``siro ARGS...`` in this process: stdout and stderr together in ``output``."""
    return CliRunner().invoke(app, [str(arg) for arg in args])


def _one_error_line(result: Result) -> str:
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    return lines[0]


@pytest.fixture
def siro() -> Callable[..., Result]:
    """``siro(*args)``: run the real ``siro`` app through typer's CliRunner."""
    return _invoke


@pytest.fixture
def refused(siro: Callable[..., Result]) -> Callable[..., str]:
    """``refused(*args)``: run ``siro`` and return its one ``error:`` line, checked to exit with code 2."""

    def run(*args: object) -> str:
        result = siro(*args)
        line = _one_error_line(result)
        assert result.exit_code == 2, result.output
        return line

    return run
