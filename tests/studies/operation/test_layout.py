"""The robot's [operation] section and the layout operation reads from both robot descriptions."""

from __future__ import annotations

import math
import tomllib

import pytest

from siro.description import DescriptionError, default_robot, robot_from_dict
from siro.description.body3d import default_body3d
from siro.studies.operation.layout import layout_of


def test_operation_defaults_are_resolved_and_documented() -> None:
    op = default_robot().operation
    assert (op.stroke, op.max_push_force, op.screw_speed, op.grip_clearance) == (0.4, 3000.0, 0.01, 0.02)
    assert (op.suspension_speed, op.crawling_speed, op.load_transfer_time, op.payload) == (0.1, 0.1, 2.0, 20.0)
    assert (op.jet_reach, op.jet_standoff, op.tool_period, op.tool_turns) == (1.5, 0.8, 12.0, 2.0)
    assert op.jet_spread == pytest.approx(math.radians(80.0), rel=1e-15)
    # a file without the section gets the same robot
    data = default_robot().to_dict()
    assert "operation" not in data
    assert robot_from_dict(data) == default_robot()


def test_a_changed_operation_key_is_written_and_read_back() -> None:
    robot = default_robot().replace(**{"operation.payload": 35.0, "operation.jet_spread": 60.0})
    data = robot.to_dict()
    assert data["operation"]["payload"] == 35.0 and data["operation"]["jet_spread"] == 60.0
    assert robot_from_dict(tomllib.loads(robot.to_toml())) == robot


@pytest.mark.parametrize(("dotted", "value", "message"), [
    ("stroke", -1.0, "<dict>: operation.stroke = -1.0: must be a positive finite number"),
    ("payload", -5.0, "<dict>: operation.payload = -5.0: must be a finite number >= 0"),
    ("jet_spread", 180.0, "<dict>: operation.jet_spread = 180.0 deg: must be a finite angle in (0, 180) deg"),
    ("max_push_force", "3 kN", '<dict>: operation.max_push_force = "3 kN": must be a number, not a string'),
    ("push", 1.0, "<dict>: operation.push = 1.0: unknown key (expected one of stroke, max_push_force"),
])
def test_bad_operation_values_get_one_line(dotted: str, value: object, message: str) -> None:
    data = default_robot().to_dict()
    data["operation"] = {dotted: value}
    with pytest.raises(DescriptionError) as info:
        robot_from_dict(data)
    assert str(info.value).startswith(message)


def test_layout_keeps_the_whole_mass_and_spaces_the_arms_evenly() -> None:
    robot = default_robot()
    layout = layout_of(robot, default_body3d(robot))
    body = robot.platform.mass + 2 * robot.arms.mass
    assert layout.mass == pytest.approx(body + robot.operation.payload, rel=1e-12)
    assert layout.weight == pytest.approx(layout.mass * robot.gravity, rel=1e-15)
    assert layout.arm_count == 3
    spacing = [b - a for a, b in zip(layout.arm_azimuths(), layout.arm_azimuths()[1:])]
    assert spacing == pytest.approx([math.radians(120.0)] * 2, rel=1e-15)
    # the tool hangs below the bottom platform's hinges, under its pads
    assert layout.tool_below_hinge == pytest.approx(0.6, rel=1e-12)
