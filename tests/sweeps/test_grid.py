"""The in-memory sweep: grid shape, worker independence, failures recorded, parity with simulate()."""

from __future__ import annotations

import math

import numpy as np

from siro.analysis.metrics import METRIC_UNITS, swing_metrics
from siro.description import default_robot
from siro.simulation import simulate
from siro.simulation.batch import METRIC_NAMES
from siro.sweeps.grid import RunSpec, default_chunk_size, in_chunks
from siro.sweeps.in_memory import sweep

DEG = math.pi / 180


def test_results_do_not_depend_on_the_number_of_workers():
    axes = {"theta0": np.array([0.0, 1.0, 2.5]) * DEG, "cable.length": [3.0, 5.0]}
    spec = RunSpec(duration=3.0)
    one = sweep(default_robot(), axes, spec=spec, workers=1)
    two = sweep(default_robot(), axes, spec=spec, workers=2)
    assert one.peak_psi_after_opening.shape == (3, 2)
    for name in one.data_vars:  # NaN where a metric does not exist (no wall contact in 3 s) is NaN in both
        assert np.array_equal(one[name].values, two[name].values, equal_nan=one[name].dtype.kind == "f"), name


def test_a_failing_point_is_recorded_and_the_sweep_goes_on():
    data = sweep(default_robot(), {"arms.release_angle": [2.0, 150.0]}, spec=RunSpec(duration=2.0))
    errors = data.error.values
    assert errors[0] == "" and "release_angle" in errors[1]
    assert np.isfinite(data.opening_time.values[0]) and np.isnan(data.opening_time.values[1])


def test_a_sweep_point_is_the_same_as_a_direct_run():
    data = sweep(default_robot(), {"psi0": [2.0 * DEG]}, spec=RunSpec(duration=3.0, arms="symmetric"))
    direct = swing_metrics(simulate(default_robot(), psi0=2.0 * DEG, arms="symmetric", duration=3.0,
                                    sample_rate=200.0))
    assert data.peak_psi_after_opening.values[0] == direct.peak_psi_after_opening
    assert data.peak_psi_after_opening.attrs["units"] == "rad"


def test_every_point_equals_swing_metrics_of_simulate_exactly():
    """The batch engine behind sweep() against the per-point reference, bit for bit."""
    robot = default_robot()
    axes = {"theta0": np.array([0.0, 1.5, 4.0]) * DEG, "psi0": np.array([-3.0, 2.0]) * DEG,
            "cable.length": [3.0, 6.0]}
    spec = RunSpec(duration=3.0, arms="independent")
    data = sweep(robot, axes, spec=spec, workers=2)
    assert data.peak_psi_after_opening.dims == ("theta0", "psi0", "cable.length")
    assert set(data.data_vars) == {*METRIC_UNITS, "error"}
    for i, theta0 in enumerate(axes["theta0"]):
        for j, psi0 in enumerate(axes["psi0"]):
            for k, length in enumerate(axes["cable.length"]):
                run = simulate(robot.replace(**{"cable.length": length}), theta0=theta0, psi0=psi0,
                               arms="independent", duration=3.0, sample_rate=200.0)
                expected = swing_metrics(run).as_dict()
                point = data.isel(theta0=i, psi0=j, **{"cable.length": k})
                assert point.error.item() == ""
                for name, value in expected.items():
                    assert np.array_equal(point[name].item(), value, equal_nan=True), (name, i, j, k)
    for name, unit in METRIC_UNITS.items():
        assert data[name].attrs["units"] == unit
    assert data.theta0.attrs["units"] == "rad" and data["cable.length"].attrs["units"] == "robot file units"
    assert data.attrs["arms"] == "independent" and data.attrs["duration_s"] == 3.0


def test_a_sweep_reports_progress_in_points():
    calls = []
    sweep(default_robot(), {"theta0": np.linspace(0.0, 2.0, 5) * DEG}, spec=RunSpec(duration=0.5),
          progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (5, 5) and all(total == 5 for _, total in calls)


def test_chunks_cover_every_point_once():
    assert default_chunk_size(1681, 2) == 64 and default_chunk_size(13, 2) == 1
    pieces = in_chunks(np.arange(10), 4)
    assert [p.tolist() for p in pieces] == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9]]


def test_a_run_that_raises_fails_alone_and_the_others_are_not_run_again(monkeypatch):
    from siro.sweeps import grid

    theta0 = np.array([0.5, 1.0, 1.5, 2.0]) * DEG
    runs: list[int] = []
    real = grid.run_batch

    def raising(cases, **options):
        runs.append(len(cases))
        if any(case.y0[0] == theta0[2] for case in cases):  # as a mass matrix with NaN in it would
            raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
        return real(cases, **options)

    monkeypatch.setattr(grid, "run_batch", raising)
    specs = [RunSpec(duration=2.0, theta0=value) for value in theta0]
    chunk = grid.run_chunk(default_robot(), grid.RunOutputs(), (np.arange(4), specs))
    assert chunk.errors == ("", "", "LinAlgError: Array must not contain infs or NaNs.", "")
    # the whole chunk once, then each run alone, and the three good ones kept from there
    assert runs == [4, 1, 1, 1, 1]
    peak, clearance = (METRIC_NAMES.index(name) for name in ("peak_psi_after_opening", "min_wall_clearance"))
    assert np.isnan(chunk.metrics[2]).all()
    for i in (0, 1, 3):
        direct = swing_metrics(simulate(default_robot(), theta0=theta0[i], duration=2.0, sample_rate=200.0))
        assert chunk.metrics[i, peak] == direct.peak_psi_after_opening
        assert chunk.metrics[i, clearance] == direct.min_wall_clearance
