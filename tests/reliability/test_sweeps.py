"""``siro sweep`` around its runs: nothing lost, nothing hung, one line for what it refuses (issue 10).

Each test replays a case that broke a promise on main at 9f2c0ad; its docstring says
what main did. The runs are short (1.5 s, a few of them), so each test takes seconds.
"""

from __future__ import annotations

import os
import pathlib
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator

import numpy as np
import psutil
import pytest
import xarray as xr
from child_processes import gone, siro_child
from typer.testing import CliRunner

from siro.cli.app import app
from siro.sweeps.grid import ChunkResult
from siro.sweeps.runner import run_sweep
from siro.sweeps.spec import spec_from_text
from siro.sweeps.store import SweepStore


@pytest.fixture(scope="module")
def spec_text(sweep_spec_text):
    """Six runs of 1.5 s: theta0 on 3 points, psi0 on 2."""
    return sweep_spec_text(duration=1.5)


def sweep(*arguments: object):
    return CliRunner().invoke(app, ["sweep", *map(str, arguments)])


def one_line(result) -> str:
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in result.output, result.output
    return lines[0]


def opened(path: pathlib.Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="zarr" if path.suffix == ".zarr" else "netcdf4") as data:
        return data.load()


# --------------------------------------------------------------------------- the output


def test_a_live_lock_refuses_a_second_sweep(spec_text, tmp_path):
    """Main: two sweeps to one --out both "succeeded", 550 of 600 trajectories NaN."""
    (tmp_path / "s.toml").write_text(spec_text)
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (tmp_path / "r.nc.lock").write_text(f"{holder.pid}\n")
        result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc")
        assert result.exit_code == 2
        assert one_line(result) == f"error: another sweep is writing {tmp_path / 'r.nc'} (pid {holder.pid})"
        assert not (tmp_path / "r.nc").exists()
    finally:
        holder.kill()
        holder.wait()


def test_a_stale_lock_of_a_dead_sweep_is_taken_over(spec_text, tmp_path):
    """Main had no lock; a lock left by a killed sweep must not block the next one forever."""
    (tmp_path / "s.toml").write_text(spec_text)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / "r.nc.lock").write_text(f"{dead.pid}\n")
    result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--workers", "1")
    assert result.exit_code == 0, result.output
    assert not (tmp_path / "r.nc.lock").exists()


def test_parts_of_another_spec_are_not_mixed_in(spec_text, tmp_path):
    """Main: a fresh sweep over a stale RESULT.nc.parts/ of another SPEC took its trajectories in."""
    with_trajectories = spec_text + "[output]\ntrajectories = true\n"
    spec = spec_from_text(with_trajectories)
    other = spec_from_text(with_trajectories.replace("duration = 1.5", "duration = 1.0").replace(
        "sample_rate = 100.0", "sample_rate = 150.0"))  # the same number of samples, other numbers
    out = tmp_path / "r.nc"
    times = 151
    stale = np.full((spec.n_runs, times, 8), 7.0)
    SweepStore(out, other).write_part(ChunkResult(
        indices=np.arange(spec.n_runs), metrics=np.empty((spec.n_runs, 0)), impact_times=np.empty(0),
        psi_dot_jumps=np.empty(0), rhs_evaluations=np.empty(0), lyapunov=np.empty(0), errors=(),
        trajectories=stale))
    (tmp_path / "s.toml").write_text(with_trajectories)
    result = sweep(tmp_path / "s.toml", "--out", out, "--workers", "1")
    assert result.exit_code == 0, result.output
    assert "1 trajectory part(s) of another SPEC or damaged" in result.output
    trajectory = opened(out).trajectory.values
    assert not np.isnan(trajectory).any() and not (trajectory == 7.0).all(axis=(-2, -1)).any()
    assert not (tmp_path / "r.nc.parts").exists()


class _Interrupted:
    """A backend interrupted before any run finishes (Ctrl-C while the workers start)."""

    workers = 1

    def imap_unordered(self, function, items) -> Iterator:
        raise KeyboardInterrupt
        yield

    def describe(self) -> str:
        return "nowhere"


def test_an_interrupted_new_sweep_keeps_the_old_result(spec_text, tmp_path):
    """Main: a good complete result was replaced by a 0-run partial when a new sweep to it was interrupted."""
    out = tmp_path / "r.nc"
    old = spec_from_text(spec_text)
    run_sweep(old, out)
    new = spec_from_text(spec_text.replace("duration = 1.5", "duration = 1.0"))
    with pytest.raises(KeyboardInterrupt):
        run_sweep(new, out, backend=_Interrupted())
    kept = opened(out)
    assert kept.attrs["spec_digest"] == old.digest and kept.attrs["complete"] == 1


def test_resume_refuses_a_file_that_lacks_a_metric(spec_text, tmp_path):
    """Main: --resume took a file whose digest matched but lacked energy_lost: 6 NaNs, complete = 1."""
    (tmp_path / "s.toml").write_text(spec_text)
    out = tmp_path / "r.nc"
    assert sweep(tmp_path / "s.toml", "--out", out, "--workers", "1").exit_code == 0
    damaged = opened(out).drop_vars("energy_lost")
    damaged.attrs["complete"] = 0
    damaged.to_netcdf(out)
    result = sweep(tmp_path / "s.toml", "--out", out, "--resume")
    assert result.exit_code == 2
    assert "lacks the variable 'energy_lost' of this SPEC" in one_line(result)


def _notes_folder(path: pathlib.Path) -> None:
    path.mkdir()
    (path / "notes.txt").write_text("mine")


def _foreign_netcdf(path: pathlib.Path) -> None:
    xr.Dataset({"x": ("t", np.arange(3.0))}).to_netcdf(path)


@pytest.mark.parametrize("name, make, words", [
    ("x.zarr", _notes_folder, "exists and is not a siro sweep result"),
    ("x.nc", _foreign_netcdf, "exists and is not a siro sweep result"),
])
def test_an_output_siro_did_not_write_is_refused_unless_force(spec_text, tmp_path, name, make, words):
    """Main: siro sweep --out x.zarr wiped a non-Zarr folder (and replaced someone's netCDF)."""
    pytest.importorskip("zarr")
    (tmp_path / "s.toml").write_text(spec_text)
    out = tmp_path / name
    make(out)
    result = sweep(tmp_path / "s.toml", "--out", out)
    assert result.exit_code == 2 and words in one_line(result) and "--force" in one_line(result)
    assert (out / "notes.txt").read_text() == "mine" if out.is_dir() else opened(out).x.size == 3
    forced = sweep(tmp_path / "s.toml", "--out", out, "--force", "--workers", "1")
    assert forced.exit_code == 0, forced.output
    assert opened(out).attrs["title"] == "siro sweep"


@pytest.mark.parametrize("name, make, words", [
    ("x.nc", _notes_folder, "is a folder and a .nc result is a file"),
    ("x.zarr", lambda path: path.write_text("mine"), "is a file and a .zarr result is a folder"),
])
def test_never_a_folder_by_a_file_or_the_reverse(spec_text, tmp_path, name, make, words):
    """Main: a .nc folder failed after the runs with a traceback; a .zarr over a file replaced it by a folder."""
    pytest.importorskip("zarr")
    (tmp_path / "s.toml").write_text(spec_text)
    out = tmp_path / name
    make(out)
    result = sweep(tmp_path / "s.toml", "--out", out, "--force")
    assert result.exit_code == 2 and words in one_line(result)
    assert (out / "notes.txt").exists() if name == "x.nc" else out.read_text() == "mine"


# --------------------------------------------------------------------------- a run that fails


@pytest.mark.parametrize("key, values, reason", [
    ("cable.length", "[4.0, 1e-300]", "ValueError: mass matrix is not positive definite"),
    ("platform.mass", "[80.0, 1e300]", "SimulationError: integration stopped"),
])
def test_a_run_that_fails_does_not_fail_the_sweep(sweep_spec_text, tmp_path, key, values, reason):
    """Main: cable.length = 1e-300 raised out of the compiled engine, a traceback that aborted the sweep
    (and --resume hit it again forever). platform.mass = 1e300, the issue's case, already failed alone on
    9f2c0ad (step size below 1e-14 s); it is kept so that it stays so."""
    text = sweep_spec_text(duration=1.5, theta0_points=1, psi0=(4.0,), extra=f'[axes."{key}"]\nvalues = {values}\n')
    (tmp_path / "s.toml").write_text(text)
    out = tmp_path / "r.nc"
    result = sweep(tmp_path / "s.toml", "--out", out, "--workers", "1")
    assert result.exit_code == 0, result.output
    assert "2 runs, 1 failed (see the error variable)" in result.output
    errors = opened(out).error.values.ravel()
    assert errors[0] == "" and errors[1].startswith(reason)
    again = sweep(tmp_path / "s.toml", "--out", out, "--resume")
    assert again.exit_code == 0 and "(2 of them already in the file)" in again.output


# --------------------------------------------------------------------------- workers


def _slow_spec(tmp_path: pathlib.Path, sweep_spec_text) -> pathlib.Path:
    """Runs of 300 s (a second or two each), one per chunk: the workers are busy when the signals come."""
    path = tmp_path / "slow.toml"
    path.write_text(sweep_spec_text(duration=300.0, theta0_points=40, extra="[output]\nchunk_size = 1\n"))
    return path


def _start_busy_sweep(spec: pathlib.Path, out: pathlib.Path) -> tuple[subprocess.Popen, list[psutil.Process]]:
    process = siro_child("sweep", spec, "--out", out, "--workers", "2")
    deadline = time.monotonic() + 12
    children: list[psutil.Process] = []
    while time.monotonic() < deadline and process.poll() is None:
        children = psutil.Process(process.pid).children(recursive=True)
        if len(children) >= 2:
            break
        time.sleep(0.05)
    assert len(children) >= 2, "the workers did not start"
    time.sleep(0.5)  # the workers take their first runs
    return process, children


@pytest.mark.parametrize("signals, code", [
    ((signal.SIGINT, signal.SIGINT), 130),
    ((signal.SIGTERM,), 143),
])
def test_signals_reap_the_workers_promptly(sweep_spec_text, tmp_path, signals, code):
    """Main: two Ctrl-Cs 0.3 s apart with --workers 2 deadlocked the parent and left orphaned workers;
    SIGTERM killed the parent and left the workers running."""
    process, children = _start_busy_sweep(_slow_spec(tmp_path, sweep_spec_text), tmp_path / "r.nc")
    try:
        for number, signum in enumerate(signals):
            if number:
                time.sleep(0.3)
            process.send_signal(signum)
        sent = time.monotonic()
        _, stderr = process.communicate(timeout=2.0)
        assert time.monotonic() - sent < 2.0
        assert process.returncode == code, stderr
        assert "Traceback" not in stderr and len(stderr.strip().splitlines()) == 1, stderr
        deadline = time.monotonic() + 2.0
        while not all(gone(child) for child in children) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert all(gone(child) for child in children), [child.pid for child in children if not gone(child)]
    finally:
        for child in [process, *children]:
            try:
                os.kill(child.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        process.wait()


def test_workers_are_capped_at_the_runs_and_warned_above_the_cores(spec_text, tmp_path, monkeypatch):
    """Main: --workers 1000 started 1000 processes on 2 cores, without a word."""
    from siro.sweeps import backends

    monkeypatch.setattr(backends, "default_workers", lambda: 2)
    (tmp_path / "s.toml").write_text(spec_text)
    result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--workers", "1000")
    assert result.exit_code == 0, result.output
    assert "warning: --workers 1000 > 2 cores: using 6 processes on 2 cores slows the sweep" in result.output
    assert "6 runs over theta0 x psi0 (3, 2) on 6 local worker processes" in result.output


@pytest.fixture
def silent_port() -> Iterator[int]:
    """A TCP server on localhost that accepts and never says a word."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted: list[socket.socket] = []

    def accept() -> None:
        try:
            while True:
                accepted.append(server.accept()[0])
        except OSError:
            return

    threading.Thread(target=accept, daemon=True).start()
    yield server.getsockname()[1]
    server.close()
    for connection in accepted:
        connection.close()


def test_a_scheduler_port_where_something_else_listens_times_out(spec_text, tmp_path, silent_port):
    """Main: --scheduler to a port where something else listens hung silently."""
    pytest.importorskip("distributed")
    (tmp_path / "s.toml").write_text(spec_text)
    started = time.monotonic()
    result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--scheduler", f"tcp://127.0.0.1:{silent_port}")
    assert time.monotonic() - started < 12
    assert result.exit_code == 2 and "no Dask scheduler answered within 5 s" in one_line(result)
    assert not (tmp_path / "r.nc").exists()


@pytest.mark.parametrize("address", ["nonsense", "tcp://host:notaport"])
def test_a_bad_scheduler_address_is_one_line(spec_text, tmp_path, address):
    """Main: a bad --scheduler address printed a traceback."""
    pytest.importorskip("distributed")
    (tmp_path / "s.toml").write_text(spec_text)
    result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--scheduler", address)
    assert result.exit_code == 2
    assert one_line(result).startswith(f"error: scheduler = {address!r}: not a scheduler address")


# --------------------------------------------------------------------------- sizes up front


@pytest.mark.parametrize("axes, words", [
    ("[axes.theta0]\ngrid = [0.0, 6.0, 100000]\n[axes.psi0]\ngrid = [-4.0, 4.0, 100000]\n",
     "1e+10 runs: a sweep may have at most 10,000,000"),
    ("[axes.theta0]\ngrid = [0.0, 6.0, 10000000000]\n", "the number of points must be at most 10,000,000"),
    ("[axes.theta0]\nvalues = [1.0]\n[metrics]\nimpacts = 1000000000\n", "GiB of results in memory"),
])
def test_a_sweep_too_large_is_refused_before_any_allocation(tmp_path, axes, words):
    """Main: a grid of 1e10 runs started allocating its table (tens of GiB) and exhausted the memory."""
    (tmp_path / "s.toml").write_text(f"duration = 1.0\n{axes}")
    started = time.monotonic()
    result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert time.monotonic() - started < 5
    assert result.exit_code == 2 and words in one_line(result)


def test_a_spec_that_is_not_utf8_is_one_line(tmp_path):
    """Main: AttributeError: 'UnicodeDecodeError' object has no attribute 'strerror' (a traceback)."""
    (tmp_path / "s.toml").write_bytes(b"duration = 1.0\n# \xff\xfe\n")
    result = sweep(tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert result.exit_code == 2 and "is not UTF-8 text (byte 0xff at offset 17)" in one_line(result)
