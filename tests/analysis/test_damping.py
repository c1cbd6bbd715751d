"""The damping preset: its modal ratios, and the decay it gives the nonlinear model."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from siro.analysis.damping import (
    DampingWarning,
    arm_pendulum,
    damping_preset,
    estimate_damping,
    logarithmic_decrement,
    modal_damping_ratios,
)
from siro.analysis.modes import linear_modes, linearise
from siro.description import default_robot
from siro.simulation import simulate

DEG = math.pi / 180


@pytest.fixture(scope="module")
def preset():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DampingWarning)  # the default robot needs no clipping
        return damping_preset(default_robot())


@pytest.mark.parametrize("zeta", [0.005, 0.02, 0.1])
def test_preset_gives_the_target_modal_ratios(zeta):
    robot = damping_preset(default_robot(), damping_ratio=zeta)
    stop = robot.arms.stop_angle
    np.testing.assert_allclose(modal_damping_ratios(robot, stop), zeta, rtol=1e-6)
    # The damped system's own eigenvalues agree to second order in zeta: the damping
    # matrix is not proportional, but it barely couples these well-separated modes.
    np.testing.assert_allclose(modal_damping_ratios(robot, stop, method="eigen"), zeta,
                               rtol=max(1e-3, zeta))


def test_preset_values_for_the_default_robot(preset):
    damping = preset.damping
    assert damping.pivot > 0 and damping.hook > 0
    # Arm: a 10 kg, 1.5 m thin rod, I_hinge = 1.875 + 10 * 0.75^2 = 7.5 kg m^2 and
    # omega^2 = 10 * 9.81 * 0.75 / 7.5 = 9.81 rad^2/s^2.
    inertia, omega = arm_pendulum(default_robot())
    assert inertia == pytest.approx(7.5, rel=1e-15)
    assert omega == pytest.approx(math.sqrt(9.81), rel=1e-15)
    assert damping.arms == pytest.approx(2 * 0.02 * 7.5 * math.sqrt(9.81), rel=1e-14)
    # Only the damping changed.
    assert preset.replace(**{"damping.pivot": 0.0, "damping.hook": 0.0, "damping.arms": 0.0}) \
        == default_robot()


def test_model_damping_matrix_has_the_joint_layout(preset):
    """C from the generated equations is the pivot on theta plus the hook on psi - theta."""
    c_p, c_h = preset.damping.pivot, preset.damping.hook
    expected = np.array([[c_p + c_h, -c_h], [-c_h, c_h]])
    np.testing.assert_allclose(linearise(preset, preset.arms.stop_angle).damping, expected, rtol=1e-9)


def test_ratios_are_matched_at_the_requested_angle():
    robot = default_robot()
    at_fold = damping_preset(robot, alpha=2.0 * DEG)
    np.testing.assert_allclose(modal_damping_ratios(at_fold, 2.0 * DEG), 0.02, rtol=1e-6)
    # Matched at the stop, the folded robot's ratios are near but not at the target.
    open_preset = damping_preset(robot)
    folded = modal_damping_ratios(open_preset, 2.0 * DEG)
    assert np.all(np.abs(folded / 0.02 - 1) > 1e-3) and np.all(np.abs(folded / 0.02 - 1) < 0.1)


def test_negative_coefficient_is_clipped_with_a_warning():
    """On a 1 m cable the exact fit needs a negative hook damping."""
    robot = default_robot().replace(**{"cable.length": 1.0})
    with pytest.warns(DampingWarning, match="hook"):
        estimate = estimate_damping(robot)
    assert estimate.clipped == ("hook",) and estimate.hook == 0.0 and estimate.pivot > 0
    with pytest.warns(DampingWarning):
        damped = damping_preset(robot)
    achieved = modal_damping_ratios(damped, robot.arms.stop_angle)
    np.testing.assert_allclose(achieved, estimate.achieved, rtol=1e-6)
    assert not np.allclose(achieved, 0.02, rtol=1e-3)


def test_bad_inputs_are_reported():
    with pytest.raises(ValueError, match="damping_ratio"):
        damping_preset(default_robot(), damping_ratio=1.5)
    inverted = default_robot().replace(**{
        "platform.mass": 10.0, "platform.inertia": 0.5, "platform.hinge_depth": 0.1,
        "platform.cm_depth": None, "arms.mass": 20.0, "arms.length": 2.0, "arms.inertia": None,
    })
    with pytest.raises(ValueError, match="inverted"):
        damping_preset(inverted, alpha=2.0 * DEG)
    assert math.isnan(modal_damping_ratios(inverted, 2.0 * DEG)[0])


def peak_values(signal: np.ndarray) -> np.ndarray:
    """Heights of the local maxima of a sampled signal, refined by a parabola."""
    inner = np.flatnonzero((signal[1:-1] > signal[:-2]) & (signal[1:-1] >= signal[2:])) + 1
    left, mid, right = signal[inner - 1], signal[inner], signal[inner + 1]
    curvature = left - 2 * mid + right
    return mid - (right - left) ** 2 / (8 * curvature)


@pytest.mark.parametrize("mode", [0, 1])
def test_nonlinear_swing_decays_by_the_logarithmic_decrement(preset, mode):
    alpha = preset.arms.stop_angle
    modes = linear_modes(preset, alpha)
    shape = modes.shapes[:, mode]
    theta0, psi0 = 0.1 * DEG * shape
    result = simulate(preset, theta0=theta0, psi0=psi0, arms="fixed", alpha0=alpha,
                      duration=8.2 * modes.periods[mode], sample_rate=1000.0)
    # Project onto the mode (mass-orthogonality): the other mode, excited by the
    # non-proportional damping, drops out of the modal coordinate.
    angles = np.column_stack([result["theta"], result["psi"]])
    modal = angles @ modes.mass @ shape / modes.modal_masses()[mode]
    peaks = np.concatenate([[modal[0]], peak_values(modal)])
    assert len(peaks) >= 8
    measured = -np.polyfit(np.arange(len(peaks)), np.log(peaks), 1)[0]
    expected = logarithmic_decrement(0.02)
    assert measured == pytest.approx(expected, rel=0.05)
    ratio = np.exp(-measured)
    assert ratio == pytest.approx(math.exp(-2 * math.pi * 0.02 / math.sqrt(1 - 0.02**2)), rel=0.05 * expected)


def window_amplitude(result, start: float, stop: float) -> float:
    """Largest |psi| with start <= t < stop, rad."""
    inside = (result.time >= start) & (result.time < stop)
    return float(np.max(np.abs(result["psi"][inside])))


def test_unfolding_swing_dies_away_with_the_preset(preset):
    """The paper's Fig. 5 case (theta0 = 2.5 deg, independent arms), 30 s."""
    # in free space, where only the dampers (and the stops) take energy out
    damped = simulate(preset, theta0=2.5 * DEG, duration=30.0, sample_rate=200.0, wall=False)
    undamped = simulate(default_robot(), theta0=2.5 * DEG, duration=30.0, sample_rate=200.0, wall=False)
    opened = max(damped.opening_times().values())
    assert opened is not None and opened < 5.0
    first = window_amplitude(damped, opened, opened + 5.0)
    last = window_amplitude(damped, 25.0, 30.0)
    # psi is mostly the fast body mode (1.48 s), which loses exp(-2 pi 0.02 * 20 / 1.48)
    # = 0.18 of its amplitude in the ~20 s between the windows; the slow (4.8 s) one 0.59.
    assert last < 0.5 * first
    # Without damping the swing does not die away: the loss is the dampers' doing.
    kept = window_amplitude(undamped, 25.0, 30.0) / window_amplitude(undamped, opened, opened + 5.0)
    assert kept > 0.9
    # Energy only ever leaves: at impacts and through the dampers.
    assert np.all(np.diff(damped.energy) <= 1e-9 * abs(damped.energy[0]))
    assert damped.energy[-1] < damped.energy[np.searchsorted(damped.time, opened + 1.0)]
