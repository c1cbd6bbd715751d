"""``siro paper``: the quick study's report and one-line errors."""

from __future__ import annotations

import re

import pytest

from siro.description.silo import default_silo


def test_paper_quick_writes_a_self_contained_report(run, tmp_path):
    out = tmp_path / "report"
    result = run("paper", "--out", str(out), "--quick", "--workers", "1")
    assert result.exit_code == 0, result.output
    page = (out / "report.html").read_text()
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert page.count("data:image/png;base64,") == 11 and "data:image/gif;base64," in page
    markdown = (out / "report.md").read_text()
    for title in ("answer first", "silo wall", "Figures 4-7", "claims", "Errata", "Sensitivity", "Chaos", "Modes",
                  "Damping", "avoid"):
        assert title in markdown
    assert len(list((out / "figures").glob("*.png"))) == 11
    assert len(list((out / "data").glob("*.nc"))) == 11
    assert (out / "silo.toml").read_text() == default_silo().to_toml()
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


def test_paper_bad_option_writes_nothing(run, tmp_path):
    result = run("paper", "--out", str(tmp_path / "report"), "--tilt-limit", "0")
    assert result.exit_code == 2 and "tilt_limit = 0.0" in result.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given, expected", [(None, "every core"), ("3", 3)])
def test_workers_reach_the_study(run, tmp_path, monkeypatch, given, expected):
    from siro.studies.paper import study
    from siro.sweeps.backends import default_workers

    def stop(robot, settings, *, silo=None, progress=None):
        seen.append(settings.workers)
        raise KeyboardInterrupt  # enough to see the settings; the command ends as on Ctrl-C

    seen: list[int] = []
    monkeypatch.setattr(study, "run_study", stop)
    result = run("paper", "--out", tmp_path / "report", *([] if given is None else ["--workers", given]))
    assert result.exit_code == 130, result.output
    assert seen == [default_workers() if expected == "every core" else expected]


def test_zero_workers_is_one_line(run, tmp_path, error_line):
    result = run("paper", "--out", tmp_path / "report", "--workers", "0")
    assert result.exit_code == 2 and error_line(result) == "error: workers = 0: must be a positive integer"
    assert list(tmp_path.iterdir()) == []


def test_the_silo_file_reaches_the_study(run, tmp_path, monkeypatch):
    from siro.description.silo import DEFAULT_SILO_PATH
    from siro.studies.paper import study

    def stop(robot, settings, *, silo=None, progress=None):
        seen.append(silo)
        raise KeyboardInterrupt

    seen: list = []
    monkeypatch.setattr(study, "run_study", stop)
    wide = tmp_path / "wide.toml"
    wide.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 6.0", 1))
    assert run("paper", "--out", tmp_path / "report", "--silo", wide).exit_code == 130
    assert run("paper", "--out", tmp_path / "report").exit_code == 130
    assert [silo.cylinder.diameter for silo in seen] == [6.0, 4.0]


def test_a_bad_silo_file_is_one_line_and_writes_nothing(run, tmp_path, error_line):
    from siro.description.silo import DEFAULT_SILO_PATH

    bad = tmp_path / "bad.toml"
    bad.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = -6.0", 1))
    result = run("paper", "--out", tmp_path / "report", "--silo", bad)
    assert result.exit_code == 2
    assert error_line(result).startswith(f"error: {bad}: cylinder.diameter = -6")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
