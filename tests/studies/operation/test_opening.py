"""The arms opening in the plan's silo: the engine's wall clearance and contacts, the geometry beyond them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.analysis.metrics import swing_metrics
from siro.description import default_robot
from siro.description.body3d import default_body3d
from siro.description.silo import default_silo, silo_from_dict
from siro.simulation import simulate
from siro.studies.operation.layout import layout_of
from siro.studies.operation.opening import swing_limit, unfolding

ROBOT = default_robot()
LAYOUT = layout_of(ROBOT, default_body3d(ROBOT))
#: hinge radius + arm length: the farthest an arm tip gets from the body axis, passing the horizontal
OPEN_REACH = 0.3 + 1.5


def silo_with(**changes: float):
    """The default silo with ``section.key`` values changed."""
    data = default_silo().to_dict()
    for name, value in changes.items():
        part, key = name.split("__")
        data[part][key] = value
    return silo_from_dict(data)


@pytest.mark.parametrize("theta0_deg", [1.0, 2.5])
def test_the_top_platform_clearance_is_the_engines_less_the_arm_thickness(theta0_deg) -> None:
    silo, theta0 = default_silo(), math.radians(theta0_deg)
    opened = unfolding(ROBOT, LAYOUT, silo, theta0)
    run = simulate(ROBOT, theta0=theta0, psi0=0.0, duration=10.0, sample_rate=200.0, silo=silo)
    metrics = swing_metrics(run)
    assert opened.top_wall_clearance == metrics.min_wall_clearance - LAYOUT.arm_thickness
    assert opened.wall_contacts == metrics.wall_contacts
    assert opened.peak_wall_impact_speed == metrics.peak_wall_impact_speed


def test_the_calm_opening_by_hand() -> None:
    # without a swing the widest point is a tip passing the horizontal, 1.8 m from the axis: 2 - 1.8 m from
    # the wall, less the 0.04 m arm thickness, for both platforms alike
    calm = unfolding(ROBOT, LAYOUT, default_silo(), 0.0)
    assert calm.top_wall_clearance == pytest.approx(2.0 - OPEN_REACH - 0.04, abs=2e-4)
    assert calm.bottom_wall_clearance == pytest.approx(2.0 - OPEN_REACH - 0.04, abs=2e-4)
    # the highest point is a folded arm's tip at the start: pivot - cable - hinge depth + L cos 2 deg
    top = 19.5 - ROBOT.cable.length - 0.6 + 1.5 * math.cos(math.radians(2.0))
    assert calm.roof_clearance == pytest.approx(20.0 - top - 0.04, abs=1e-9)
    assert calm.opens_clear and calm.wall_contacts == 0 and calm.first_contact is None


def test_a_contact_is_the_engines_first_wall_hit_on_the_wall() -> None:
    silo = default_silo()
    opened = unfolding(ROBOT, LAYOUT, silo, math.radians(2.5))
    contact = opened.first_contact
    # the engine's own test: tip1 first touches the right wall at 4.8936 s
    assert (contact.point, contact.wall) == ("tip1", "right_wall")
    assert contact.time == pytest.approx(4.8936, abs=1e-4)
    assert contact.position[0] == pytest.approx(silo.radius, abs=1e-9)  # on the wall line
    assert 0.0 < contact.normal_speed <= opened.peak_wall_impact_speed
    # a point on the wall leaves the arm's surface inside it by its thickness: not clear, and the reason says so
    assert opened.top_wall_clearance == pytest.approx(-LAYOUT.arm_thickness, abs=1e-9)
    assert not opened.opens_clear and "tip1 hits the right wall at 4.89 s" in opened.obstacles()[0]


def test_a_wide_silo_opens_clear_up_to_the_limit() -> None:
    limit = math.radians(5.0)
    swings = swing_limit(ROBOT, LAYOUT, silo_with(cylinder__diameter=6.0), limit=limit, samples=11)
    assert swings.first_not_clear is None and swings.first_contact is None
    assert swings.largest_clear == pytest.approx(limit, rel=1e-15)
    assert swings.beyond() == "" and swings.describe().startswith("every initial swing tried opens clear")
    # 1 m more radius than the default silo: the calm opening clears by 1 m more
    calm = swings.openings[0]
    assert calm.top_wall_clearance == pytest.approx(3.0 - OPEN_REACH - 0.04, abs=2e-4)


def test_a_silo_narrower_than_the_opened_robot_does_not_open_clear() -> None:
    # the pivot 0.1 m right of the axis of a 3.7 m silo: the right wall 1.75 m from it, less than the 1.8 m an
    # arm tip reaches passing the horizontal, the left one 1.95 m
    silo = silo_with(cylinder__diameter=3.7, lifting_arm__pivot_offset=0.1)
    swings = swing_limit(ROBOT, LAYOUT, silo, samples=3)
    assert math.isnan(swings.largest_clear) and swings.describe().startswith("no initial swing opens clear")
    calm = swings.openings[0]
    assert (calm.first_contact.point, calm.first_contact.wall) == ("tip1", "right_wall")
    assert calm.first_contact.position[0] == pytest.approx(1.85, abs=1e-9)
    # the bottom platform hangs level under the top one, as wide: at least as far into that wall, with the
    # thickness (farther once the top body has bounced off it and tilts)
    assert calm.bottom_closest == ("arm 1", "right_wall")
    assert calm.bottom_wall_clearance <= 1.75 - OPEN_REACH - 0.04 + 1e-4
    assert swings.beyond().startswith("at 0.00 deg the top platform's tip1 hits the right wall")


def test_arms_wedged_between_both_walls_are_a_reason_not_a_crash() -> None:
    # 3.5 m across: the open robot (3.6 m tip to tip passing the horizontal) meets both walls at once, where the
    # rigid wall contact may stop or fail; the opening then does not open clear, saying why
    calm = unfolding(ROBOT, LAYOUT, silo_with(cylinder__diameter=3.5), 0.0)
    assert not calm.opens_clear
    reasons = calm.obstacles()
    assert reasons and ("planar engine stopped" in reasons[0] or "hits the" in reasons[0])


def test_the_pivot_offset_moves_the_wall_and_changes_the_answer() -> None:
    centred, offset = default_silo(), silo_with(lifting_arm__pivot_offset=0.1)
    calm = [unfolding(ROBOT, LAYOUT, silo, 0.0) for silo in (centred, offset)]
    # the calm opening is symmetric: the pivot 0.1 m towards the right wall takes 0.1 m off the nearer side
    assert calm[1].top_wall_clearance == pytest.approx(calm[0].top_wall_clearance - 0.1, abs=1e-12)
    assert calm[1].bottom_wall_clearance == pytest.approx(calm[0].bottom_wall_clearance - 0.1, abs=1e-12)
    assert np.allclose(calm[1].tips[..., 0], calm[0].tips[..., 0] + 0.1, rtol=0, atol=1e-12)
    limits = [swing_limit(ROBOT, LAYOUT, silo, samples=11).largest_clear for silo in (centred, offset)]
    assert limits[1] < limits[0]


def test_the_largest_clear_swing_is_below_the_first_that_is_not() -> None:
    swings = swing_limit(ROBOT, LAYOUT, default_silo())
    first = swings.first_not_clear
    assert all(o.opens_clear for o in swings.openings if o.theta0 < first.theta0)
    assert swings.largest_clear == max(o.theta0 for o in swings.openings if o.theta0 < first.theta0)
    # the engine models the top platform only: beyond the largest clear swing the bottom platform touches first,
    # the engine's points later
    assert first.first_contact is None and first.bottom_wall_clearance < 0.0 <= first.top_wall_clearance
    assert swings.first_contact.theta0 > first.theta0
