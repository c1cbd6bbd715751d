"""Deployment: the folded robot in the hole."""

from __future__ import annotations

import math

import pytest

from siro.description import default_robot
from siro.description.body3d import default_body3d
from siro.studies.operation.deployment import folded_circles, hole_fit
from siro.studies.operation.layout import layout_of


@pytest.fixture(scope="module")
def layout():
    robot = default_robot()
    return layout_of(robot, default_body3d(robot))


def test_folded_radius_by_hand(layout) -> None:
    # tip of a folded arm: 0.3 + 1.5 sin 2 deg from the axis; the pad's far end is 0.075 - 0.04 m across the
    # arm from it, and everything is 0.04 m thick
    tip = 0.3 + 1.5 * math.sin(math.radians(2.0))
    expected = math.hypot(tip, 0.075 - 0.04) + 0.04
    fit = hole_fit(layout, "circular", 0.8, 0.8)
    assert fit.folded_radius == pytest.approx(expected, rel=1e-12)
    assert fit.clearance == pytest.approx(0.4 - expected, rel=1e-10)


def test_a_square_hole_of_the_same_size_gives_more_room_at_the_best_turn(layout) -> None:
    circle = hole_fit(layout, "circular", 0.8, 0.8)
    square = hole_fit(layout, "rectangular", 0.8, 0.8)
    assert square.clearance > circle.clearance
    # at the best turn every circle of the outline is inside the square by at least the clearance
    circles = folded_circles(layout, square.turn)
    assert (0.4 - abs(circles[:, :2]).max(axis=1) - circles[:, 2]).min() == pytest.approx(square.clearance, abs=1e-12)
    # three arms at 120 deg: the best turn puts no arm along a side's normal (15 deg, up to the symmetry)
    assert math.degrees(square.turn) % 30.0 == pytest.approx(15.0, abs=0.2)


def test_a_robot_too_wide_for_the_hole_has_a_negative_clearance(layout) -> None:
    robot = default_robot().replace(**{"platform.hinge_offset": 0.42})
    wide = layout_of(robot, default_body3d(robot))
    fit = hole_fit(wide, "circular", 0.8, 0.8)
    assert fit.clearance == pytest.approx(0.4 - fit.folded_radius, rel=1e-12) and fit.clearance < 0.0
