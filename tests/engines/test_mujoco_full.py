"""The full 3-D robot: six arms open, the bottom platform hangs, files and pictures come out."""

from __future__ import annotations

import math

import numpy as np
import pytest

import siro
from siro.description.body3d import body3d_from_dict, default_body3d
from siro.description.silo import default_silo
from siro.engines.mujoco import (
    first_wall_contact,
    read_state3d,
    simulate_mujoco,
    write_run,
)

DURATION = 2.5


@pytest.fixture(scope="module")
def robot():
    return siro.default_robot()


@pytest.fixture(scope="module")
def full_run(robot):
    return simulate_mujoco(robot, default_body3d(robot), theta0=math.radians(2.5), duration=DURATION,
                           sample_rate=200)


def test_all_six_arms_open_to_the_shoulder(full_run, robot):
    final = full_run.state3d.arm_angle[-1]
    assert final.shape == (6,)
    np.testing.assert_allclose(final, robot.arms.stop_angle, atol=math.radians(0.05))


def test_a_swing_in_a_symmetry_plane_stays_in_it(full_run):
    state = full_run.state3d
    assert state.wall_contacts.max() == 0
    assert np.abs(state.theta_out).max() < 1e-9 and np.abs(state.psi_out).max() < 1e-9


def test_the_crawling_cables_carry_the_bottom_half(full_run, robot):
    body = default_body3d(robot)
    hung = body.bottom.mass + 3 * body.arms.mass + body.tool.mass
    carried = full_run.state3d.crawl_tension[1:].sum(axis=1)
    # typically the weight (the impacts of the arms add short spikes); a cable never pushes
    assert np.median(carried) == pytest.approx(hung * robot.gravity, rel=0.1)
    assert full_run.state3d.crawl_tension.min() >= 0.0


def test_a_swing_across_the_arms_leaves_the_plane(robot):
    body = body3d_from_dict({"arms3d": {"azimuth": 90.0}}, robot)
    run = simulate_mujoco(robot, body, theta0=math.radians(2.5), duration=1.5, sample_rate=100)
    assert np.abs(run.state3d.psi_out).max() > math.radians(0.05)


def test_in_the_default_4_m_silo_the_arms_touch_the_wall(robot):
    assert default_silo().cylinder.diameter == 4.0
    run = simulate_mujoco(robot, default_body3d(robot), theta0=math.radians(6.0), duration=2.5, sample_rate=100)
    assert run.state3d.wall_contacts.max() > 0
    assert run.state3d.wall_contacts[: int(1.5 * 100)].max() == 0  # not before the arms are out
    assert run.state3d.wall.episodes and first_wall_contact(run.state3d.wall) > 1.5


def test_run_files_read_back(full_run, tmp_path):
    out = tmp_path / "run.csv"
    events, state_path = write_run(full_run, out)
    assert out.read_text().splitlines()[0] == ",".join(siro.simulation.COLUMNS)
    assert events.exists() and state_path.name == "run.3d.nc"
    state = read_state3d(state_path)
    np.testing.assert_allclose(state.qpos, full_run.state3d.qpos)
