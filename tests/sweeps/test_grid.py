"""Sweeps: grid shape, worker independence, failures recorded, coordinates."""

from __future__ import annotations

import math

import numpy as np

from siro.sweeps.grid import RunSpec, sweep
from siro.description import default_robot

DEG = math.pi / 180


def test_results_do_not_depend_on_the_number_of_workers():
    axes = {"theta0": np.array([0.0, 1.0, 2.5]) * DEG, "cable.length": [3.0, 5.0]}
    spec = RunSpec(duration=3.0)
    one = sweep(default_robot(), axes, spec=spec, workers=1)
    two = sweep(default_robot(), axes, spec=spec, workers=2)
    assert one.peak_psi_after_opening.shape == (3, 2)
    for name in one.data_vars:
        assert np.array_equal(one[name].values, two[name].values), name


def test_a_failing_point_is_recorded_and_the_sweep_goes_on():
    data = sweep(default_robot(), {"arms.release_angle": [2.0, 150.0]}, spec=RunSpec(duration=2.0))
    errors = data.error.values
    assert errors[0] == "" and "release_angle" in errors[1]
    assert np.isfinite(data.opening_time.values[0]) and np.isnan(data.opening_time.values[1])


def test_a_sweep_point_is_the_same_as_a_direct_run():
    from siro.analysis.metrics import swing_metrics
    from siro.simulation import simulate

    data = sweep(default_robot(), {"psi0": [2.0 * DEG]}, spec=RunSpec(duration=3.0, arms="symmetric"))
    direct = swing_metrics(simulate(default_robot(), psi0=2.0 * DEG, arms="symmetric", duration=3.0,
                                    sample_rate=200.0))
    assert data.peak_psi_after_opening.values[0] == direct.peak_psi_after_opening
    assert data.peak_psi_after_opening.attrs["units"] == "rad"
