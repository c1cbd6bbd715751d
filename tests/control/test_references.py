"""Planned motions: the opening ends past the stop at rest, within the motors' speed; the shaped
trolley move leaves the linear pendulum at rest under the new hanging point."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from siro.control.references import opening_motion, quintic_move, reference_table, trolley_motion
from siro.control.shaping import zv, zvd
from siro.description import default_robot


def test_the_quintic_is_a_rest_to_rest_move_with_its_textbook_peaks():
    move = quintic_move(1.0, 3.0, 2.0)
    t = np.linspace(-0.5, 2.5, 30001)
    position, rate, acceleration = move(t)
    assert position[0] == 1.0 and position[-1] == 3.0 and rate[0] == rate[-1] == 0.0
    assert rate.max() == pytest.approx(15 / 8 * 2.0 / 2.0, rel=1e-6)
    assert np.abs(acceleration).max() == pytest.approx(10 / math.sqrt(3) * 2.0 / 4.0, rel=1e-5)
    np.testing.assert_allclose(np.gradient(position, t), rate, atol=2e-3)


def test_the_opening_ends_past_the_stop_at_rest_and_refuses_a_motor_too_slow():
    robot = default_robot()
    table = reference_table(arms=opening_motion(robot, 5.0, overshoot=math.radians(0.5)))
    assert table[0, 1] == pytest.approx(robot.arms.release_angle)
    assert table[-1, 1] == pytest.approx(robot.arms.stop_angle + math.radians(0.5))
    assert table[-1, 2] == pytest.approx(0.0, abs=1e-12)
    assert np.all(table[:, 3:] == 0.0)
    with pytest.raises(ValueError, match="exceeds actuators.hinge_speed"):
        opening_motion(robot, 1.0)


@pytest.mark.parametrize("design", [zv, zvd])
def test_a_shaped_move_of_the_hanging_point_leaves_no_swing_and_an_unshaped_one_does(design):
    """The bob's offset x'' = -w^2 (x - x_p(t)), from rest under the hanging point: after
    a shaped move it rests under the moved point; after the bare quintic it swings."""
    robot = default_robot()
    omega, distance = 1.3, 0.2

    def residual(shaper):
        motion, duration = trolley_motion(robot, distance, shaper)

        def rates(t, y):
            return [y[1], -omega**2 * (y[0] - float(motion(np.array(t))[0]))]

        end = solve_ivp(rates, (0.0, duration + 1.0), [0.0, 0.0], rtol=1e-10, atol=1e-12, max_step=0.01).y[:, -1]
        return math.hypot(end[0] - distance, end[1] / omega)

    assert residual(design(omega, 0.0)) < 1e-4 * distance
    assert residual(zv(50.0, 0.0)) > 0.05 * distance  # a shaper for another mode is almost no shaper


def test_a_trolley_move_beyond_the_stroke_is_refused():
    with pytest.raises(ValueError, match="more than actuators.trolley_stroke"):
        trolley_motion(default_robot(), 0.3, zv(1.3))
