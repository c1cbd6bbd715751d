"""``siro control``: the quick report with every promised file, controllers that re-run, one-line errors."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import xarray as xr

from siro._files import MARKER
from siro.simulation import read_result


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    from tests.cli.conftest import invoke

    out = tmp_path_factory.mktemp("control") / "report"
    result = invoke("control", "--out", out, "--quick", "--workers", "1")
    assert result.exit_code == 0, result.output
    return out, result.output


def test_the_quick_command_writes_every_promised_file(report):
    out, output = report
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    figures = {"comparison", "swing", "actuators", "insensitivity"}
    assert files == {"report.html", "report.md", "robot.toml", MARKER, "animation.gif", "data/metrics.nc",
                     "data/robustness.nc",
                     "controllers/driven-opening.toml", "controllers/combined.toml",
                     *(f"figures/{name}.png" for name in figures), *(f"data/{name}.nc" for name in figures)}
    page = (out / "report.html").read_text()
    assert not re.search(r'(src|href)="(?!data:)', page)  # self-contained
    assert page.count("data:image/png;base64,") == len(figures) and page.count("data:image/gif;base64,") == 1
    markdown = (out / "report.md").read_text()
    for title in ("The answer", "The strategies compared", "The actuators against their limits", "Robustness",
                  "Input shapers", "Not evaluated", "winch pumping"):
        assert title in markdown
    assert "best: combined" in output and "runs in" in output
    assert set(json.loads((out / MARKER).read_text())["files"]) == files - {MARKER}


def test_the_data_are_the_report_tables(report):
    out, _ = report
    metrics = xr.open_dataset(out / "data" / "metrics.nc")
    robustness = xr.open_dataset(out / "data" / "robustness.nc")
    assert list(metrics.strategy.values) == ["passive", "driven-opening", "combined"]
    assert metrics.peak_psi.attrs["units"] == "rad" and robustness.sizes["case"] == 3
    peak = float(metrics.peak_psi.sel(strategy="combined").item())
    assert f"| combined | yes | {np.degrees(peak):.2f} (yes)" in (out / "report.md").read_text()


def test_a_controller_file_reruns_to_the_same_peak_tilt(report, run, tmp_path):
    out, _ = report
    metrics = xr.open_dataset(out / "data" / "metrics.nc")
    rerun = tmp_path / "rerun.nc"
    result = run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "12", "--sample-rate", "100",
                 "--controller", out / "controllers" / "combined.toml", "--out", rerun)
    assert result.exit_code == 0, result.output
    peak = float(np.abs(read_result(rerun)["psi"]).max())
    assert peak == pytest.approx(float(metrics.peak_psi.sel(strategy="combined").item()), rel=1e-9)


@pytest.mark.parametrize("args, message", [
    (["--strategy", "hover"], "error: strategy = 'hover': must be one of passive, "),
    (["--theta0", "95"], "error: theta0 = 95.0: must lie in [0, 90) deg"),
    (["--theta0", "nan"], "error: theta0 = nan: must lie in [0, 90) deg"),
    (["--theta0", "40"], "error: theta0 = 40 deg: "),
    (["--workers", "0"], "error: workers = 0: must be a positive integer"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(run, tmp_path, error_line, args, message):
    result = run("control", "--out", tmp_path / "report", *args)
    assert result.exit_code == 2 and error_line(result).startswith(message), result.output
    assert list(tmp_path.iterdir()) == []


def test_a_users_file_in_the_folder_is_refused_unless_the_folder_is_siros(run, tmp_path, error_line):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    result = run("control", "--out", out, "--quick")
    assert result.exit_code == 2 and "a folder siro did not write" in error_line(result)
    assert (out / "notes.txt").read_text() == "mine"


def test_ctrl_c_exits_130_and_leaves_nothing_half_written(run, tmp_path, monkeypatch):
    from siro.studies.control import figures

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt  # Ctrl-C while the report is written, some figures already there

    monkeypatch.setattr(figures, "insensitivity_figure", interrupted)
    result = run("control", "--out", tmp_path / "report", "--quick", "--workers", "1")
    assert result.exit_code == 130 and result.output.splitlines()[-1] == "error: interrupted"  # after the bars
    assert list(tmp_path.iterdir()) == []


def test_an_unknown_strategy_is_told_every_strategy(run, tmp_path):
    from siro.control.strategies import STRATEGIES

    result = run("control", "--strategy", "hover", "--out", tmp_path / "report")
    assert result.exit_code == 2 and result.output.strip() == (
        f"error: strategy = 'hover': must be one of {', '.join(STRATEGIES)} or all")
