"""``siro paper``: the quick study's report and one-line errors."""

from __future__ import annotations

import re

import pytest


def test_paper_quick_writes_a_self_contained_report(run, tmp_path):
    out = tmp_path / "report"
    result = run("paper", "--out", str(out), "--quick", "--workers", "1")
    assert result.exit_code == 0, result.output
    page = (out / "report.html").read_text()
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert page.count("data:image/png;base64,") == 10 and "data:image/gif;base64," in page
    markdown = (out / "report.md").read_text()
    for title in ("Figures 4-7", "claims", "Errata", "Sensitivity", "Modes", "Damping", "avoid"):
        assert title in markdown
    assert len(list((out / "figures").glob("*.png"))) == 10
    assert len(list((out / "data").glob("*.nc"))) == 10
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


def test_paper_bad_option_writes_nothing(run, tmp_path):
    result = run("paper", "--out", str(tmp_path / "report"), "--tilt-limit", "0")
    assert result.exit_code == 2 and "tilt_limit = 0.0" in result.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given, expected", [(None, "every core"), ("3", 3)])
def test_workers_reach_the_study(run, tmp_path, monkeypatch, given, expected):
    from siro.studies.paper import study
    from siro.sweeps.backends import default_workers

    def stop(robot, settings, *, progress=None):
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
