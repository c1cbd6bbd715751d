"""Prescribed arm motion: drive torque from a closed form and from the energy balance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.description import default_robot
from siro.simulation.prescribed import simulate_prescribed


def _law(t: float):
    """Both arms open as alpha = 2 deg + 0.8 t^2 rad (smooth, within the stops for t < 1.4 s)."""
    angle = math.radians(2.0) + 0.8 * t * t
    return np.array([angle, angle]), np.array([1.6 * t, 1.6 * t]), np.array([1.6, 1.6])


def test_torque_without_swing_is_the_arm_pendulum_equation():
    """theta = psi = 0 stays so; tau = I_hinge alpha'' - m g (L/2) sin(alpha) for each arm."""
    robot = default_robot()
    motion = simulate_prescribed(robot, _law, duration=1.2, sample_rate=100.0)
    arms = robot.arms
    i_hinge = arms.inertia + arms.mass * (arms.length / 2) ** 2
    alpha = motion.states[:, 2]
    expected = i_hinge * 1.6 - arms.mass * robot.gravity * arms.length / 2 * np.sin(alpha)
    np.testing.assert_allclose(motion.arm_torque[:, 0], expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(motion.arm_torque[:, 1], expected, rtol=1e-9, atol=1e-9)
    assert np.abs(motion.states[:, :2]).max() < 1e-12


def test_drive_work_equals_the_energy_change():
    robot = default_robot()
    motion = simulate_prescribed(robot, _law, theta0=math.radians(2.5), duration=1.2, sample_rate=2000.0)
    power = np.sum(motion.arm_torque * motion.states[:, 6:8], axis=1)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(motion.time))])
    change = motion.energy - motion.energy[0]
    assert np.abs(change).max() > 50.0  # the drives do real work
    np.testing.assert_allclose(change, work, atol=1e-3 * np.abs(change).max())


def test_paper_model_needs_equal_arm_angles():
    def uneven(t):
        return np.array([0.1, 0.2]), np.zeros(2), np.zeros(2)

    with pytest.raises(ValueError, match="equal angles"):
        simulate_prescribed(default_robot(), uneven, model="paper", duration=0.1)
