"""The planar engine and MuJoCo's 3-D robot meet the same silo wall at about the same time.

The arm in the swing plane is the planar engine's arm 1 and the 3-D top platform's
first arm (azimuth 0). With the default robot at theta0 = 2.5 deg in the default 4 m
silo that arm's tip grazes the right wall near the top of its swing: the planar point
tip touches at 4.894 s, the 3-D arm's capsule surface (radius ``arms3d.thickness``) at
4.697 s. Where the planar tip reaches the wall less the capsule radius, 4.784 s, the
two robots differ by 0.09 s: the 3-D robot is not the planar one (two platforms, three
arms each, the tool, a soft MuJoCo joint model), and near the top of the swing the tip
approaches at 0.2 m/s, so 1 cm of reach moves the contact by 0.05 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import siro
from siro.description.body3d import default_body3d
from siro.description.silo import default_silo
from siro.engines.mujoco import first_wall_contact, simulate_mujoco
from siro.model.contact_points import TIP1, contact_positions
from siro.model.parameters import parameter_vector

THETA0 = math.radians(2.5)
DURATION = 5.5


@pytest.fixture(scope="module")
def robot():
    return siro.default_robot()


def test_the_arm_in_the_swing_plane_meets_the_wall_at_about_the_same_time(robot):
    body = default_body3d(robot)
    silo = default_silo()
    mujoco_run = simulate_mujoco(robot, body, theta0=THETA0, duration=DURATION, sample_rate=1000.0, silo=silo)
    planar = siro.simulate(robot, theta0=THETA0, duration=DURATION, silo=silo)
    planar_hit = next(e for e in planar.events if e.kind == "wall_hit")
    mujoco_time = first_wall_contact(mujoco_run.state3d.wall, arm=1)
    # the same arm, on the same side, first for both engines
    assert (planar_hit.point, planar_hit.stop) == ("tip1", "right_wall")
    assert first_wall_contact(mujoco_run.state3d.wall) == mujoco_time
    # the capsule's surface reaches the wall when the planar tip reaches it less the radius
    free = siro.simulate(robot, theta0=THETA0, duration=DURATION, wall=False, sample_rate=10000.0)
    tips = np.array([contact_positions(state[:4], parameter_vector(robot))[TIP1, 0] for state in free.states])
    right, _ = silo.wall_distances()
    surface_time = free.time[np.argmax(tips >= right - body.arms.thickness)]
    assert planar_hit.time - surface_time == pytest.approx(0.11, abs=0.02)  # the radius, at 0.2 m/s
    assert abs(mujoco_time - surface_time) < 0.15
    assert abs(mujoco_time - planar_hit.time) < 0.25
