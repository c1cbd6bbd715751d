"""Holding on the wall: the push force against hand-computed free-body cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.description import default_robot
from siro.description.body3d import default_body3d
from siro.description.silo import default_silo
from siro.studies.operation.holding import (
    arm_extension,
    contact_angle,
    holding,
    holding_capacity,
    minimum_friction,
    required_push_force,
)
from siro.studies.operation.layout import layout_of

ALPHA = math.radians(100.0)


@pytest.fixture(scope="module")
def layout():
    robot = default_robot()
    return layout_of(robot, default_body3d(robot))


def test_arch_case_by_hand() -> None:
    # 1200 N on 3 pads: T = 400 N each. alpha = 100 deg: |tan| = 5.6713 > S/mu = 2/0.5 = 4, so the
    # pad's reaction lies along the arm (a strut): F = T / |cos 100 deg| = 400 / 0.173648 = 2303.508 N.
    force = required_push_force(1200.0, 0.5, ALPHA, 2.0, 3)
    assert force == pytest.approx(2303.508, abs=1e-3)
    # free body of the pad: the wall's reaction (-N, T) balances the arm's push F along u
    u = np.array([math.sin(ALPHA), math.cos(ALPHA)])
    reaction = -force * u
    normal, friction = -reaction[0], reaction[1]
    assert friction == pytest.approx(400.0, rel=1e-12)
    assert 0.5 * normal >= 2.0 * friction  # friction holds with the safety factor, with room to spare


def test_friction_case_by_hand() -> None:
    # mu = 0.2: S/mu = 10 > |tan| = 5.67, so friction decides: N = S T / mu = 4000 N and, along the arm,
    # F = N sin(alpha) + T |cos(alpha)| = 3939.23 + 69.46 = 4008.69 N.
    force = required_push_force(1200.0, 0.2, ALPHA, 2.0, 3)
    assert force == pytest.approx(4008.690, abs=1e-3)
    normal = (force - 400.0 * abs(math.cos(ALPHA))) / math.sin(ALPHA)
    assert 0.2 * normal == pytest.approx(2.0 * 400.0, rel=1e-12)  # exactly at the safety factor
    # the reaction leans less than the arm, so its moment presses the arm on its shoulder
    assert 400.0 * math.sin(ALPHA) + normal * math.cos(ALPHA) < 0.0


def test_arms_at_or_above_the_horizontal_cannot_hold() -> None:
    for angle in (math.radians(90.0), math.radians(60.0)):
        assert required_push_force(1000.0, 0.8, angle, 1.5, 3) == math.inf
        assert holding_capacity(3000.0, 0.8, angle, 1.5, 3) == 0.0
        assert minimum_friction(1000.0, 3000.0, angle, 1.5, 3) == math.inf


def test_capacity_inverts_the_required_force_and_is_linear_in_weight() -> None:
    weights = np.array([300.0, 1177.2, 2500.0])
    for mu in (0.15, 0.5, 0.9):
        force = required_push_force(weights, mu, ALPHA, 2.0, 3)
        assert holding_capacity(force, mu, ALPHA, 2.0, 3) == pytest.approx(weights, rel=1e-12)
        assert force[2] / force[0] == pytest.approx(weights[2] / weights[0], rel=1e-12)


def test_minimum_friction_is_where_the_available_force_just_suffices() -> None:
    mu = minimum_friction(1177.2, 3000.0, ALPHA, 2.0, 3)
    assert required_push_force(1177.2, mu, ALPHA, 2.0, 3) == pytest.approx(3000.0, rel=1e-12)
    # a force below the arch's own thrust holds at no friction
    assert minimum_friction(1177.2, 2000.0, ALPHA, 2.0, 3) == math.inf


def test_default_robot_in_the_default_silo(layout) -> None:
    silo = default_silo()
    hold = holding(layout, silo, 2.0)
    assert hold.weight == pytest.approx(120.0 * 9.81, rel=1e-12)
    assert hold.contact_angle == pytest.approx(ALPHA, rel=1e-15)
    assert hold.extension == pytest.approx((2.0 - 0.3) / math.sin(ALPHA) - 1.5, rel=1e-12)
    assert hold.self_locking and hold.possible
    assert hold.push_force == pytest.approx(hold.weight / 3 / abs(math.cos(ALPHA)), rel=1e-12)


def test_an_arm_too_long_for_the_silo_meets_the_wall_above_the_horizontal(layout) -> None:
    radius = 1.5  # a 3 m silo: the 1.5 m arm on a 0.3 m hinge radius reaches 1.8 m at the horizontal
    assert arm_extension(layout, radius) < 0.0
    angle = contact_angle(layout, radius)
    assert angle == pytest.approx(math.asin(1.2 / 1.5), rel=1e-12)
    assert required_push_force(1000.0, 0.5, angle, 2.0, 3) == math.inf
