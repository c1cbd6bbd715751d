"""LQR scheduled along the opening: stable at every angle, limits read from [actuators]."""

from __future__ import annotations

import numpy as np
import pytest

from siro.control.feedback import design_lqr
from siro.control.plant import linear_plant
from siro.description import default_robot

GRID = np.deg2rad(np.linspace(2.0, 100.0, 8))


@pytest.mark.parametrize("arms, inputs", [("held", ("x_p_ddot",)), ("driven", ("tau1", "tau2", "x_p_ddot")),
                                          ("driven", ("tau1", "tau2"))])
def test_the_closed_loop_is_stable_at_every_scheduled_angle(arms, inputs):
    robot = default_robot()
    schedule = design_lqr(robot, GRID, arms=arms, inputs=inputs)
    assert schedule.slowest_decay < 0.0
    # the poles are those of A - B K(alpha), recomputed here from the plant
    for alpha, gain in zip(GRID, schedule.gains):
        plant = linear_plant(robot, alpha, arms=arms, inputs=inputs)
        assert np.linalg.eigvals(plant.a - plant.b @ gain).real.max() < 0.0


@pytest.mark.parametrize("period", [0.01, 0.04])
def test_a_sampled_design_is_stable_under_its_zero_order_hold(period):
    """The discrete design's loop, rebuilt here with scipy's exact ZOH discretisation, has
    every pole inside the unit circle at every angle; the poles reported are their logs."""
    from scipy.linalg import expm

    robot = default_robot()
    inputs = ("tau1", "tau2", "x_p_ddot")
    schedule = design_lqr(robot, GRID, arms="driven", inputs=inputs, period=period)
    for alpha, gain, reported in zip(GRID, schedule.gains, schedule.closed_loop_poles):
        plant = linear_plant(robot, alpha, arms="driven", inputs=inputs)
        n, m = plant.b.shape
        block = expm(np.block([[plant.a, plant.b], [np.zeros((m, n + m))]]) * period)
        phi, gamma = block[:n, :n], block[:n, n:]
        z = np.linalg.eigvals(phi - gamma @ gain)
        assert np.abs(z).max() < 1.0
        np.testing.assert_allclose(np.sort_complex(np.log(z.astype(complex)) / period), reported, atol=1e-6)


def test_only_the_hanging_point_reaches_the_cable_swing_quickly():
    """Hinge torques are internal: they reach the cable's swing only through the body's
    coupling, so with the same weights the slowest closed-loop mode decays more than ten
    times slower (time constant > 20 s) than with the trolley (< 3 s)."""
    robot = default_robot()
    hinges = design_lqr(robot, GRID, arms="driven", inputs=("tau1", "tau2"))
    trolley = design_lqr(robot, GRID, arms="driven", inputs=("tau1", "tau2", "x_p_ddot"))
    assert -1.0 / hinges.slowest_decay > 20.0
    assert -1.0 / trolley.slowest_decay < 3.0


def test_the_open_loop_with_driven_arms_is_unstable_so_the_feedback_is_doing_work():
    """Arms held by a constant torque fall off it (an inverted arm): the design must stabilise."""
    plant = linear_plant(default_robot(), GRID[3], arms="driven", inputs=("tau1", "tau2"))
    assert np.linalg.eigvals(plant.a).real.max() > 1.0


def test_a_gain_between_grid_angles_is_interpolated_and_beyond_held():
    schedule = design_lqr(default_robot(), GRID)
    middle = 0.5 * (GRID[2] + GRID[3])
    np.testing.assert_allclose(schedule.gain(middle), 0.5 * (schedule.gains[2] + schedule.gains[3]))
    np.testing.assert_allclose(schedule.gain(GRID[-1] + 1.0), schedule.gains[-1])


def test_a_robot_too_weak_to_hold_its_arms_is_refused():
    weak = default_robot().replace(**{"actuators.hinge_torque": 10.0})
    with pytest.raises(ValueError, match="more than actuators.hinge_torque"):
        design_lqr(weak, GRID, arms="driven", inputs=("tau1", "tau2"))


@pytest.mark.parametrize("grid", [[], [0.5, 0.2], [0.1, np.nan]])
def test_a_bad_grid_is_refused(grid):
    with pytest.raises(ValueError, match="alphas = "):
        design_lqr(default_robot(), grid)
