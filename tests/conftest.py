"""Texts and files several test folders share: the opening of a sweep SPEC, a robot file with changes, a silo."""

from __future__ import annotations

import json
import pathlib
from collections.abc import Callable, Sequence

import pytest

from siro.description import default_robot
from siro.description.silo import default_silo, silo_from_dict


def _sweep_spec_text(*, duration: float, theta0_points: int = 3, psi0: Sequence[float] = (-4.0, 4.0),
                     extra: str = "", silo: str | None = None, wall: bool = True) -> str:
    values = ", ".join(repr(float(value)) for value in psi0)
    head = (f"silo = {json.dumps(silo)}\n" if silo is not None else "") + ("" if wall else "wall = false\n")
    return (f"\n{head}duration = {float(duration)!r}\nsample_rate = 100.0\n[solver]\nrtol = 1e-9\n"
            f"[axes.theta0]\ngrid = [0.0, 6.0, {theta0_points}]\n[axes.psi0]\nvalues = [{values}]\n{extra}")


@pytest.fixture(scope="session")
def sweep_spec_text() -> Callable[..., str]:
    """``sweep_spec_text(duration=..., theta0_points=3, psi0=(-4.0, 4.0), extra="", silo=None, wall=True)``.

    A SPEC's TOML text, the opening every sweep test starts from: ``silo = SILO`` if given,
    ``wall = false`` unless ``wall``, then ``duration``, ``sample_rate = 100.0``, ``[solver]
    rtol = 1e-9``, theta0 on the grid ``[0.0, 6.0, theta0_points]`` deg and psi0 on the listed
    ``psi0`` deg, then ``extra`` (more tables) as given. The text starts with a blank line.
    """
    return _sweep_spec_text


@pytest.fixture
def robot_file(tmp_path: pathlib.Path) -> Callable[..., pathlib.Path]:
    """``robot_file(name="robot.toml", **changes)``: TMP_PATH/NAME holding the default robot with CHANGES.

    Changes are robot keys as ``Robot.replace`` takes them, e.g. ``robot_file(**{"cable.length": 4.0})``.
    """

    def write(name: str = "robot.toml", **changes: object) -> pathlib.Path:
        path = tmp_path / name
        path.write_text(default_robot().replace(**changes).to_toml())
        return path

    return write


def _silo_text(**changes: float) -> str:
    data = default_silo().to_dict()
    for name, value in changes.items():
        section, key = name.split(".")
        data[section][key] = value
    return silo_from_dict(data).to_toml()


@pytest.fixture(scope="session")
def silo_text() -> Callable[..., str]:
    """``silo_text(**changes)``: the default silo with CHANGES (``"cylinder.diameter": 3.8``) as TOML text."""
    return _silo_text
