"""The crawling gait: invariants on the default robot, and violations detected when they break."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from siro.description import default_robot
from siro.description.body3d import default_body3d
from siro.description.silo import default_silo
from siro.studies.operation.gait import INVARIANTS, Phase, gait_of
from siro.studies.operation.holding import required_push_force
from siro.studies.operation.layout import layout_of


@pytest.fixture(scope="module")
def gait():
    robot = default_robot()
    return gait_of(layout_of(robot, default_body3d(robot)), default_silo(), 2.0)


def invariants_broken(timeline) -> set[str]:
    return {v.invariant for v in timeline.violations}


def test_a_step_down_and_up_keeps_every_invariant(gait) -> None:
    for distance in (-gait.step, gait.step):
        timeline = gait.simulate(gait.cycle(distance) * 3, 12.0)
        assert timeline.violations == ()
        moved = timeline.height[-1] - timeline.height[0]
        assert moved == pytest.approx([3 * distance] * 2, abs=1e-12)


def test_positions_k_k1_k2_are_one_then_two_steps_apart(gait) -> None:
    timeline = gait.simulate(gait.cycle(-gait.step), 12.0)
    positions = timeline.positions()
    assert len(positions) == 3  # K, K+1 (bottom moved), K+2 (top moved)
    apart = [timeline.height[i, 0] - timeline.height[i, 1] for i in positions]
    assert apart == pytest.approx([gait.step, 2 * gait.step, gait.step], abs=1e-12)


def test_the_top_grip_holds_the_whole_robot_while_the_bottom_moves(gait) -> None:
    timeline = gait.simulate(gait.cycle(-gait.step), 12.0)
    bottom_moving = np.array([p.action == "move" and p.platform == "bottom" for p in timeline.phases])
    rows = bottom_moving[timeline.phase_index]
    assert timeline.grip_load[rows, 0] == pytest.approx(gait.weight, rel=1e-12)
    assert timeline.tension[rows, 1] == pytest.approx(gait.bottom_weight, rel=1e-12)
    assert timeline.tension[rows, 0] == pytest.approx(0.0, abs=1e-12)
    top_moving = np.array([p.action == "move" and p.platform == "top" for p in timeline.phases])[timeline.phase_index]
    assert timeline.tension[top_moving, 0] == pytest.approx(gait.top_weight, rel=1e-12)
    assert timeline.grip_load[top_moving, 1] == pytest.approx(gait.bottom_weight, rel=1e-12)


def test_cycle_time_by_hand(gait) -> None:
    # per platform: two load transfers of 2 s, a retract and an extend of 20 mm at 10 mm/s, 2.5 m at 0.1 m/s
    per_platform = 2 * 2.0 + 2 * 0.02 / 0.01 + 2.5 / 0.1
    assert sum(p.duration for p in gait.cycle(-gait.step)) == pytest.approx(2 * per_platform, rel=1e-12)


def test_a_push_force_short_of_the_safety_factor_is_a_violation(gait) -> None:
    needed = required_push_force(gait.weight, gait.friction, gait.contact_angle, gait.safety, gait.arm_count)
    weak = dataclasses.replace(gait, push_force=0.9 * needed)
    timeline = weak.simulate(weak.cycle(-weak.step), 12.0)
    assert "holding" in invariants_broken(timeline)
    # the reported shortfall is what the weaker screws give: 90 % of the robot's weight
    worst = min(timeline.capacity.max(axis=1))
    assert worst == pytest.approx(0.9 * gait.weight, rel=1e-9)
    # lower friction breaks it too, at the required force of the design friction
    slippery = dataclasses.replace(gait, push_force=needed, friction=0.5 * gait.friction)
    assert "holding" in invariants_broken(slippery.simulate(slippery.cycle(gait.step), 12.0))


def test_releasing_the_grip_before_the_cable_takes_the_load_is_caught(gait) -> None:
    load, retract, *rest = gait.platform_move("bottom", -1.0)
    timeline = gait.simulate([retract, load, *rest], 12.0)
    assert invariants_broken(timeline) == {"carried"}
    assert timeline.violations[0].phase == 0


@pytest.mark.parametrize(("change", "phases", "broken"), [
    ({"stroke": 0.1}, lambda g: g.cycle(-g.step), "stroke"),
    ({}, lambda g: g.platform_move("top", -2 * g.step), "step"),  # too long, and through the bottom one
    ({}, lambda g: g.platform_move("top", -0.5 * g.step), "step"),  # closer than the step
    ({}, lambda g: [Phase("move", "bottom", 10.0, -1.0)], "released"),
])
def test_each_invariant_is_checked(gait, change, phases, broken) -> None:
    varied = dataclasses.replace(gait, **change)
    assert broken in invariants_broken(varied.simulate(phases(varied), 12.0))


def test_every_invariant_is_documented() -> None:
    assert set(INVARIANTS) == {"holding", "carried", "tension", "stroke", "step", "released"}


def test_travel_splits_long_moves_into_steps(gait) -> None:
    phases = gait.travel([18.9, 3.1], clean=False)
    moves = [p.distance for p in phases if p.action == "move"]
    assert moves == pytest.approx([-2.5] * 12 + [-0.8] * 2, abs=1e-9)
    assert gait.simulate(phases, 18.9).violations == ()
