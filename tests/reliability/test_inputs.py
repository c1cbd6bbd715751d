"""Inputs that used to give a traceback, or nothing, get one line naming the field, the value and the rule.

Issue 10, "Tracebacks instead of one line", for what the user hands to siro: description
files and paths, settings, result files, and the errors that cross a process boundary.
Each test's docstring says what main did before (commit 9f2c0ad), so that each is seen to
fail there.
"""

from __future__ import annotations

import pickle

import pytest

from siro.description import DescriptionError, default_robot, load_robot
from siro.description.robot import DEFAULT_ROBOT_PATH
from siro.description.silo import DEFAULT_SILO_PATH, default_silo, load_silo
from siro.simulation.settings import SolverSettings, check_initial


def _one_line(error: BaseException) -> str:
    message = str(error)
    assert "\n" not in message and "Traceback" not in message
    return message


# ----------------------------------------------------------------------------
# Description files and paths
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(("default_path", "load", "default"), [
    (DEFAULT_ROBOT_PATH, load_robot, default_robot),
    (DEFAULT_SILO_PATH, load_silo, default_silo),
])
def test_a_file_with_a_utf8_byte_order_mark_reads(tmp_path, default_path, load, default):
    """Main: ``robot.toml: not valid TOML: Invalid statement (at line 1, column 1)``.

    A byte-order mark is valid UTF-8 (Notepad writes one); the file is the default's.
    """
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + default_path.read_bytes())
    assert load(path) == default()


@pytest.mark.parametrize("load", [load_robot, load_silo])
@pytest.mark.parametrize(("path", "shown"), [(5, "5"), (2.5, "2.5"), (b"robot.toml", "b'robot.toml'")])
def test_something_that_is_no_path_is_one_line(load, path, shown):
    """Main: ``AttributeError: 'int' object has no attribute 'read_bytes'`` (a traceback)."""
    with pytest.raises(DescriptionError) as caught:
        load(path)
    assert _one_line(caught.value) == f"path = {shown}: must be a path to a TOML file"


def test_an_object_that_is_no_path_is_one_line():
    """Main: ``AttributeError: 'object' object has no attribute 'read_bytes'``."""
    with pytest.raises(DescriptionError, match=r"^path = <object object at .*>: must be a path to a TOML file$"):
        load_silo(object())


def test_a_path_with_a_nul_character_is_one_line():
    """Main: ``ValueError: embedded null byte`` without the path or the kind of file."""
    with pytest.raises(DescriptionError, match="^a\x00b.toml: cannot read robot description: embedded null byte$"):
        load_robot("a\x00b.toml")


# ----------------------------------------------------------------------------
# Settings given in Python: the one validator checks types too
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(("changes", "message"), [
    # main: accepted, and the compiled engine truncated 1.5 to 1
    ({"max_steps": 1.5}, "solver.max_steps = 1.5: must be a positive integer"),
    # main: TypeError: must be real number, not str
    ({"rtol": "1e-9"}, "solver.rtol = '1e-9': must be a number, not a string"),
    # main: accepted, an event capacity of one
    ({"event_capacity": True}, "solver.event_capacity = True: must be a number, not a boolean"),
    # main: TypeError: must be real number, not NoneType
    ({"atol": None}, "solver.atol = None: must be a number, not None"),
])
def test_solver_settings_of_the_wrong_type_are_one_line(changes, message):
    """Main accepted 1.5 steps and ``True`` events, and raised a bare ``TypeError`` for a string."""
    with pytest.raises(DescriptionError) as caught:
        SolverSettings(**changes)
    assert _one_line(caught.value) == message
    assert caught.value.key == f"solver.{next(iter(changes))}"


def test_numpy_integers_and_floats_are_still_settings():
    np = pytest.importorskip("numpy")
    settings = SolverSettings(max_steps=np.int64(1000), rtol=np.float64(1e-9))
    assert settings.max_steps == 1000 and settings.rtol == 1e-9


_INITIAL = {"theta0": 0.01, "psi0": 0.0, "theta_rate0": 0.0, "psi_rate0": 0.0, "duration": 1.0, "sample_rate": 100.0}


@pytest.mark.parametrize(("name", "value", "message"), [
    # main: accepted, a run of 1 s
    ("duration", True, "duration = True: must be a number, not a boolean"),
    # main: TypeError: must be real number, not str
    ("sample_rate", "100", "sample_rate = '100': must be a number, not a string"),
    # main: TypeError: must be real number, not NoneType
    ("theta0", None, "theta0 = None: must be a number, not None"),
])
def test_initial_conditions_of_the_wrong_type_are_one_line(name, value, message):
    """Main accepted ``duration=True`` and raised a bare ``TypeError`` for a string or ``None``."""
    with pytest.raises(DescriptionError) as caught:
        check_initial(**{**_INITIAL, name: value})
    assert _one_line(caught.value) == message


def test_an_integer_too_large_for_a_float_breaks_the_rule_in_one_line():
    """Main: ``OverflowError: int too large to convert to float`` from ``math.isfinite``."""
    with pytest.raises(DescriptionError, match=r"^solver\.max_step = 1000\d+: must be a positive finite number$"):
        SolverSettings(max_step=10**400)


# ----------------------------------------------------------------------------
# Errors that cross a process boundary
# ----------------------------------------------------------------------------


def test_a_description_error_survives_pickling():
    """A worker's error reaches the parent through pickle.

    Main already round-tripped a ``DescriptionError`` (``key`` and ``source`` ride in its
    ``__dict__``); ``siro paper``'s "a worker process died" came from
    :class:`siro.simulation.SimulationError`, whose constructor needs the partial result
    (``simulate.py``, not part of this suite). This keeps the description's promise.
    """
    robot = default_robot().to_dict()
    robot["arms"]["mass"] = -1.0
    from siro.description import robot_from_dict

    with pytest.raises(DescriptionError) as caught:
        robot_from_dict(robot, source="worker.toml")
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is DescriptionError
    assert str(back) == str(caught.value) == "worker.toml: arms.mass = -1.0: must be a positive finite number"
    assert (back.key, back.source) == ("arms.mass", "worker.toml")
