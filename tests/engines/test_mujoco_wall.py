"""The robot against the silo wall in MuJoCo: when it touches, which part, how fast and how hard.

The narrow silo is 3.7 m across: 1 cm wider than the opened arms' reach (0.3 + 1.5 +
0.04 = 1.84 m at 90 deg), the narrowest that ``check_fits`` accepts, so the arms of a
swinging robot must touch it while they open. In the default 4 m silo the robot stays
clear for the first seconds at theta0 = 2.5 deg (its first contact is at 4.70 s).
"""

from __future__ import annotations

import math
import tomllib

import mujoco
import numpy as np
import pytest

import siro
from siro.description.body3d import default_body3d
from siro.description.silo import DEFAULT_SILO_PATH, silo_from_dict
from siro.engines.mujoco import (
    ModelReader,
    MujocoSettings,
    build_spec,
    first_wall_contact,
    pose,
    read_state3d,
    simulate_mujoco,
    wall_metrics,
    write_run,
)
from siro.engines.mujoco.wall import ContactTracker

THETA0 = math.radians(2.5)
NARROW = 3.7  # m
DURATION = 1.7  # s: the opening, with the first contacts from 1.5 s on
SAMPLE_RATE = 1000.0  # Hz


@pytest.fixture(scope="module")
def robot():
    return siro.default_robot()


@pytest.fixture(scope="module")
def body(robot):
    return default_body3d(robot)


@pytest.fixture(scope="module")
def narrow_silo():
    data = tomllib.loads(DEFAULT_SILO_PATH.read_text())
    data["cylinder"]["diameter"] = NARROW
    return silo_from_dict(data)


@pytest.fixture(scope="module")
def narrow_run(robot, body, narrow_silo):
    return simulate_mujoco(robot, body, theta0=THETA0, duration=DURATION, sample_rate=SAMPLE_RATE, silo=narrow_silo)


@pytest.fixture(scope="module")
def clear_run(robot, body):
    return simulate_mujoco(robot, body, theta0=THETA0, duration=2.5, sample_rate=200)


def _tip_reach(state, arm: str, length: float, thickness: float) -> np.ndarray:
    """Distance of the arm's outer surface at its tip from the silo axis at each sample, m."""
    index = state.body_names.index(arm)
    tip = np.empty(3)
    reach = []
    for position, quaternion in zip(state.body_pos[:, index], state.body_quat[:, index], strict=True):
        mujoco.mju_rotVecQuat(tip, np.array([0.0, 0.0, length]), quaternion)
        reach.append(math.hypot(*(position + tip)[:2]) + thickness)
    return np.array(reach)


def test_in_a_narrow_silo_the_opening_arms_touch_the_wall(narrow_run):
    wall = narrow_run.state3d.wall
    metrics = wall_metrics(wall)
    geoms = {episode.geom for episode in wall.episodes}
    assert {"top_arm1", "bottom_arm2", "bottom_arm3"} <= geoms
    assert metrics["wall_contacts"] == len(wall.episodes) >= 3
    assert metrics["first_wall_contact"] == min(episode.start for episode in wall.episodes)
    assert metrics["peak_wall_force"] == max(episode.peak_force for episode in wall.episodes) > 0.0
    assert metrics["peak_wall_impact_speed"] == max(episode.approach_speed for episode in wall.episodes) > 0.0
    # a soft contact: pressed in by millimetres, not centimetres
    assert -0.02 < metrics["min_wall_clearance"] < 0.0
    assert all(episode.start < episode.end <= DURATION for episode in wall.episodes)
    # arms 2 and 3 of a platform mirror each other about the swing plane: they touch together, alike
    second, third = (next(e for e in wall.episodes if e.geom == f"bottom_arm{k}") for k in (2, 3))
    assert second.start == third.start and second.end == third.end
    assert second.approach_speed == pytest.approx(third.approach_speed, rel=1e-9)
    assert second.peak_force == pytest.approx(third.peak_force, rel=1e-9)


def test_the_arm_numbers_are_those_of_alpha1_and_alpha2(narrow_run, robot, body, narrow_silo):
    spec, names = build_spec(robot, body, MujocoSettings(), narrow_silo)
    model = spec.compile()
    numbered = ContactTracker(model, names, ModelReader(model, names).planar_arms, model.opt.timestep).arms
    assert sorted(numbered.values()) == [1, 2] and numbered["top_arm1"] == 1  # arm 1 lies in the swing plane
    state = narrow_run.state3d
    for geom, arm in numbered.items():
        np.testing.assert_array_equal(narrow_run.result[f"alpha{arm}"], state.arm_angle[:, state.arm_names.index(geom)])
    assert all(episode.arm == numbered.get(episode.geom) for episode in state.wall.episodes)


def test_the_sampled_contact_count_is_nonzero_exactly_within_the_episodes(narrow_run):
    state = narrow_run.state3d
    dt = state.settings.timestep
    steps = np.rint(state.time / dt).astype(int)
    inside = np.zeros(len(steps), dtype=bool)
    for episode in state.wall.episodes:
        inside |= (steps >= round(episode.start / dt)) & (steps < round(episode.end / dt))
    np.testing.assert_array_equal(state.wall_contacts > 0, inside)


def test_arm_1_first_touches_when_its_tip_reaches_the_wall(narrow_run, body, narrow_silo):
    state = narrow_run.state3d
    first = first_wall_contact(state.wall, arm=1)
    radius = narrow_silo.cylinder.diameter / 2
    reach = _tip_reach(state, "top_arm1", body.arms.length, body.arms.thickness)
    # the arm lies in the swing plane, in front of the middle of a wall box: there the wall is at the radius
    index = state.body_names.index("top_arm1")
    assert np.abs(state.body_pos[:, index, 1]).max() < 1e-9
    touching = int(np.argmax(reach >= radius))
    assert touching > 0 and reach[touching - 1] < radius
    assert state.time[touching - 1] < first <= state.time[touching]


def test_the_clearance_reaches_zero_within_a_sample_of_the_first_contact(narrow_run):
    state = narrow_run.state3d
    first = first_wall_contact(state.wall)
    touching = int(np.argmax(state.wall.clearance <= 0.0))
    assert state.wall.clearance[touching - 1] > 0.0
    assert state.time[touching - 1] < first <= state.time[touching]


def test_the_episodes_are_those_of_mujoco_stepped_by_hand(narrow_run, robot, body, narrow_silo):
    # every step: mj_forward, the contacts with mj_contactForce, the geom's velocity at the contact
    # point from mj_objectVelocity (about its centre of mass, xipos), then mj_step
    spec, names = build_spec(robot, body, MujocoSettings(), narrow_silo)
    model = spec.compile()
    reader = ModelReader(model, names)
    alpha = body.arms.release_angle
    pose(reader, robot, body, np.array([THETA0, 0.0, alpha, alpha, 0.0, 0.0, 0.0, 0.0]))
    data, dt = reader.data, model.opt.timestep
    geoms = {model.geom(name).id: name for name in names.wall_sensors}
    force, velocity = np.zeros(6), np.zeros(6)
    episodes, open_ = [], {}
    for step in range(round(DURATION / dt) + 1):
        mujoco.mj_forward(model, data)
        now: dict[str, tuple[float, float]] = {}
        for index in range(data.ncon):
            contact = data.contact[index]
            geom = int(contact.geom[0]) if contact.geom[0] in geoms else int(contact.geom[1])
            toward_wall = contact.frame[:3] * (1.0 if geom == contact.geom[0] else -1.0)
            mujoco.mj_contactForce(model, data, index, force)
            owner = model.geom_bodyid[geom]
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, owner, velocity, 0)
            speed = (velocity[3:] + np.cross(velocity[:3], contact.pos - data.xipos[owner])) @ toward_wall
            total, fastest = now.get(geoms[geom], (0.0, -math.inf))
            now[geoms[geom]] = (total + force[0], max(fastest, speed))
        for geom, (total, fastest) in now.items():
            start, speed, peak = open_.get(geom, (step * dt, fastest, 0.0))
            open_[geom] = (start, speed, max(peak, total))
        for geom in [geom for geom in open_ if geom not in now]:
            episodes.append((geom, *open_.pop(geom), step * dt))
        mujoco.mj_step(model, data)
    episodes += [(geom, *values, DURATION) for geom, values in open_.items()]
    ours = sorted((e.geom, e.start, e.approach_speed, e.peak_force, e.end) for e in narrow_run.state3d.wall.episodes)
    assert [(geom, round(start / dt), round(end / dt)) for geom, start, _, _, end in ours] == [
        (geom, round(start / dt), round(end / dt)) for geom, start, _, _, end in sorted(episodes)]
    # a step late, the approach speed is 0.5 % off and the force a fraction of a percent
    for (_, _, speed, peak, _), (_, _, reference_speed, reference_peak, _) in zip(ours, sorted(episodes), strict=True):
        assert speed == pytest.approx(reference_speed, rel=1e-6)
        assert peak == pytest.approx(reference_peak, rel=1e-6)


def test_clear_of_the_wall_no_contact_is_reported(clear_run, robot, body):
    wall = clear_run.state3d.wall
    assert wall.episodes == ()
    metrics = wall_metrics(wall)
    assert math.isnan(metrics["first_wall_contact"]) and metrics["peak_wall_impact_speed"] == 0.0
    assert metrics["peak_wall_force"] == 0.0 and metrics["wall_contacts"] == 0
    assert math.isnan(first_wall_contact(wall, arm=1)) and math.isnan(first_wall_contact(wall, arm=2))
    # at rest before the release, every arm upright at the release angle and the robot hung rigidly
    # at theta0: arm 1's tip is the nearest point, at 5 sin(2.5 deg) + 0.3 + 1.5 sin(2 deg) + 0.04 m
    tip = (robot.cable.length * math.sin(THETA0) + body.arms.hinge_radius
           + body.arms.length * math.sin(body.arms.release_angle) + body.arms.thickness)
    assert wall.clearance[0] == pytest.approx(2.0 - tip, abs=1e-9)
    # opened (1.84 m reach) and swinging, it comes nearer than the 0.18 m of the opened, centred robot
    assert 0.0 < metrics["min_wall_clearance"] < 2.0 - (0.3 + 1.5 * math.sin(body.arms.stop_angle) + 0.04)
    summary = clear_run.summary()
    assert summary["first_wall_contact"] is None and summary["wall_contacts"] == 0 and summary["wall_hits"] == []


def test_first_wall_contact_names_the_arms_it_knows(clear_run):
    with pytest.raises(ValueError, match="arm = 3: must be 1, 2 or None"):
        first_wall_contact(clear_run.state3d.wall, arm=3)


def test_the_summary_lists_each_contact_with_the_metrics(narrow_run):
    summary = narrow_run.summary()
    episodes = narrow_run.state3d.wall.episodes
    assert [hit["time"] for hit in summary["wall_hits"]] == [episode.start for episode in episodes]
    assert summary["first_wall_contact"] == episodes[0].start
    assert summary["wall_contacts"] == len(episodes)
    assert "opening_time_arm1" in summary  # the planar summary is kept


@pytest.mark.parametrize("which", ["narrow_run", "clear_run"])
def test_the_wall_contacts_read_back_from_the_3d_file(which, request, tmp_path):
    run = request.getfixturevalue(which)
    _, path = write_run(run, tmp_path / "run.csv")
    back = read_state3d(path).wall
    assert back.episodes == run.state3d.wall.episodes
    np.testing.assert_array_equal(back.clearance, run.state3d.wall.clearance)


def test_the_wall_stands_round_the_silo_axis_not_the_pivot(robot, body):
    """A pivot 0.1 m right of the axis brings the right wall 0.1 m nearer: the folded
    robot's clearance at t = 0 (its arms on the right side of the pivot nearest the
    wall) drops by exactly that, and the walls' boxes sit round the shifted axis."""
    data = tomllib.loads(DEFAULT_SILO_PATH.read_text())
    centred = simulate_mujoco(robot, body, theta0=0.0, duration=0.01, sample_rate=100, silo=silo_from_dict(data))
    data["lifting_arm"] = {**data["lifting_arm"], "pivot_offset": 0.1}
    shifted_silo = silo_from_dict(data)
    shifted = simulate_mujoco(robot, body, theta0=0.0, duration=0.01, sample_rate=100, silo=shifted_silo)
    drop = centred.state3d.wall.clearance[0] - shifted.state3d.wall.clearance[0]
    assert drop == pytest.approx(0.1, abs=1e-9)
    spec, _ = build_spec(robot, body, MujocoSettings(), shifted_silo)
    model = spec.compile()
    walls = np.array([model.geom(f"wall{k}").pos for k in range(64)])
    assert walls[:, 0].mean() == pytest.approx(-0.1, abs=1e-12)
