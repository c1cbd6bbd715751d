"""Running a SPEC: same numbers as simulate(), whatever the workers, backend or interruptions."""

from __future__ import annotations

import math
import os
import time

import numpy as np
import pytest
import xarray as xr

from siro.analysis.metrics import swing_metrics
from siro.simulation import simulate
from siro.sweeps import grid
from siro.sweeps.backends import LocalProcesses, WorkerLost, map_parallel
from siro.sweeps.runner import run_sweep
from siro.sweeps.spec import spec_from_text
from siro.sweeps.store import ResumeError, SweepStore

#: After the shared opening: a random platform mass, three samples, some of them invalid, four runs a chunk.
MASS_SAMPLES = """[axes."platform.mass"]
normal = [80.0, 60.0]
[random]
samples = 3
seed = 3
[output]
chunk_size = 4
"""


def _opened(path):
    with xr.open_dataset(path, engine="zarr" if str(path).endswith(".zarr") else "netcdf4") as dataset:
        return dataset.load()


def assert_same_results(a: xr.Dataset, b: xr.Dataset) -> None:
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        equal_nan = a[name].dtype.kind == "f"
        assert np.array_equal(a[name].values, b[name].values, equal_nan=equal_nan), name
    for name in a.coords:
        assert np.array_equal(a[name].values, b[name].values), name


@pytest.fixture(scope="module")
def spec_text(sweep_spec_text):
    """18 runs of 2 s: theta0 on 3 points, psi0 on 2, three samples of the platform mass."""
    return sweep_spec_text(duration=2.0, extra=MASS_SAMPLES)


@pytest.fixture(scope="module")
def spec(spec_text):
    return spec_from_text(spec_text)


@pytest.fixture(scope="module")
def reference(spec, tmp_path_factory):
    path = tmp_path_factory.mktemp("reference") / "reference.nc"
    outcome = run_sweep(spec, path)
    assert outcome.done == outcome.total == 18
    return _opened(path)


def test_the_result_is_complete_and_a_run_is_the_run_of_simulate(spec, reference):
    assert reference.attrs["complete"] == 1 and reference.attrs["runs_done"] == 18
    assert reference.completed.values.all()
    assert reference.peak_psi_after_opening.dims == ("theta0", "psi0", "sample")
    assert reference.theta0.attrs["units"] == "rad"
    point = reference.isel(theta0=2, psi0=0, sample=2)
    mass = float(point["platform.mass"])
    result = simulate(spec.robot.replace(**{"platform.mass": mass}), theta0=float(point.theta0),
                      psi0=float(point.psi0), duration=2.0, sample_rate=100.0, solver=spec.template.solver)
    expected = swing_metrics(result).as_dict()
    for name in ("opening_time", "peak_psi_after_opening", "energy_lost", "largest_psi_dot_jump"):
        assert float(point[name]) == expected[name], name
    assert int(point.rhs_evaluations) == result.statistics["rhs_evaluations"]


def test_a_failing_run_is_recorded_and_the_sweep_goes_on(reference):
    masses = reference["platform.mass"].values
    assert (masses <= 0).any() and (masses > 0).any()  # the seed draws an invalid mass
    for sample, mass in enumerate(masses):
        errors = reference.error.isel(sample=sample).values
        opening = reference.opening_time.isel(sample=sample).values
        if mass <= 0:
            assert all("platform.mass" in e and "positive" in e for e in errors.ravel())
            assert np.isnan(opening).all()
        else:
            assert (errors == "").all() and np.isfinite(opening).all()
    assert reference.attrs["runs_failed"] == 6


def test_two_worker_processes_give_the_same_file(spec, reference, tmp_path):
    run_sweep(spec, tmp_path / "two.nc", backend=LocalProcesses(2))
    assert_same_results(reference, _opened(tmp_path / "two.nc"))


def test_zarr_holds_the_same_result(spec, reference, tmp_path):
    pytest.importorskip("zarr")
    run_sweep(spec, tmp_path / "r.zarr")
    assert_same_results(reference, _opened(tmp_path / "r.zarr"))


class Stop(KeyboardInterrupt):
    pass


def test_an_interrupted_sweep_leaves_a_partial_file_that_resume_completes(spec, reference, tmp_path):
    path = tmp_path / "r.nc"

    def interrupt_after_two_chunks(done, total):
        if done >= 8:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(spec, path, progress=interrupt_after_two_chunks)
    partial = _opened(path)
    assert partial.attrs["complete"] == 0 and partial.attrs["runs_done"] == 8
    assert int(partial.completed.sum()) == 8
    assert np.isnan(partial.opening_time.values[~partial.completed.values]).all()
    seen = []
    outcome = run_sweep(spec, path, resume=True, progress=lambda done, total: seen.append(done))
    assert seen[0] == 8 and outcome.resumed == 8 and outcome.done == 18
    assert_same_results(reference, _opened(path))
    # resuming a complete result runs nothing
    again = run_sweep(spec, path, resume=True)
    assert again.resumed == 18


def _dies_on_the_second_chunk(base, outputs, chunk):
    if chunk[0][0] == 4:
        time.sleep(1.0)  # the other worker finishes the other chunks meanwhile
        os._exit(1)
    return _real_run_chunk(base, outputs, chunk)


_real_run_chunk = grid.run_chunk


def test_a_killed_worker_leaves_a_partial_file_that_resume_completes(spec, reference, tmp_path, monkeypatch):
    from siro.sweeps import runner

    path = tmp_path / "r.nc"
    # the local pool forks, so its workers run the patched chunk function
    monkeypatch.setattr(runner, "run_chunk", _dies_on_the_second_chunk)
    with pytest.raises(WorkerLost):
        run_sweep(spec, path, backend=LocalProcesses(2))
    partial = _opened(path)
    assert partial.attrs["complete"] == 0 and partial.attrs["runs_done"] == 14
    assert not partial.completed.values.ravel()[4:8].any()
    monkeypatch.setattr(runner, "run_chunk", _real_run_chunk)
    run_sweep(spec, path, resume=True)
    assert_same_results(reference, _opened(path))


def test_resume_refuses_a_file_of_another_spec(spec, spec_text, tmp_path):
    path = tmp_path / "r.nc"
    other = spec_from_text(spec_text.replace("seed = 3", "seed = 4"))
    run_sweep(other, path)
    with pytest.raises(ResumeError, match="another SPEC"):
        run_sweep(spec, path, resume=True)


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_trajectories_are_stored_one_run_per_chunk(spec, spec_text, tmp_path, suffix):
    if suffix == ".zarr":
        pytest.importorskip("zarr")
    small = spec_from_text(spec_text.replace("[output]", "[output]\ntrajectories = true"))
    path = tmp_path / f"r{suffix}"

    def interrupt(done, total):
        if done >= 8:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(small, path, progress=interrupt)
    assert SweepStore(path, small).parts.is_dir()
    run_sweep(small, path, resume=True)
    assert not SweepStore(path, small).parts.exists()
    data = _opened(path)
    assert data.trajectory.dims == ("theta0", "psi0", "sample", "time", "state")
    assert data.trajectory.shape == (3, 2, 3, 201, 8)
    chunks = data.trajectory.encoding.get("chunksizes") or data.trajectory.encoding.get("chunks")
    assert tuple(chunks) == (1, 1, 1, 201, 8)
    point = data.isel(theta0=1, psi0=1, sample=2)
    mass = float(point["platform.mass"])
    result = simulate(small.robot.replace(**{"platform.mass": mass}), theta0=float(point.theta0),
                      psi0=float(point.psi0), duration=2.0, sample_rate=100.0, solver=small.template.solver)
    assert np.array_equal(point.trajectory.values, result.states)
    failed = data.isel(sample=int(np.argmin(data["platform.mass"].values)))
    assert np.isnan(failed.trajectory.values).all()


def test_dask_local_cluster_gives_the_same_file(spec, reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    from siro.sweeps.backends import DaskScheduler

    with (distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=":0") as cluster,
          DaskScheduler(cluster.scheduler_address) as backend):
        assert backend.workers == 2
        run_sweep(spec, tmp_path / "dask.nc", backend=backend)
    assert_same_results(reference, _opened(tmp_path / "dask.nc"))


def test_map_parallel_keeps_the_order():
    assert map_parallel(math.sqrt, [4.0, 9.0, 16.0, 25.0], workers=2) == [2.0, 3.0, 4.0, 5.0]


def test_a_chunk_of_invalid_runs_only(spec_text):
    from siro.sweeps.grid import RunOutputs, RunSpec, run_chunk

    specs = [RunSpec(changes=(("cable.length", -1.0),), duration=1.0, sample_rate=10.0)] * 2
    result = run_chunk(spec_from_text(spec_text).robot, RunOutputs(trajectories=True), (np.array([5, 6]), specs))
    assert all("cable.length" in error for error in result.errors)
    assert result.trajectories.shape == (2, 11, 8) and np.isnan(result.trajectories).all()
    assert np.isnan(result.metrics).all() and (result.rhs_evaluations == 0).all()


def test_the_lyapunov_metric_is_swing_lyapunov_of_the_run(spec_text, tmp_path):
    from siro.analysis.swing_lyapunov import swing_lyapunov

    spec = spec_from_text(spec_text.split("[axes.theta0]")[0] + '[axes.theta0]\nvalues = [2.5]\n'
                          '[metrics]\nnames = ["opening_time", "lyapunov"]\n'
                          '[metrics.lyapunov]\nduration = 2.0\ninterval = 0.5\n')
    run_sweep(spec, tmp_path / "r.nc")
    data = _opened(tmp_path / "r.nc")
    assert set(data.data_vars) == {"opening_time", "lyapunov_exponent", "lyapunov_spread", "completed", "error"}
    expected = swing_lyapunov(spec.robot, theta0=math.radians(2.5), duration=2.0, interval=0.5,
                              solver=spec.template.solver)
    assert float(data.lyapunov_exponent[0]) == expected.exponent
    assert float(data.lyapunov_spread[0]) == expected.spread
    assert data.lyapunov_exponent.attrs["units"] == "1/s"


def test_zarr_without_zarr_and_other_extensions_are_refused(spec, tmp_path, monkeypatch):
    import importlib.util

    with pytest.raises(ValueError, match=r"the extension must be one of \.nc, \.zarr"):
        SweepStore(tmp_path / "r.csv", spec)
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None if name == "zarr" else real(name))
    with pytest.raises(ValueError, match="Zarr output needs zarr: pip install zarr"):
        SweepStore(tmp_path / "r.zarr", spec)
