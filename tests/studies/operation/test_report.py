"""The ``siro plan`` report folder: self-contained page, verdicts, figures, plan file, atomic swap."""

from __future__ import annotations

import dataclasses
import json

import pytest

from siro.description import default_robot
from siro.description.body3d import default_body3d
from siro.description.robot3d import load_robot3d
from siro.description.silo import default_silo, load_silo
from siro.studies.operation import report as operation_report
from siro.studies.operation.plan import make_plan
from siro.studies.operation.report import quantity, write_report

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def plan():
    robot = default_robot()
    return make_plan(default_silo(), robot, default_body3d(robot))


@pytest.fixture(scope="module")
def report(plan, tmp_path_factory):
    return write_report(plan, tmp_path_factory.mktemp("plan") / "out")


def test_the_folder_holds_the_page_the_figures_and_the_plan(report) -> None:
    folder = report.parent
    names = {path.name for path in (folder / "figures").iterdir()}
    assert names == {"deployment.png", "opening.png", "holding.png", "gait_cycles.png", "job.png", "coverage.png"}
    assert all((folder / "figures" / name).read_bytes()[:8] == PNG for name in names)
    # .siro-report marks the folder as siro's, so that the next run may replace it
    assert {path.name for path in folder.iterdir()} == {"figures", "report.html", "report.md", "plan.json",
                                                        "silo.toml", "robot.toml", ".siro-report"}
    assert json.loads((folder / ".siro-report").read_text())["written_by"] == "siro plan"


def test_the_page_is_self_contained_with_a_verdict_per_check(report, plan) -> None:
    page = report.read_text()
    assert page.count("data:image/png;base64,") == 6 and "src=\"figures/" not in page
    for check in plan.checks:
        assert check.name in page
    assert page.count('<td class="yes">yes</td>') == sum(c.passed for c in plan.checks)
    assert page.count('<td class="no">no</td>') == sum(not c.passed for c in plan.checks)
    markdown = (report.parent / "report.md").read_text()
    assert "![" in markdown and "figures/coverage.png" in markdown


def test_the_plan_file_and_the_descriptions_read_back(report, plan) -> None:
    data = json.loads((report.parent / "plan.json").read_text())
    assert len(data["phases"]) == len(plan.timeline.phases)
    assert data["cleaning_time"] == pytest.approx(plan.cleaning_time)
    assert load_silo(report.parent / "silo.toml") == plan.silo
    robot, body = load_robot3d(report.parent / "robot.toml")
    assert robot == dataclasses.replace(plan.robot, body3d=plan.body) and body == plan.body


def test_a_failed_report_leaves_the_old_folder(plan, tmp_path, monkeypatch) -> None:
    out = tmp_path / "out"
    write_report(plan, out)
    before = (out / "report.html").read_text()

    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(operation_report, "to_html", broken)
    with pytest.raises(RuntimeError):
        write_report(plan, out)
    assert (out / "report.html").read_text() == before
    assert [path.name for path in tmp_path.iterdir()] == ["out"]  # no staging folder left behind


def test_the_report_and_the_plan_file_state_the_opening(report, plan) -> None:
    opened, swings = plan.unfolding, plan.swing_limit
    deployment = json.loads((report.parent / "plan.json").read_text())["deployment"]
    assert deployment["opening"]["top_wall_clearance"] == pytest.approx(opened.top_wall_clearance, rel=1e-15)
    assert deployment["opening"]["bottom_wall_clearance"] == pytest.approx(opened.bottom_wall_clearance, rel=1e-15)
    assert deployment["swing_limit"]["largest_clear"] == pytest.approx(swings.largest_clear, rel=1e-15)
    assert len(deployment["swing_limit"]["openings"]) == len(swings.openings)
    contact = swings.first_contact.first_contact
    record = deployment["swing_limit"]["openings"][swings.openings.index(swings.first_contact)]["first_wall_contact"]
    assert (record["time"], record["point"], record["wall"]) == (contact.time, contact.point, contact.wall)
    markdown = (report.parent / "report.md").read_text()
    # the verdict, what lies beyond it, and a row per swing tried with the engine's first wall hit
    assert swings.describe()[1:] in markdown and swings.beyond() in markdown
    assert contact.describe() in markdown
    assert markdown.count("| clear |") == sum(o.opens_clear for o in swings.openings)
    assert f"{opened.top_wall_clearance * 1000:.0f} mm" in markdown


@pytest.mark.parametrize(("value", "unit", "text"), [
    (0.0059, "m", "6 mm"), (4.559, "m", "4.56 m"), (740.26, "N", "740 N"), (-0.1344, "", "-13.4%"),
    (float("inf"), "N", "impossible"), (0.0, "violations", "0 violations"),
])
def test_quantities_read_as_a_designer_reads_them(value, unit, text) -> None:
    assert quantity(value, unit) == text
