"""Result files: exact columns, round trips, self-contained netCDF, side files, atomic writes."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from siro.description import default_robot
from siro.simulation import COLUMNS, SolverSettings, read_result, simulate
from siro.simulation.result import InitialConditions


@pytest.fixture(scope="module")
def result():
    return simulate(default_robot(), theta0=math.radians(2.5), duration=2.0, sample_rate=100.0)


@pytest.mark.parametrize("suffix", [".csv", ".nc", ".parquet"])
def test_write_and_read_back(result, tmp_path, suffix):
    path = tmp_path / f"run{suffix}"
    events_path = result.write(path)
    # netCDF carries its events inside; CSV and Parquet get the side file
    assert events_path == (path if suffix == ".nc" else tmp_path / "run.events.json")
    back = read_result(path)
    rtol = 1e-11 if suffix == ".csv" else 0.0
    np.testing.assert_allclose(back.states, result.states, rtol=rtol, atol=1e-12 if rtol else 0.0)
    np.testing.assert_allclose(back.time, result.time, rtol=rtol)
    assert back.events == result.events
    assert back.robot == result.robot
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted({path.name, events_path.name})


def test_csv_has_exactly_the_documented_columns(result, tmp_path):
    path = tmp_path / "run.csv"
    result.write(path)
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 0], np.arange(201) / 100.0)


def test_csv_holds_the_bytes_of_numpy_savetxt(result, tmp_path):
    """The block writer formats as ``savetxt`` did, specials and blocks' seams included."""
    from siro.simulation import io

    table = result.table().copy()
    table[3, 1:5] = [math.nan, math.inf, -math.inf, -0.0]
    table[4, 1:3] = [1e-300, 123456789012345.0]
    for rows in (0, 1, io._CSV_BLOCK + 1):  # empty, one row, a seam between two blocks
        tall = np.resize(table, (rows, table.shape[1]))
        ours, numpys = tmp_path / "ours.csv", tmp_path / "numpy.csv"
        io._write_csv(tall, ours)
        np.savetxt(numpys, tall, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.12g")
        assert ours.read_bytes() == numpys.read_bytes()


def test_the_side_file_holds_the_summary_given(result, tmp_path):
    """A caller that has the summary already (``siro simulate``) passes it; the file holds the same."""
    from siro.simulation.io import write_result

    given = json.loads(write_result(result, tmp_path / "given.csv", summary=result.summary()).read_text())
    computed = json.loads(write_result(result, tmp_path / "computed.csv").read_text())
    assert given["summary"] == computed["summary"]


def test_events_file_describes_each_event(result, tmp_path):
    path = tmp_path / "run.csv"
    document = json.loads(result.write(path).read_text())
    kinds = {e["kind"] for e in document["events"]}
    assert kinds <= {"stop_hit", "lock", "unlock", "wall_hit", "wall_leave", "wall_stick", "wall_slip"}
    assert "stop_hit" in kinds
    first = document["events"][0]
    assert set(first) == {"time", "kind", "arm", "stop", "state_before", "state_after", "energy_lost", "point",
                          "normal_speed", "impulse", "peak_force"}
    assert first["point"] is None  # a stop's event
    assert document["robot"]["cable"]["length"] == 5.0
    assert document["silo"]["cylinder"]["diameter"] == 4.0  # the default silo it ran in


def test_unknown_extension_writes_nothing(result, tmp_path):
    with pytest.raises(ValueError, match="extension"):
        result.write(tmp_path / "run.xlsx")
    assert list(tmp_path.iterdir()) == []


def test_dataset_carries_units_and_the_robot(result):
    dataset = result.to_dataset()
    assert dataset["psi"].attrs["units"] == "rad"
    assert dataset["energy"].attrs["units"] == "J"
    assert "hinge_depth" in dataset.attrs["robot_toml"]


def test_a_netcdf_result_reads_back_whole_without_a_side_file(result, tmp_path):
    path = tmp_path / "run.nc"
    result.to_netcdf(path)
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]
    back = read_result(path)
    assert np.array_equal(back.time, result.time) and np.array_equal(back.states, result.states)
    assert np.array_equal(back.energy, result.energy)
    assert back.events == result.events and len(back.events) > 0
    assert back.robot == result.robot
    assert back.solver == result.solver and isinstance(back.solver, SolverSettings)
    assert back.initial == result.initial
    assert (back.arms, back.model, back.statistics) == (result.arms, result.model, result.statistics)
    assert (back.sample_rate, back.duration) == (result.sample_rate, result.duration)


def test_side_by_side_csv_and_netcdf_keep_their_own_events(tmp_path):
    robot = default_robot()
    short = simulate(robot, theta0=math.radians(2.5), duration=0.5, sample_rate=100.0)
    long = simulate(robot, theta0=math.radians(1.0), duration=2.0, sample_rate=100.0)
    assert short.events != long.events
    short.write(tmp_path / "x.csv")
    long.write(tmp_path / "x.nc")
    assert read_result(tmp_path / "x.csv").events == short.events
    assert read_result(tmp_path / "x.nc").events == long.events


def test_a_side_file_of_another_table_is_refused(result, tmp_path):
    result.write(tmp_path / "x.csv")
    result.write(tmp_path / "x.parquet")  # same stem: x.events.json now belongs to x.parquet
    assert read_result(tmp_path / "x.parquet").events == result.events
    with pytest.raises(ValueError, match="x.events.json belongs to x.parquet"):
        read_result(tmp_path / "x.csv")


def test_a_side_file_without_its_table_record_still_reads(result, tmp_path):
    """Side files written before they named their table."""
    path = tmp_path / "old.csv"
    side = result.write(path)
    document = json.loads(side.read_text())
    del document["table"]
    document["initial"] = {"theta": result.initial.theta, "psi": result.initial.psi, "theta_rate": 0.0,
                           "psi_rate": 0.0, "alpha": result.initial.alpha1}
    side.write_text(json.dumps(document))
    back = read_result(path)
    assert back.events == result.events and back.initial == result.initial


@pytest.fixture(scope="module")
def state0_result():
    robot = default_robot()
    fold, stop = robot.arms.fold_angle, robot.arms.stop_angle
    state0 = np.array([0.03, -0.01, fold + 0.3 * (stop - fold), fold + 0.6 * (stop - fold), 0.02, -0.04, 0.5, -0.2])
    return simulate(robot, state0=state0, duration=0.5, sample_rate=100.0), state0


def test_a_state0_run_keeps_its_full_initial_state(state0_result):
    result, state0 = state0_result
    assert np.array_equal(result.initial.state(), state0)
    assert result.initial.alpha2 != result.initial.alpha1 and result.initial.alpha1_rate == 0.5


@pytest.mark.parametrize("suffix", [".csv", ".nc", ".parquet"])
def test_initial_conditions_round_trip_through_every_format(state0_result, tmp_path, suffix):
    result, state0 = state0_result
    path = tmp_path / f"run{suffix}"
    result.write(path)
    back = read_result(path)
    assert back.initial == result.initial
    assert np.array_equal(back.initial.state(), state0)


def test_initial_conditions_from_one_arm_angle():
    initial = InitialConditions(theta=0.1, psi=0.2, theta_rate=0.3, psi_rate=0.4, alpha=0.5)
    assert dataclasses.asdict(initial) == {"theta": 0.1, "psi": 0.2, "alpha1": 0.5, "alpha2": 0.5,
                                           "theta_rate": 0.3, "psi_rate": 0.4, "alpha1_rate": 0.0,
                                           "alpha2_rate": 0.0}
    with pytest.raises(ValueError, match="alpha1"):
        InitialConditions(theta=0.1, psi=0.2)
