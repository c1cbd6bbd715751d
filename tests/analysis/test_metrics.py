"""Swing metrics of single runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.analysis.metrics import swing_metrics
from siro.description import default_robot
from siro.simulation import simulate

DEG = math.pi / 180


@pytest.fixture(scope="module")
def swing():
    return simulate(default_robot(), theta0=2.5 * DEG, duration=6.0)


def test_opening_is_the_later_arm_and_peaks_come_after_it(swing):
    metrics = swing_metrics(swing)
    assert metrics.opening_time == max(metrics.opening_time_arm1, metrics.opening_time_arm2)
    after = swing.time >= metrics.opening_time
    assert metrics.peak_psi_after_opening == np.abs(swing["psi"][after]).max()
    assert metrics.peak_psi_during_opening == np.abs(swing["psi"][~after]).max()


def test_energy_lost_is_what_the_impacts_report_without_damping(swing):
    metrics = swing_metrics(swing)
    # the stops' impacts and the wall's (one bounce of tip 1 at 4.89 s, no resting contact to rub)
    reported = sum(e.energy_lost for e in swing.events if e.kind in ("stop_hit", "wall_hit"))
    assert metrics.energy_lost == pytest.approx(reported, rel=1e-8)
    assert metrics.impacts == 3
    assert metrics.wall_contacts == 1 and metrics.first_wall_contact == pytest.approx(4.8936, abs=1e-4)


def test_first_shoulder_impact_rates(swing):
    metrics = swing_metrics(swing)
    first = next(e for e in swing.events if e.kind == "stop_hit" and e.stop == "shoulder")
    assert metrics.psi_dot_before_impact == first.state_before["psi_dot"]
    assert metrics.psi_dot_after_impact == first.state_after["psi_dot"]
    assert metrics.largest_psi_dot_jump >= abs(metrics.psi_dot_after_impact - metrics.psi_dot_before_impact)


def test_fixed_arms_are_open_from_the_start():
    result = simulate(default_robot(), theta0=1.0 * DEG, arms="fixed", alpha0=100 * DEG, duration=3.0)
    metrics = swing_metrics(result)
    assert metrics.opening_time == 0.0 and metrics.impacts == 0
    assert math.isnan(metrics.psi_dot_before_impact)
    assert metrics.peak_theta_after_opening == pytest.approx(1.0 * DEG, rel=1e-6)
