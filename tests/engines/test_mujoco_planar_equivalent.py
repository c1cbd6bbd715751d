"""The planar-equivalent MuJoCo model reproduces the planar engine (docs/3d.md, section 3).

Tolerances are about four times the differences measured with the default settings
(timestep 1e-4 s, stops solref (2e-4 s, 10)): 7.4e-3 deg in the angles at t = 1 s,
1.0e-3 deg at 3 and 6 s, 0.063 ms in the opening times, 0.020 deg of overshoot and
1.5e-6 m of cable stretch. A wrong arm axis, mass, inertia or stop model misses them
by orders of magnitude (MuJoCo's default stop solref misses by 2 deg).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import siro
from siro.description import mass_properties
from siro.engines.mujoco import MujocoSettings, simulate_mujoco, wall_metrics

THETA0 = math.radians(2.5)
DURATION = 6.0
ANGLE_TOLERANCE = math.radians(0.03)  # rad
RATE_TOLERANCE = math.radians(0.06)  # rad/s
OPENING_TOLERANCE = 2e-4  # s
OVERSHOOT_LIMIT = math.radians(0.05)  # rad
STRETCH_LIMIT = 1e-5  # m


@pytest.fixture(scope="module")
def robot():
    return siro.default_robot()


@pytest.fixture(scope="module")
def planar(robot):
    # the planar-equivalent MuJoCo model has no wall: compare with the planar engine in free space
    return siro.simulate(robot, theta0=THETA0, duration=DURATION, wall=False)


@pytest.fixture(scope="module")
def mujoco_run(robot):
    return simulate_mujoco(robot, theta0=THETA0, duration=DURATION)


def test_the_output_has_the_planar_columns_and_times(mujoco_run, planar):
    result = mujoco_run.result
    assert result.table().shape == planar.table().shape
    np.testing.assert_array_equal(result.time, planar.time)
    np.testing.assert_allclose(result.states[0], planar.states[0], atol=1e-12)


@pytest.mark.parametrize("time", [1.0, 3.0, 6.0])
def test_the_state_matches_the_planar_engine_before_and_after_the_impacts(mujoco_run, planar, time):
    row = int(round(time * 1000))
    difference = mujoco_run.result.states[row] - planar.states[row]
    assert np.abs(difference[:4]).max() < ANGLE_TOLERANCE
    assert np.abs(difference[4:]).max() < RATE_TOLERANCE


def test_the_opening_times_match(mujoco_run, planar):
    ours, reference = mujoco_run.result.opening_times(), planar.opening_times()
    for arm in (1, 2):
        assert ours[arm] == pytest.approx(reference[arm], abs=OPENING_TOLERANCE)


def test_the_arms_stop_at_the_stop_angle_and_stay(mujoco_run, robot):
    angles = mujoco_run.state3d.arm_angle
    stop = robot.arms.stop_angle
    overshoot = angles.max() - stop
    assert 0.0 < overshoot < OVERSHOOT_LIMIT
    opened = int(math.ceil(max(mujoco_run.result.opening_times().values()) * 1000)) + 20
    # plastic: once on the shoulder the arms do not bounce off it
    assert np.abs(angles[opened:] - stop).max() < OVERSHOOT_LIMIT


def test_the_cable_never_stretches_beyond_the_tolerance(mujoco_run, robot):
    stretch = mujoco_run.state3d.cable_stretch
    assert np.abs(stretch).max() < STRETCH_LIMIT
    tension = mujoco_run.state3d.cable_tension[1:]
    weight = mass_properties.total_mass(robot) * robot.gravity
    assert tension.min() > 0.5 * weight and tension.max() < 3.0 * weight


def test_mujoco_default_stops_bounce_and_miss_the_planar_engine(robot, planar):
    # the measured reason for the stiff, overdamped stop (docs/3d.md): solref (0.02, 1) is soft
    run = simulate_mujoco(robot, theta0=THETA0, duration=1.5,
                          settings=MujocoSettings(stop_timeconst=0.02, stop_dampratio=1.0))
    assert run.state3d.arm_angle.max() - robot.arms.stop_angle > math.radians(1.0)


def test_the_planar_equivalent_model_has_no_wall(mujoco_run):
    wall = mujoco_run.state3d.wall
    assert wall.episodes == () and np.isnan(wall.clearance).all()
    assert math.isnan(wall_metrics(wall)["min_wall_clearance"]) and wall_metrics(wall)["wall_contacts"] == 0


def test_other_contact_laws_are_refused(robot):
    with pytest.raises(ValueError, match="contact.restitution = 0.3: the mujoco engine has plastic stops"):
        simulate_mujoco(robot.replace(**{"contact.restitution": 0.3}), duration=0.1)
