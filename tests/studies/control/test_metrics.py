"""The metrics of a controlled run against independent computations on the same result.

The runs are the default robot at theta0 = 2.5 deg in the silo, as the study runs them;
each metric is recomputed here another way: the energy balance for the actuators' work,
a brute-force scan for the settling time, the hinge torque looked up by tick number for
the power, Newton's second law on the robot's centres of mass for the trolley's force.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.control.strategies import design
from siro.description import default_robot
from siro.model.kinematics import body_axes, hook_position, robot_points
from siro.simulation import simulate
from siro.studies.control.metrics import (
    SETTLE_ANGLE,
    SETTLE_HOLD,
    control_metrics,
    exceeded,
    held_inputs,
    limit_of,
    settle_time,
    trolley_force,
)

THETA0 = math.radians(2.5)


@pytest.fixture(scope="module")
def runs():
    robot = default_robot()
    return {key: simulate(robot, theta0=THETA0, duration=12.0, sample_rate=rate, controller=design(robot, name))
            for key, name, rate in (("passive", "passive", 100.0), ("driven-opening", "driven-opening", 100.0),
                                    ("combined", "combined", 100.0), ("combined at 1 kHz", "combined", 1000.0))}


def _losses(result) -> float:
    return sum(event.energy_lost for event in result.events if event.energy_lost)


@pytest.mark.parametrize("name", ["driven-opening", "combined"])
def test_the_actuators_net_work_is_the_energy_change_plus_the_impact_losses(runs, name):
    """Undamped, off the wall: W = E(end) - E(0) + what the stop impacts took (the integrator's 1e-10)."""
    result = runs[name]
    assert not any(event.kind == "wall_hit" for event in result.events)
    values = control_metrics(result)
    balance = result.energy[-1] - result.energy[0] + _losses(result)
    # the trolley's work is a trapezoid sum at 100 Hz: looser than the hinges' exact sum
    tolerance = 1e-6 if name == "driven-opening" else 2e-3
    assert values["net_actuator_work"] == pytest.approx(balance, rel=tolerance, abs=1e-6)
    assert values["energy_used"] >= max(values["net_actuator_work"], 0.0)


def test_the_passive_run_uses_no_energy_and_no_actuator(runs):
    values = control_metrics(runs["passive"])
    for name in ("energy_used", "net_actuator_work", "peak_hinge_torque", "peak_trolley_acceleration",
                 "peak_trolley_force", "peak_hinge_power", "hinge_saturation"):
        assert values[name] == 0.0
    assert values["settle_time"] == math.inf  # the passive robot swings 20 deg to the end


def _brute_force_settle(time, theta, psi, opened_at):
    """The later of the opening and the first sample whose every successor is inside."""
    if math.isnan(opened_at):
        return math.inf
    for i in range(time.size):
        if np.all(np.abs(theta[i:]) < SETTLE_ANGLE) and np.all(np.abs(psi[i:]) < SETTLE_ANGLE):
            return max(time[i], opened_at)
    return math.inf


@pytest.mark.parametrize("name", ["passive", "driven-opening", "combined"])
def test_the_settling_time_is_the_first_sample_from_which_both_angles_stay_inside(runs, name):
    result = runs[name]
    expected = _brute_force_settle(result.time, result["theta"], result["psi"], result.opened_at())
    assert control_metrics(result)["settle_time"] == expected


def test_the_settling_time_waits_for_the_opening_and_for_the_last_excursion():
    time = np.arange(21.0)
    calm = np.zeros(21)
    swing = np.where(time == 6.0, 2 * SETTLE_ANGLE, 0.0)
    assert settle_time(time, calm, swing, 2.0) == 7.0  # after the last sample outside
    assert settle_time(time, swing * 0, calm, 3.5) == 3.5  # inside all along: when it opens
    assert settle_time(time, calm, calm, math.nan) == math.inf  # never open
    assert settle_time(time, np.where(time == 20.0, 1.0, 0.0), calm, 0.0) == math.inf  # outside at the end
    # calm only for the last SETTLE_HOLD minus a sample: passing through, not settled
    late = np.where(time == 20.0 - SETTLE_HOLD, 2 * SETTLE_ANGLE, 0.0)
    assert settle_time(time, calm, late, 0.0) == math.inf
    assert settle_time(time, calm, np.where(time == 19.0 - SETTLE_HOLD, 2 * SETTLE_ANGLE, 0.0), 0.0) == 20.0 - SETTLE_HOLD


def test_the_hinge_power_is_the_torque_of_the_tick_times_the_arm_rate(runs):
    result = runs["driven-opening"]
    actuation = result.actuation
    # the tick of each sample by its number (the law ticks every period from 0)
    ticks = np.minimum(np.rint(result.time / actuation.law.period).astype(int), actuation.time.size - 1)
    torque = actuation.inputs[ticks, :2]
    power = torque * np.column_stack([result["alpha1_dot"], result["alpha2_dot"]])
    assert control_metrics(result)["peak_hinge_power"] == pytest.approx(np.abs(power).max(), rel=1e-12)
    np.testing.assert_array_equal(held_inputs(actuation, result.time)[:, :2], torque)


def test_a_sample_a_hair_before_its_tick_takes_that_tick(runs):
    actuation = runs["combined"].actuation
    np.testing.assert_array_equal(held_inputs(actuation, actuation.time[1:50] - 1e-13), actuation.inputs[1:50])


def _centres_of_mass(robot, states, shift):
    """Horizontal positions of the hook, the platform and the arms' centres (m), as the model places them."""
    points = robot_points(robot, states)
    hook = hook_position(robot.cable.length, states[:, 0])
    down, _ = body_axes(states[:, 1])
    platform = hook + robot.platform.cm_depth * down
    arms = [(points[f"hinge{k}"] + points[f"tip{k}"]) / 2.0 for k in (1, 2)]
    masses = (robot.cable.hook_mass, robot.platform.mass, robot.arms.mass, robot.arms.mass)
    return [(m, p[:, 0] + shift) for m, p in zip(masses, (hook, platform, *arms))]


def test_the_trolley_force_is_the_rate_of_the_robots_horizontal_momentum(runs):
    """Off the wall the hanging point is the only horizontal force on the robot: F = sum m x''."""
    result = runs["combined at 1 kHz"]  # the trolley works hardest in the first seconds; the arms lock at 4.2 s
    robot = result.robot
    h = np.diff(result.time[:2])[0]
    shift = result.actuation.hanging_point(result.time)
    accel = sum(m * np.gradient(np.gradient(x, h), h) for m, x in _centres_of_mass(robot, result.states, shift))
    force = trolley_force(result)
    first_wall = min((e.time for e in result.events if e.kind == "wall_hit"), default=result.time[-1])
    # away from the stop impacts and the ticks' jumps in acceleration, which a difference smears
    window = (result.time > 0.2) & (result.time < min(first_wall, 4.0))
    ticks = result.actuation.time
    near_tick = np.abs(result.time[:, None] - ticks[None, :]).min(axis=1) < 2.5 * h
    chosen = window & ~near_tick
    assert chosen.sum() > 500
    scale = np.abs(force[chosen]).max()
    assert scale > 5.0  # the force is there to be checked
    np.testing.assert_allclose(accel[chosen], force[chosen], atol=0.02 * scale)


def test_a_value_past_its_limit_is_named_and_one_on_it_is_not():
    robot = default_robot()
    limits = robot.actuators
    values = {"peak_hinge_torque": limits.hinge_torque, "peak_hinge_speed": 0.5 * limits.hinge_speed,
              "peak_trolley_acceleration": limits.trolley_acceleration, "peak_trolley_speed": 0.0,
              "peak_trolley_stroke": limits.trolley_stroke}
    assert exceeded(values, robot, hinges="motor") == []
    over = {**values, "peak_hinge_speed": 1.01 * limits.hinge_speed, "peak_trolley_stroke": 1.01 * limits.trolley_stroke}
    assert exceeded(over, robot, hinges="motor") == ["peak_hinge_speed", "peak_trolley_stroke"]
    # a brake has no motor speed, a free arm no hinge limit at all
    assert exceeded(over, robot, hinges="brake") == ["peak_trolley_stroke"]
    assert math.isnan(limit_of("peak_hinge_torque", robot, hinges="none"))
    stronger = robot.replace(**{"actuators.brake_torque": 2 * limits.hinge_torque})
    assert limit_of("peak_hinge_torque", stronger, hinges="brake") == 2 * limits.hinge_torque
