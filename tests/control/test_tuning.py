"""The robust tuning pass: sampled robots within their errors, a tuned law no worse than the untuned."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.control import tuning
from siro.control.strategies import STRATEGIES
from siro.description import default_robot


def test_sampled_robots_differ_within_their_errors_and_start_with_the_nominal():
    robot = default_robot()
    robots = tuning.perturbed_robots(robot, 12, mass_error=0.2, length_error=0.1, seed=3)
    assert robots[0] == robot
    lengths = np.array([r.cable.length for r in robots[1:]]) / robot.cable.length
    masses = np.array([r.platform.mass for r in robots[1:]]) / robot.platform.mass
    assert np.all(np.abs(lengths - 1) <= 0.1) and np.all(np.abs(masses - 1) <= 0.2)
    assert lengths.std() > 0.02 and masses.std() > 0.04  # really drawn, not all alike
    # the arm inertia is scaled on its own, not derived again from mass and length
    assert robots[1].arms.inertia != pytest.approx(robots[1].arms.mass * robots[1].arms.length**2 / 12)


def test_the_tuned_strategy_does_what_its_cost_says_and_no_worse_than_the_untuned():
    robot = default_robot()
    theta0 = math.radians(2.5)
    result = tuning.robust_tuning(robot, "combined", theta0=theta0, samples=2, generations=2, population=4,
                                  duration=8.0, settle_by=6.0)
    assert result.evaluations == 8
    assert result.cost <= result.nominal_cost
    robots = tuning.perturbed_robots(robot, 2)
    again = tuning._cost(result.strategy, robot, robots, theta0, 8.0, 6.0)
    assert again == pytest.approx(result.cost, rel=1e-9)
    untuned = tuning._cost(STRATEGIES["combined"], robot, robots, theta0, 8.0, 6.0)
    assert untuned == pytest.approx(result.nominal_cost, rel=1e-9)


def test_a_strategy_without_a_design_to_tune_is_refused():
    with pytest.raises(ValueError, match="has no LQR to tune"):
        tuning.robust_tuning(default_robot(), "trolley-energy")
