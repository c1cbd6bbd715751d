"""Inputs that used to give a traceback, or nothing, get one line naming the field, the value and the rule.

Issue 10, "Tracebacks instead of one line", for what the user hands to siro: description
files and paths, settings, result files, and the errors that cross a process boundary.
Each test's docstring says what main did before (commit 9f2c0ad), so that each is seen to
fail there.
"""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from siro.description import DescriptionError, default_robot, load_robot
from siro.description.robot import DEFAULT_ROBOT_PATH
from siro.description.silo import DEFAULT_SILO_PATH, default_silo, load_silo
from siro.simulation import read_result, simulate
from siro.simulation.io import FORMAT_VERSION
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


# ----------------------------------------------------------------------------
# Result files: damaged, cut short, of another version, not a siro result
# ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def result():
    """2 s at 100 Hz: 201 rows, a few events."""
    return simulate(default_robot(), theta0=math.radians(2.5), duration=2.0, sample_rate=100.0)


def _read_error(path) -> str:
    with pytest.raises(ValueError) as caught:
        read_result(path)
    return _one_line(caught.value)


def _edit_side_file(side, change) -> None:
    document = json.loads(side.read_text())
    change(document)
    side.write_text(json.dumps(document))


def test_a_truncated_events_file_is_one_line(result, tmp_path):
    """Main: ``result = '.../x.csv': cannot be read (Unterminated string ...)``: the table named, not the file at fault."""
    side = result.write(tmp_path / "x.csv")
    side.write_text(side.read_text()[:500])
    assert _read_error(tmp_path / "x.csv").startswith(f"{side}: not valid JSON, damaged or cut short (")


@pytest.mark.parametrize(("change", "message"), [
    # main: one line, "... lacks or garbles 'robot'"; kept, naming the file first
    (lambda d: d.pop("robot"), "robot: missing"),
    # main: read silently, a sample rate of "abc"
    (lambda d: d.update(sample_rate="abc"), 'sample_rate = "abc": must be a positive finite number'),
    # main: read silently
    (lambda d: d.update(duration=None), "duration = None: must be a finite number >= 0"),
    # main: ValueError: could not convert string to float: 'x' (no file named)
    (lambda d: d["initial"].update(theta="x"), "initial = {...}: must be a table of numbers (the initial state)"),
    # main: "... lacks or garbles Event.__init__() missing 6 required positional arguments ..."
    (lambda d: d.update(events=[{"time": 1.0}]), "events[0].kind: missing"),
    (lambda d: d["events"][0].update(kind="bounce"), 'events[0].kind = "bounce": must be one of stop_hit, lock, unlock'),
    (lambda d: d["events"][0]["state_after"].pop("psi"), "events[0].state_after = {...}: must be a table of the eight"),
    # main: one line, but "'int' object is not iterable"
    (lambda d: d.update(solver=7), "solver = 7: must be a table (the solver settings)"),
    # main: "... lacks or garbles must be real number, not str"
    (lambda d: d["solver"].update(rtol="x"), "solver.rtol = 'x': must be a number, not a string"),
])
def test_a_wrong_or_missing_field_of_the_events_file_is_one_line_naming_it(result, tmp_path, change, message):
    """Main read several of these silently and gave a traceback or no file name for others (each noted)."""
    side = result.write(tmp_path / "x.csv")
    _edit_side_file(side, change)
    line = _read_error(tmp_path / "x.csv")
    assert line.startswith(f"{side}: ") and message in line, line


def test_an_events_file_that_is_no_object_is_one_line(result, tmp_path):
    """Main: ``AttributeError: 'list' object has no attribute 'get'`` (a traceback)."""
    side = result.write(tmp_path / "x.parquet")
    side.write_text("[1, 2]")
    assert _read_error(tmp_path / "x.parquet") == f"{side}: not a siro result document (a JSON object), but an array"


def test_a_csv_whose_last_row_is_partial_is_cut_short(result, tmp_path):
    """Main: one line, but numpy's "the number of columns changed from 10 to 5 at row 94; use `usecols` ..."."""
    path = tmp_path / "x.csv"
    result.write(path)
    text = path.read_text()
    path.write_text(text[:len(text) // 2])
    assert "x.csv: cut short: the last row (line " in _read_error(path)


def test_a_csv_cut_in_its_last_number_is_cut_short(result, tmp_path):
    """Main: read silently, the last value a few digits short."""
    path = tmp_path / "x.csv"
    result.write(path)
    path.write_text(path.read_text()[:-3])
    assert _read_error(path) == f"{path}: cut short: the last row (line 202) has no end of line"


def test_a_csv_with_fewer_rows_than_recorded_is_cut_short(result, tmp_path):
    """Main: read silently (49 of 201 rows)."""
    path = tmp_path / "x.csv"
    result.write(path)
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:50]))
    assert _read_error(path) == f"{path}: cut short: 49 of 201 rows"


def test_a_csv_of_an_older_side_file_is_checked_against_the_run(result, tmp_path):
    """A side file of format 0 records no rows: ``duration * sample_rate + 1`` is the count. Main: read silently."""
    path = tmp_path / "x.csv"
    side = result.write(path)
    _edit_side_file(side, lambda d: [d.pop(k) for k in ("rows", "format_version", "written_by")])
    assert read_result(path).time.shape == (201,)  # a whole format-0 file still reads
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:-1]))
    assert _read_error(path) == f"{path}: cut short: 200 of 201 rows"


def test_a_csv_with_only_its_header_is_cut_short(result, tmp_path):
    """Main: ``IndexError: index 9 is out of bounds for axis 1 with size 1`` (a traceback)."""
    path = tmp_path / "x.csv"
    result.write(path)
    path.write_text(path.read_text().splitlines()[0] + "\n")
    assert _read_error(path) == f"{path}: cut short: 0 of 201 rows"


def test_every_file_records_its_format_and_its_writer(result, tmp_path):
    """Main recorded neither: a file of another version could not be told from a damaged one."""
    side = result.write(tmp_path / "x.csv")
    document = json.loads(side.read_text())
    assert document["format_version"] == FORMAT_VERSION and document["written_by"].startswith("siro ")
    assert document["rows"] == 201
    xr = pytest.importorskip("xarray")
    result.to_netcdf(tmp_path / "x.nc")
    with xr.open_dataset(tmp_path / "x.nc") as dataset:
        assert dataset.attrs["format_version"] == FORMAT_VERSION
        assert dataset.attrs["written_by"] == document["written_by"]


def test_a_side_file_of_a_later_format_names_both_versions(result, tmp_path):
    """Main: read it as if it were its own layout (no version was recorded)."""
    side = result.write(tmp_path / "x.csv")
    _edit_side_file(side, lambda d: d.update(format_version=FORMAT_VERSION + 1, written_by="siro 9.0"))
    line = _read_error(tmp_path / "x.csv")
    assert line.startswith(f"{side}: written by siro 9.0 in result format {FORMAT_VERSION + 1}; this siro (siro ")
    assert line.endswith(f"reads formats up to {FORMAT_VERSION}: upgrade siro to read it")


def test_a_netcdf_of_a_later_format_names_both_versions(result, tmp_path):
    """Main: read it as if it were its own layout, or failed on whatever had moved."""
    pytest.importorskip("xarray")
    dataset = result.to_dataset()
    dataset.attrs.update(format_version=FORMAT_VERSION + 1, written_by="siro 9.0")
    dataset.to_netcdf(tmp_path / "x.nc")
    assert f"x.nc: written by siro 9.0 in result format {FORMAT_VERSION + 1};" in _read_error(tmp_path / "x.nc")


def test_a_netcdf_that_is_not_a_siro_result_is_one_line(tmp_path):
    """Main: one line, "cannot be read (the attributes ... are missing: not a siro result)"; kept, naming the file."""
    xr = pytest.importorskip("xarray")
    xr.Dataset({"a": ("x", np.arange(3.0))}).to_netcdf(tmp_path / "other.nc")
    assert _read_error(tmp_path / "other.nc") == (
        f"{tmp_path / 'other.nc'}: not a siro simulation result (no attribute metadata_json or events_json)")
    (tmp_path / "text.nc").write_text("hello")
    assert _read_error(tmp_path / "text.nc").startswith(f"{tmp_path / 'text.nc'}: not a netCDF file (")


def test_a_netcdf_without_a_column_is_one_line(result, tmp_path):
    """Main: "cannot be read (\"No variable named 'energy'. Variables on the dataset include ...\")"."""
    pytest.importorskip("xarray")
    result.to_dataset().drop_vars("energy").to_netcdf(tmp_path / "x.nc")
    assert _read_error(tmp_path / "x.nc") == f"{tmp_path / 'x.nc'}: not a siro simulation result (no variable 'energy' along t)"


def test_a_damaged_parquet_table_is_one_line(result, tmp_path):
    """Main: one line through pyarrow's message; kept, naming the file first."""
    pytest.importorskip("pyarrow")
    path = tmp_path / "x.parquet"
    result.write(path)
    path.write_bytes(path.read_bytes()[:100])
    assert _read_error(path).startswith(f"{path}: not a Parquet table, or damaged (")


# ----------------------------------------------------------------------------
# Robot files: a base, and derived defaults that follow their inputs
# ----------------------------------------------------------------------------


def test_a_derived_arm_inertia_follows_the_arm_through_replace():
    """Main: ``replace(**{"arms.length": 2.0})`` kept the 1.5 m arm's inertia, 1.875 kg m^2."""
    longer = default_robot().replace(**{"arms.length": 2.0})
    assert longer.arms.inertia == 10.0 * 2.0**2 / 12.0
    heavier = longer.replace(**{"arms.mass": 12.0})
    assert heavier.arms.inertia == 12.0 * 2.0**2 / 12.0


def test_a_derived_cm_depth_follows_the_hinge_depth_through_replace():
    """Main: ``replace(**{"platform.hinge_depth": 0.4})`` kept cm_depth at the old 0.6 m."""
    assert default_robot().replace(**{"platform.hinge_depth": 0.4}).platform.cm_depth == 0.4


def test_a_value_set_explicitly_does_not_follow():
    """An inertia the description gives is the user's: it stays when the length changes.

    Main passed this too (it kept every value); a guard that following never overrides the user.
    """
    robot = default_robot().replace(**{"arms.inertia": 2.5})
    assert robot.replace(**{"arms.length": 2.0}).arms.inertia == 2.5
    assert robot.replace(**{"arms.length": 2.0, "arms.inertia": None}).arms.inertia == 10.0 * 2.0**2 / 12.0


def test_derived_3d_keys_follow_the_planar_ones(tmp_path):
    """A file with a 3-D section: the 3-D arms it leaves out are derived again from the planar ones.

    Main: ``replace(**{"arms.mass": 12.0})`` kept the 3-D arm at a third of the old 10 kg.
    """
    path = tmp_path / "robot.toml"
    path.write_text('base = "default"\n[tool]\nmass = 5.0\n')
    robot = load_robot(path)
    assert robot.body3d is not None and robot.body3d.tool.mass == 5.0
    heavier = robot.replace(**{"arms.mass": 12.0})
    assert heavier.body3d.arms.mass == pytest.approx(12.0 / 3.0) and heavier.body3d.tool.mass == 5.0


def test_round_trips_stay_equal_and_a_complete_file_reads_back(tmp_path):
    """``to_dict`` and ``to_toml`` (what ``siro params --toml`` prints) stay complete and read back equal."""
    from siro.description import robot_from_dict

    robot = default_robot().replace(**{"arms.length": 2.0})
    assert robot_from_dict(robot.to_dict()) == robot
    path = tmp_path / "complete.toml"
    path.write_text(robot.to_toml())
    back = load_robot(path)
    # every key is written, so none is derived again when the written file is edited
    assert back == robot and not back.omitted & {"arms.inertia", "platform.cm_depth"}
    assert pickle.loads(pickle.dumps(robot)).omitted == robot.omitted >= {"arms.inertia", "platform.cm_depth"}


def test_a_file_based_on_the_default_lists_only_what_differs(tmp_path):
    """Main: ``robot.toml: base = "default": unknown key (expected gravity, [cable], ...)``."""
    path = tmp_path / "robot.toml"
    path.write_text('base = "default"\n[arms]\nlength = 2.0\n')
    robot = load_robot(path)
    assert robot == default_robot().replace(**{"arms.length": 2.0})
    assert robot.arms.inertia == 10.0 * 2.0**2 / 12.0  # derived again, not the default's 1.875


def test_a_base_file_is_relative_to_the_file_that_names_it(tmp_path, monkeypatch):
    """Bases chain; each derived default follows what any file of the chain changes. Main: "unknown key"."""
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "long.toml").write_text('base = "default"\n[arms]\nlength = 2.0\n')
    (tmp_path / "robots" / "short_cable.toml").write_text(
        'base = "long.toml"\n[cable]\nlength = 3.0\n[platform]\nhinge_depth = 0.4\n')
    monkeypatch.chdir(tmp_path)  # the base is found beside the file, not in the working directory
    robot = load_robot("robots/short_cable.toml")
    expected = default_robot().replace(**{"arms.length": 2.0, "cable.length": 3.0, "platform.hinge_depth": 0.4})
    assert robot == expected
    assert (robot.arms.inertia, robot.platform.cm_depth) == (10.0 * 2.0**2 / 12.0, 0.4)


@pytest.mark.parametrize(("files", "message"), [
    ({"a.toml": 'base = "a.toml"\n'}, 'a.toml: base = "a.toml": a cycle of bases (a.toml -> a.toml)'),
    ({"a.toml": 'base = "b.toml"\n', "b.toml": 'base = "a.toml"\n'},
     'a.toml: base = "b.toml": b.toml: base = "a.toml": a cycle of bases (a.toml -> b.toml -> a.toml)'),
    ({"a.toml": 'base = "gone.toml"\n'},
     'a.toml: base = "gone.toml": gone.toml: cannot read robot description: No such file or directory'),
    ({"a.toml": "base = 3\n"},
     'a.toml: base = 3: must be "default" or the path of a robot file (TOML), relative to this file'),
    ({"a.toml": 'base = "b.toml"\n', "b.toml": 'base = "default"\n[arms]\nmass = -1.0\n'},
     'a.toml: base = "b.toml": b.toml: arms.mass = -1.0: must be a positive finite number'),
    ({"a.toml": 'base = "default"\n[arms]\nrelease_angle = 120.0\n'},
     "a.toml: arms.release_angle = 120.0 deg: angles must satisfy fold_angle <= release_angle < stop_angle"),
])
def test_a_bad_base_is_one_line(tmp_path, monkeypatch, files, message):
    """Every way a base can fail names the file, the ``base`` key and, behind it, the base's own line."""
    monkeypatch.chdir(tmp_path)
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    with pytest.raises(DescriptionError) as caught:
        load_robot("a.toml")
    assert _one_line(caught.value).startswith(message)
