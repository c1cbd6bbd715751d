"""The whole plan: verdicts, the timed job, failed checks instead of crashes."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from siro.description import default_robot
from siro.description.body3d import default_body3d
from siro.description.silo import default_silo, silo_from_dict
from siro.studies.operation.layout import layout_of
from siro.studies.operation.plan import PlanSettings, make_plan
from siro.studies.operation.schedule import pass_stops, passes_needed, working_range


def plan_for(robot=None, silo=None, **settings):
    robot = default_robot() if robot is None else robot
    return make_plan(default_silo() if silo is None else silo, robot, default_body3d(robot), PlanSettings(**settings))


@pytest.fixture(scope="module")
def plan():
    return plan_for()


def verdicts(plan) -> dict[str, bool]:
    return {check.name: check.passed for check in plan.checks}


def check_named(plan, start: str):
    return next(check for check in plan.checks if check.name.startswith(start))


def test_default_plan_passes_all_but_coverage(plan) -> None:
    failed = [name for name, passed in verdicts(plan).items() if not passed]
    assert failed == ["covered share of the wall (target 90%)"]
    coverage = check_named(plan, "covered share")
    assert coverage.margin == pytest.approx(plan.coverage.fraction - 0.9, rel=1e-12)
    assert "near the roof" in coverage.advice


def test_default_plan_numbers(plan) -> None:
    assert plan.holding.push_force == pytest.approx(120 * 9.81 / 3 / abs(math.cos(math.radians(100))), rel=1e-12)
    # 6 full steps of 66 s and one of 0.8 m: 2 (4 + 4 + 8) s
    assert plan.travel_time == {"down": pytest.approx(428.0, rel=1e-12), "up": pytest.approx(428.0, rel=1e-12)}
    assert plan.timeline.violations == ()
    assert len(plan.coverage.stops) == 2 and 0.7 < plan.coverage.fraction < 0.8


def test_the_job_is_contiguous_and_its_time_adds_up(plan) -> None:
    starts, durations = plan.timeline.start, np.array([p.duration for p in plan.timeline.phases])
    assert np.allclose(starts[1:], starts[:-1] + durations[:-1], rtol=0, atol=1e-9)
    assert plan.cleaning_time == pytest.approx(plan.first_grip_time + durations.sum(), rel=1e-12)
    cleaning = sum(p.duration for p in plan.timeline.phases if p.action == "clean")
    stops = sum(len(s) for s in plan.coverage.stops)
    assert cleaning == pytest.approx(stops * 2 * 12.0, rel=1e-12)
    # the job ends back at the highest stop
    assert plan.timeline.height[-1, 0] == pytest.approx(plan.reach.highest, abs=1e-9)


def test_plan_file_is_strict_json_with_the_timed_phases(plan) -> None:
    data = json.loads(json.dumps(plan.to_dict(), allow_nan=False))
    phases = data["phases"]
    assert len(phases) == len(plan.timeline.phases)
    assert phases[0]["start"] == pytest.approx(plan.first_grip_time)
    assert {p["segment"] for p in phases} == {s.name for s in plan.segments}
    assert all(set(check) >= {"name", "passed", "margin", "advice"} for check in data["checks"])


def test_a_robot_too_wide_for_the_hole_is_a_failed_check_with_its_margin() -> None:
    wide = plan_for(default_robot().replace(**{"platform.hinge_offset": 0.42}))
    check = check_named(wide, "folded robot passes")
    assert not check.passed
    assert check.margin == pytest.approx(0.4 - wide.hole.folded_radius, rel=1e-12) and check.margin < 0
    assert "too big" in check.advice
    assert len(wide.checks) == 10  # every other check still computed


def test_low_friction_fails_holding_and_the_gait_says_where() -> None:
    data = default_silo().to_dict()
    data["cylinder"]["wall_friction"] = 0.15
    slippery = plan_for(silo=silo_from_dict(data))
    hold = check_named(slippery, "one platform holds")
    assert not hold.passed and hold.margin < 0 and "friction >= 0.26" in hold.advice
    gait = check_named(slippery, "gait invariants")
    assert not gait.passed and "holding" in gait.advice
    assert {v.invariant for v in slippery.timeline.violations} >= {"holding"}


def test_a_silo_too_narrow_for_the_arms_fails_without_a_crash() -> None:
    data = default_silo().to_dict()
    data["cylinder"]["diameter"] = 3.0
    data["hole"]["offset"] = 0.9
    narrow = plan_for(silo=silo_from_dict(data))
    failed = {name for name, passed in verdicts(narrow).items() if not passed}
    assert "arms reach the wall within the ball screw stroke" in failed
    assert "one platform holds the robot (friction 0.5, safety factor 2)" in failed
    assert "arms open clear of the wall (initial swing 0.5 deg)" in failed
    assert math.isinf(narrow.holding.push_force)
    # the arms open onto both walls 3 m apart: the plan says so (or that the engine stopped there) and writes
    json.dumps(narrow.to_dict(), allow_nan=False)
    assert narrow.unfolding.obstacles() and math.isnan(narrow.swing_limit.largest_clear)


def test_the_plan_opens_in_its_own_silo_and_says_why_not() -> None:
    # the pivot 0.1 m right of the axis of a 3.7 m silo: the calm opening's arm tip reaches the right wall
    data = default_silo().to_dict()
    data["cylinder"]["diameter"], data["lifting_arm"]["pivot_offset"] = 3.7, 0.1
    tight = plan_for(silo=silo_from_dict(data))
    check = check_named(tight, "arms open clear of the wall")
    assert not check.passed and check.margin == tight.unfolding.wall_clearance < 0.0
    assert "tip1 hits the right wall" in check.advice and "no initial swing opens clear" in check.advice
    assert math.isnan(tight.swing_limit.largest_clear)
    assert tight.unfolding.pivot[0] == 0.1


def test_the_default_plan_opens_clear_with_the_engines_clearance(plan) -> None:
    check = check_named(plan, "arms open clear of the wall")
    opened = plan.unfolding
    assert check.passed and opened.wall_contacts == 0 and opened.first_contact is None
    assert check.margin == min(opened.top_wall_clearance, opened.bottom_wall_clearance)
    # the largest clear swing is one the plan's own swing does not exceed here
    assert plan.settings.theta0 <= plan.swing_limit.largest_clear + 1e-15


@pytest.mark.parametrize(("changes", "message"), [
    ({"safety_factor": 0.5}, "safety_factor = 0.5: must be a finite number >= 1"),
    ({"theta0": math.radians(95.0)}, "theta0 = 95 deg: must lie in [0, 90) deg"),
    ({"coverage_target": 1.5}, "coverage_target = 1.5: must lie in (0, 1]"),
    ({"safety_factor": math.nan}, "safety_factor = nan"),
])
def test_bad_settings_name_the_value_and_the_rule(changes, message) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        PlanSettings(**changes)


def test_working_range_and_stops_by_hand() -> None:
    robot, silo = default_robot(), default_silo()
    layout = layout_of(robot, default_body3d(robot))
    reach = working_range(robot, layout, silo, math.radians(100.0))
    # top face at the pivot, 0.5 m under the roof; hinges 0.6 m below it
    assert reach.highest == pytest.approx(20.0 - 0.5 - 0.6, abs=1e-12)
    # the bottom nozzle, 0.6 m under its hinges, at the bottom of the cylinder; the top a step higher
    assert reach.lowest == pytest.approx(0.6 + 2.5, abs=1e-12)
    assert reach.unfolding == pytest.approx(20.0 - 0.5 - 5.0 - 0.6, abs=1e-12)
    assert passes_needed(1.34, 2.5) == 2 and passes_needed(2.5, 2.5) == 1 and passes_needed(0.0, 2.5) == 1
    first, fill = pass_stops(reach, 2.5, 2)
    assert first == pytest.approx([18.9, 16.4, 13.9, 11.4, 8.9, 6.4, 3.9, 3.1])
    assert fill == pytest.approx([5.15, 7.65, 10.15, 12.65, 15.15, 17.65])


def test_planning_loads_neither_mujoco_nor_matplotlib() -> None:
    code = ("import sys, siro\n"
            "from siro.description.body3d import default_body3d\n"
            "from siro.description.silo import default_silo\n"
            "from siro.studies.operation import make_plan\n"
            "robot = siro.default_robot()\n"
            "make_plan(default_silo(), robot, default_body3d(robot))\n"
            "loaded = [m for m in ('mujoco', 'matplotlib') if m in sys.modules]\n"
            "assert not loaded, loaded\n")
    subprocess.run([sys.executable, "-c", code], check=True)
