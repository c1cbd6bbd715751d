"""Sweeps in a silo: the wall metrics of a SPEC's runs, the silo in the digest, free space.

The default robot, open and at rest on the axis, reaches 1.80 m to either side (its
tips are 0.20 m from the wall of the built-in 4 m silo), so a 3.8 m silo leaves it
0.10 m: the runs from theta0 = 0 never touch the wall, those from 6 deg hit it
within the first 2 s.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import xarray as xr

from siro.analysis.metrics import METRIC_UNITS, swing_metrics
from siro.description.silo import load_silo
from siro.simulation import simulate
from siro.simulation.batch import METRIC_NAMES
from siro.simulation.metric_layout import WALL_METRIC_NAMES
from siro.sweeps.runner import run_sweep
from siro.sweeps.spec import load_spec
from siro.sweeps.store import ResumeError

NARROW = 3.8  # m, the silo's diameter
WALL_UNITS = {"min_wall_clearance": "m", "first_wall_contact": "s", "peak_wall_impact_speed": "m/s",
              "peak_wall_force": "N", "wall_contacts": "1"}


def _opened(path):
    with xr.open_dataset(path, engine="netcdf4") as dataset:
        return dataset.load()


def _sweep(folder, text, name="r.nc"):
    (folder / "s.toml").write_text(text)
    spec = load_spec(folder / "s.toml")
    run_sweep(spec, folder / name)
    return spec, _opened(folder / name)


@pytest.fixture(scope="module")
def narrow(tmp_path_factory, sweep_spec_text, silo_text):
    """Six runs of 2 s in the narrow silo (theta0 0, 3, 6 deg; psi0 -4, 4 deg): the SPEC and its result."""
    folder = tmp_path_factory.mktemp("narrow")
    (folder / "narrow.toml").write_text(silo_text(**{"cylinder.diameter": NARROW}))
    return _sweep(folder, sweep_spec_text(duration=2.0, silo="narrow.toml"))


@pytest.fixture(scope="module")
def free(tmp_path_factory, sweep_spec_text):
    """The same six runs with ``wall = false``."""
    return _sweep(tmp_path_factory.mktemp("free"), sweep_spec_text(duration=2.0, wall=False))


def _simulate(spec, point, **wall):
    return simulate(spec.robot, theta0=float(point.theta0), psi0=float(point.psi0), duration=2.0,
                    sample_rate=100.0, solver=spec.template.solver, **wall)


def test_a_large_swing_meets_the_narrow_wall_and_none_from_rest(narrow):
    _, data = narrow
    assert set(WALL_METRIC_NAMES) <= set(data.data_vars)
    for name, unit in WALL_UNITS.items():
        assert data[name].attrs["units"] == unit == METRIC_UNITS[name]
    assert data.error.values.tolist() == [[""] * 2] * 3
    assert f"diameter = {NARROW}" in data.attrs["silo_toml"]
    rest, large = data.isel(theta0=0), data.isel(theta0=-1)
    assert np.all(np.isfinite(large.first_wall_contact)) and np.all(large.first_wall_contact < 2.0)
    assert np.all(large.wall_contacts > 0) and np.all(large.peak_wall_impact_speed > 0.05)
    # a rigid wall stops the point on it: the gap closes to zero, it never goes negative
    assert np.all(np.abs(large.min_wall_clearance) < 1e-9)
    assert np.all(np.isnan(rest.first_wall_contact)) and np.all(rest.wall_contacts == 0)
    assert np.all(rest.peak_wall_impact_speed == 0.0) and np.all(rest.peak_wall_force == 0.0)
    # 0.10 m at rest, give or take the little that the tilt of 4 deg and the opening swing the tips
    assert np.all(np.abs(rest.min_wall_clearance - 0.10) < 0.01)


def test_a_run_in_the_silo_is_the_run_of_simulate_in_that_silo(narrow):
    spec, data = narrow
    silo = load_silo(pathlib.Path(spec.source).parent / "narrow.toml")
    assert silo == spec.template.silo and silo.cylinder.diameter == NARROW
    for position, touches in ((0, False), (-1, True)):
        point = data.isel(theta0=position, psi0=1)
        result = _simulate(spec, point, silo=silo)
        assert any(event.kind == "wall_hit" for event in result.events) == touches
        for name, value in swing_metrics(result).as_dict().items():
            assert np.array_equal(point[name].item(), value, equal_nan=True), (position, name)
        assert int(point.rhs_evaluations) == result.statistics["rhs_evaluations"]


def test_free_space_has_no_wall_and_is_the_free_run_of_simulate(free, narrow):
    spec, data = free
    assert spec.template.silo is None and data.attrs["silo_toml"] == ""
    assert np.all(np.isnan(data.min_wall_clearance)) and np.all(np.isnan(data.first_wall_contact))
    assert np.all(data.wall_contacts == 0) and np.all(data.peak_wall_force == 0.0)
    point = data.isel(theta0=-1, psi0=0)
    expected = swing_metrics(_simulate(spec, point, wall=False)).as_dict()
    for name, value in expected.items():
        assert np.array_equal(point[name].item(), value, equal_nan=True), name
    # where the robot never touches the narrow wall, the wall does not change its swing:
    # near the wall the engine bounds its steps (the gaps are sampled), so the two runs
    # take other steps and agree to the tolerance, not to the bit
    walled = narrow[1]
    for name in (name for name in METRIC_NAMES if name != "min_wall_clearance"):
        np.testing.assert_allclose(walled[name].isel(theta0=0), data[name].isel(theta0=0), rtol=1e-8, atol=1e-10,
                                   equal_nan=True, err_msg=name)
    # where it does, the wall takes energy and the swing is another
    assert np.all(walled.energy_lost.isel(theta0=-1) > data.energy_lost.isel(theta0=-1))
    assert not np.allclose(walled.peak_theta_after_opening.isel(theta0=-1),
                           data.peak_theta_after_opening.isel(theta0=-1), rtol=1e-3)


def test_the_wall_metrics_can_be_selected(tmp_path, sweep_spec_text, silo_text):
    (tmp_path / "narrow.toml").write_text(silo_text(**{"cylinder.diameter": NARROW}))
    text = sweep_spec_text(duration=2.0, theta0_points=1, psi0=(4.0,), silo="narrow.toml",
                           extra='[metrics]\nnames = ["first_wall_contact", "wall_contacts"]\n')
    spec, data = _sweep(tmp_path, text.replace("grid = [0.0, 6.0, 1]", "grid = [6.0, 6.0, 1]"))
    assert spec.metrics == ("first_wall_contact", "wall_contacts")
    assert set(data.data_vars) == {"first_wall_contact", "wall_contacts", "completed", "error"}
    assert data.wall_contacts.item() > 0 and 0.0 < data.first_wall_contact.item() < 2.0


def test_resume_refuses_a_result_of_the_silo_before_an_edit(tmp_path, sweep_spec_text, silo_text):
    (tmp_path / "narrow.toml").write_text(silo_text(**{"cylinder.diameter": NARROW}))
    spec, _ = _sweep(tmp_path, sweep_spec_text(duration=0.5, theta0_points=1, psi0=(0.0,), silo="narrow.toml"))
    (tmp_path / "narrow.toml").write_text(silo_text(**{"cylinder.diameter": NARROW, "wall.restitution": 0.5}))
    edited = load_spec(tmp_path / "s.toml")
    assert edited.digest != spec.digest
    with pytest.raises(ResumeError, match="another SPEC"):
        run_sweep(edited, tmp_path / "r.nc", resume=True)


def test_the_lyapunov_runs_of_a_sweep_meet_its_wall(tmp_path, sweep_spec_text, silo_text):
    from siro.analysis.swing_lyapunov import swing_lyapunov

    (tmp_path / "narrow.toml").write_text(silo_text(**{"cylinder.diameter": NARROW}))
    text = sweep_spec_text(duration=2.0, theta0_points=1, psi0=(0.0,), silo="narrow.toml",
                           extra='[metrics]\nnames = ["lyapunov"]\n[metrics.lyapunov]\nduration = 2.0\n')
    spec, data = _sweep(tmp_path, text.replace("grid = [0.0, 6.0, 1]", "grid = [6.0, 6.0, 1]"))
    options = {"theta0": math.radians(6.0), "duration": 2.0, "interval": 0.5, "solver": spec.template.solver}
    walled = swing_lyapunov(spec.robot, silo=spec.template.silo, **options)
    assert data.lyapunov_exponent.item() == walled.exponent and data.lyapunov_spread.item() == walled.spread
    # the tips hit the wall in these 2 s (the test above): free space is another estimate
    assert walled.exponent != swing_lyapunov(spec.robot, wall=False, **options).exponent
