"""``siro sweep``: output, exit codes, one-line errors, Ctrl-C and --resume."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest
import xarray as xr
from typer.testing import CliRunner

from siro.cli.app import app as siro_app
from siro.cli.common import INTERRUPTED


@pytest.fixture(scope="module")
def app():
    return siro_app


@pytest.fixture(scope="module")
def spec_text(sweep_spec_text):
    """Six runs of 1.5 s: theta0 on 3 points, psi0 on 2."""
    return sweep_spec_text(duration=1.5)


def run(app, *arguments):
    return CliRunner().invoke(app, ["sweep", *map(str, arguments)])


def test_a_sweep_writes_its_result_and_says_so(app, spec_text, tmp_path):
    (tmp_path / "s.toml").write_text(spec_text)
    result = run(app, tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--workers", "2")
    assert result.exit_code == 0, result.output
    assert "6 runs over theta0 x psi0 (3, 2) on 2 local worker processes" in result.output
    assert f"wrote {tmp_path / 'r.nc'}: 6 runs in" in result.output
    with xr.open_dataset(tmp_path / "r.nc") as data:
        assert data.attrs["complete"] == 1 and data.completed.values.all()
    again = run(app, tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--resume")
    assert again.exit_code == 0 and "(6 of them already in the file)" in again.output


@pytest.mark.parametrize("edit, out, words", [
    (lambda spec: spec.replace("grid = [0.0, 6.0, 3]", "grid = [0.0, 6.0, -3]"), "r.nc",
     "axes.theta0.grid = [0.0, 6.0, -3]: the number of points must be an integer >= 1"),
    (lambda spec: spec + '[axes."cable.lenght"]\nvalues = [3.0]\n', "r.nc", 'axes."cable.lenght"'),
    (lambda spec: spec, "r.csv", "out = "),
])
def test_bad_input_is_one_line_exit_2_and_no_file(app, spec_text, tmp_path, edit, out, words):
    (tmp_path / "s.toml").write_text(edit(spec_text))
    result = run(app, tmp_path / "s.toml", "--out", tmp_path / out)
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0]
    assert list(tmp_path.iterdir()) == [tmp_path / "s.toml"]


@pytest.mark.parametrize("head, line", [
    ("silo = 5", "silo = 5: must be the path of a silo file (TOML)"),
    ('silo = "missing.toml"', 'silo = "missing.toml": {folder}/missing.toml: cannot read silo description'),
    ('silo = "broken.toml"', ('silo = "broken.toml": {folder}/broken.toml: cylinder.diameter = -3.8: '
                              "must be a positive finite number")),
    ('wall = "no"', 'wall = "no": must be true (the silo\'s wall) or false (free space)'),
    ('silo = "narrow.toml"\nwall = false', 'silo = "narrow.toml": wall = false runs in free space, without a silo'),
])
def test_a_bad_silo_or_wall_is_one_line_exit_2_and_no_file(app, spec_text, silo_text, tmp_path, head, line):
    narrow = silo_text(**{"cylinder.diameter": 3.8})
    (tmp_path / "narrow.toml").write_text(narrow)
    (tmp_path / "broken.toml").write_text(narrow.replace("diameter = 3.8", "diameter = -3.8"))
    (tmp_path / "s.toml").write_text(head + "\n" + spec_text)
    before = sorted(tmp_path.iterdir())
    result = run(app, tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {tmp_path / 's.toml'}: {line.format(folder=tmp_path)}")
    assert sorted(tmp_path.iterdir()) == before


def test_resume_refuses_another_spec(app, spec_text, tmp_path):
    (tmp_path / "a.toml").write_text(spec_text)
    (tmp_path / "b.toml").write_text(spec_text.replace("duration = 1.5", "duration = 1.0"))
    assert run(app, tmp_path / "a.toml", "--out", tmp_path / "r.nc").exit_code == 0
    result = run(app, tmp_path / "b.toml", "--out", tmp_path / "r.nc", "--resume")
    assert result.exit_code == 2 and "another SPEC" in result.output


def test_the_dask_backend_without_dask_is_one_line(app, spec_text, tmp_path, monkeypatch):
    from siro.sweeps import backends

    def missing():
        raise backends.MissingDependency("the Dask backend needs dask: pip install 'siro[dask]'")

    monkeypatch.setattr(backends, "_distributed", missing)
    (tmp_path / "s.toml").write_text(spec_text)
    result = run(app, tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--scheduler", "local")
    assert result.exit_code == 2
    assert result.output.strip() == "error: the Dask backend needs dask: pip install 'siro[dask]'"


CLI = ("from siro.cli.app import app\n"
       "app()\n")


def test_ctrl_c_leaves_a_partial_file_that_resume_completes(app, spec_text, tmp_path):
    long_spec = spec_text.replace("grid = [0.0, 6.0, 3]", "grid = [0.0, 6.0, 400]") + (
        "[output]\ncheckpoint_interval = 0.05\nchunk_size = 10\n")
    (tmp_path / "s.toml").write_text(long_spec)
    out = tmp_path / "r.nc"
    process = subprocess.Popen([sys.executable, "-c", CLI, "sweep", str(tmp_path / "s.toml"), "--out", str(out),
                                # one worker, the default when this test was written: on every core
                                # the 800 short runs may all be done before the signal lands
                                "--workers", "1"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not out.exists() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.01)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == INTERRUPTED, stderr
    assert "interrupted: the finished runs are in" in stderr and "--resume" in stderr
    with xr.open_dataset(out) as partial:
        done = int(partial.attrs["runs_done"])
        assert partial.attrs["complete"] == 0 and 0 < done < 800
        assert int(partial.completed.sum()) == done
    result = run(app, tmp_path / "s.toml", "--out", out, "--resume")
    assert result.exit_code == 0 and f"({done} of them already in the file)" in result.output
    with xr.open_dataset(out) as complete:
        assert complete.attrs["complete"] == 1 and complete.completed.values.all()


def test_workers_default_to_every_core(app, spec_text, tmp_path):
    from siro.sweeps.backends import default_workers

    (tmp_path / "s.toml").write_text(spec_text)
    result = run(app, tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert result.exit_code == 0, result.output
    where = "this process" if default_workers() == 1 else f"{default_workers()} local worker processes"
    assert f"6 runs over theta0 x psi0 (3, 2) on {where}" in result.output


def test_zero_workers_is_one_line(app, spec_text, tmp_path):
    (tmp_path / "s.toml").write_text(spec_text)
    result = run(app, tmp_path / "s.toml", "--out", tmp_path / "r.nc", "--workers", "0")
    assert result.exit_code == 2
    assert result.output.strip() == "error: workers = 0: must be a positive integer"
