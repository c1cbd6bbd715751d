"""The silo wall in the planar engine, against closed forms and the laws of impact.

The pendulum robot below has its body's centre of mass on the hook O1 (the platform's
at O1, each fixed arm's at O1's depth, the two arms' lateral offsets cancelling), so
the cable angle swings as an exact simple pendulum and the body keeps its tilt until
a tip meets the wall: the contact time has the elliptic closed form, and the impact
is checked against Newton's and Coulomb's laws with the effective mass worked out
here from the model's mass matrix.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipk, ellipkinc

from siro import simulate
from siro.description import default_robot
from siro.description.silo import default_silo, silo_from_dict
from siro.model.contact_points import TIP1, contact_kinematics
from siro.model.equations import RIGID_BODY, mass_and_forcing
from siro.model.parameters import parameter_vector
from siro.simulation.engine.wall import smallest_gaps

ARM_ANGLE = math.radians(30.0)
ARM_LENGTH = 1.0
HINGE_OFFSET = 0.05
THETA0 = math.radians(-20.0)


def pendulum_robot():
    """Fixed arms at 30 deg whose centres of mass sit at O1's depth: the body's centre of mass is O1."""
    return default_robot().replace(**{
        "arms.length": ARM_LENGTH, "platform.hinge_offset": HINGE_OFFSET, "platform.cm_depth": 0.0,
        "platform.hinge_depth": ARM_LENGTH / 2 * math.cos(ARM_ANGLE)})


def silo(*, restitution: float, friction: float, diameter: float = 6.0, offset: float = 1.2):
    """The default silo resized; its right wall ``diameter/2 - offset`` from the pivot."""
    data = default_silo().to_dict()
    data["cylinder"].update(diameter=diameter, wall_friction=friction)
    data["lifting_arm"]["pivot_offset"] = offset
    data["wall"]["restitution"] = restitution
    return silo_from_dict(data)


def run_pendulum(wall_silo, duration: float = 4.0, **options):
    return simulate(pendulum_robot(), theta0=THETA0, alpha0=ARM_ANGLE, arms="fixed", duration=duration,
                    silo=wall_silo, **options)


def contact_velocity(robot, state: dict[str, float], point: int) -> np.ndarray:
    y = np.array(list(state.values()))
    _, jacobians, _ = contact_kinematics(y[:4], y[4:], parameter_vector(robot))
    return jacobians[point] @ y[4:]


def delassus(robot, state: dict[str, float], point: int) -> np.ndarray:
    """``W``: the contact point's velocity change per unit impulse (x, y), fixed arms."""
    y = np.array(list(state.values()))
    p = parameter_vector(robot)
    mass, _ = mass_and_forcing(RIGID_BODY, y[:4], y[4:], p)
    _, jacobians, _ = contact_kinematics(y[:4], y[4:], p)
    reduced = mass[:2, :2]  # fixed arms: theta and psi
    jacobian = jacobians[point][:, :2]
    return jacobian @ np.linalg.solve(reduced, jacobian.T)


def first_hit(result):
    return next(e for e in result.events if e.kind == "wall_hit")


def test_the_pendulum_meets_the_wall_when_the_closed_form_says():
    robot = pendulum_robot()
    wall_silo = silo(restitution=0.5, friction=1e-9)
    result = run_pendulum(wall_silo)
    hit = first_hit(result)
    # the tip of arm 1 reaches the right wall when l sin(theta) + b + L sin(alpha) = right
    right, _ = wall_silo.wall_distances()
    theta_contact = math.asin((right - HINGE_OFFSET - ARM_LENGTH * math.sin(ARM_ANGLE)) / robot.cable.length)
    m = math.sin(abs(THETA0) / 2) ** 2
    phi = math.asin(math.sin(theta_contact / 2) / math.sqrt(m))
    expected = (ellipk(m) + ellipkinc(phi, m)) / math.sqrt(robot.gravity / robot.cable.length)
    assert (hit.point, hit.stop) == ("tip1", "right_wall")
    assert hit.time == pytest.approx(expected, abs=1e-8)
    # until then the body kept its tilt: the decoupling the closed form relies on holds
    assert abs(hit.state_before["psi"]) < 1e-9


@pytest.mark.parametrize("restitution", [0.0, 0.5, 1.0])
def test_newtons_rebound_and_the_normal_energy_lost(restitution: float):
    robot = pendulum_robot()
    result = run_pendulum(silo(restitution=restitution, friction=1e-9), duration=2.5)
    hit = first_hit(result)
    before = contact_velocity(robot, hit.state_before, TIP1)
    after = contact_velocity(robot, hit.state_after, TIP1)
    # right wall: the gap's rate is -v_x
    assert -after[0] == pytest.approx(restitution * before[0], rel=1e-9, abs=1e-12)
    assert hit.normal_speed == pytest.approx(before[0], rel=1e-12)
    effective_mass = 1.0 / delassus(robot, hit.state_before, TIP1)[0, 0]
    normal_energy = 0.5 * effective_mass * before[0] ** 2
    # (the wall's friction of 1e-9 takes a few 1e-8 J more)
    assert hit.energy_lost == pytest.approx((1.0 - restitution ** 2) * normal_energy, rel=1e-6, abs=1e-6)


def test_energy_is_kept_through_elastic_wall_impacts():
    result = run_pendulum(silo(restitution=1.0, friction=1e-9), duration=12.0)
    assert sum(e.kind == "wall_hit" for e in result.events) >= 3
    drift = np.max(np.abs(result.energy - result.energy[0]))
    assert drift < 1e-7 * abs(result.energy[0])


@pytest.mark.parametrize("friction", [0.02, 0.05])
def test_a_sliding_impact_takes_coulombs_friction_impulse(friction: float):
    robot = pendulum_robot()
    hit = first_hit(run_pendulum(silo(restitution=0.5, friction=friction), duration=2.5))
    before = contact_velocity(robot, hit.state_before, TIP1)
    after = contact_velocity(robot, hit.state_after, TIP1)
    impulse = np.linalg.solve(delassus(robot, hit.state_before, TIP1), after - before)
    normal, tangential = -impulse[0], impulse[1]  # the right wall pushes along -x
    assert normal == pytest.approx(hit.impulse, rel=1e-9)
    assert abs(tangential) == pytest.approx(friction * normal, rel=1e-7)
    assert np.sign(tangential) == -np.sign(before[1])  # against the slide
    assert abs(after[1]) > 0.0  # it kept sliding: the cone could not stop it


def test_a_sticking_impact_stops_the_point_along_the_wall():
    robot = pendulum_robot()
    hit = first_hit(run_pendulum(silo(restitution=0.5, friction=2.0), duration=2.5))
    before = contact_velocity(robot, hit.state_before, TIP1)
    after = contact_velocity(robot, hit.state_after, TIP1)
    impulse = np.linalg.solve(delassus(robot, hit.state_before, TIP1), after - before)
    assert abs(before[1]) > 0.1
    assert abs(after[1]) < 1e-10
    assert abs(impulse[1]) <= 2.0 * abs(impulse[0])


def deepest_penetration(result) -> float:
    right, left = result.silo.wall_distances()
    return float(-smallest_gaps(result.states, parameter_vector(result.robot), right, left,
                                 np.zeros(len(result.time))).min())


@pytest.mark.parametrize("restitution", [0.0, 0.3])
def test_no_rigid_point_goes_into_the_wall(restitution: float):
    data = default_silo().to_dict()
    data["wall"]["restitution"] = restitution
    result = simulate(default_robot(), theta0=math.radians(2.5), duration=20.0, silo=silo_from_dict(data))
    hits = [e for e in result.events if e.kind == "wall_hit"]
    assert len(hits) >= 2
    # a grazing return slower than the wall's scan between two event checks can dip a
    # fraction of a micrometre in and out unseen (a 1e-5 m/s contact): far below a pad's
    # roughness, and 2e6 times shallower than the free motion's 2 mm
    assert deepest_penetration(result) <= 1e-6
    if restitution == 0.0:
        # every plastic hit stays on the wall until the wall would have to pull
        assert sum(e.kind == "wall_leave" for e in result.events) >= len(hits) - 1


def test_compliant_penetration_is_paid_for_by_the_robots_energy():
    """The wall's spring ``k d^(n+1) / (n+1)`` at the deepest penetration never holds more
    energy than the robot lost since the contact began (the rest went into damping and
    the stops): a sign error in the force law, or a contact found late, breaks it."""
    robot = default_robot().replace(**{"contact.model": "compliant"})
    result = simulate(robot, theta0=math.radians(2.5), duration=8.0, sample_rate=20000.0)
    wall = result.silo.wall
    right, left = result.silo.wall_distances()
    gaps = smallest_gaps(result.states, parameter_vector(robot), right, left, np.zeros(len(result.time)))
    deepest = int(np.argmin(gaps))
    depth = -gaps[deepest]
    onset = [e for e in result.events if e.kind == "wall_hit" and e.time <= result.time[deepest]][-1]
    start = np.searchsorted(result.time, onset.time)
    stored = wall.stiffness * depth ** (wall.exponent + 1.0) / (wall.exponent + 1.0)
    assert depth > 1e-4  # it did press into the wall
    assert stored <= result.energy[start] - result.energy[deepest] + 1e-6


def test_a_silo_out_of_reach_changes_nothing():
    wide = silo(restitution=0.3, friction=0.5, diameter=100.0, offset=0.0)
    for contact in ("rigid", "compliant"):
        robot = default_robot().replace(**{"contact.model": contact})
        inside = simulate(robot, theta0=math.radians(4.0), duration=6.0, silo=wide)
        free = simulate(robot, theta0=math.radians(4.0), duration=6.0, wall=False)
        assert np.array_equal(inside.states, free.states)
        assert not any(e.point for e in inside.events)


def test_an_initial_state_outside_the_silo_is_refused():
    with pytest.raises(ValueError, match=r"initial state = hook at x = 2.5 m: must lie between the walls at "
                                         r"x = -2 and 2 m"):
        simulate(default_robot(), theta0=math.radians(30.0), alpha0=math.radians(100.0), duration=1.0)


def test_a_silo_and_free_space_at_once_are_refused():
    with pytest.raises(ValueError, match="silo = 'a Silo': wall=False runs in free space, without a silo"):
        simulate(default_robot(), theta0=0.01, duration=0.1, silo=default_silo(), wall=False)
    with pytest.raises(ValueError, match=r"silo = 'silo.toml': must be a Silo \(siro.load_silo\(path\)\)"):
        simulate(default_robot(), theta0=0.01, duration=0.1, silo="silo.toml")
