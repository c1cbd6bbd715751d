"""Linear modes of the fixed-arm robot against closed forms and the nonlinear model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.analysis.modes import (
    linear_modes,
    linearise,
    modes_against_cable_length,
    modes_along_opening,
)
from siro.description import Robot, default_robot, mass_properties
from siro.simulation import simulate

DEG = math.pi / 180

# Platform centre of mass off the hinges, so that r and I_cm are not the paper's.
OFFSET_ROBOT_CHANGES = {"platform.cm_depth": 0.4}


def inverted_robot() -> Robot:
    """A light, short platform with heavy long arms: r(alpha) < 0 when folded.

    r = (m_p c + 2 m_a a - m_a L cos(alpha)) / M = (1 + 4 - 40 cos(alpha)) / 50 m,
    negative below acos(1/8) = 82.8 deg and positive at the 100 deg stop.
    """
    return default_robot().replace(**{
        "platform.mass": 10.0, "platform.inertia": 0.5, "platform.hinge_depth": 0.1,
        "platform.cm_depth": None, "arms.mass": 20.0, "arms.length": 2.0, "arms.inertia": None,
    })


def closed_form_matrices(robot: Robot, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """M0 and K of the double pendulum from the independent mass-properties code."""
    big_m = mass_properties.body_mass(robot)
    m_h, l, g = robot.cable.hook_mass, robot.cable.length, robot.gravity
    r = mass_properties.hook_to_centre_of_mass(robot, alpha)
    i_cm = mass_properties.inertia_about_centre_of_mass(robot, alpha, alpha)
    mass = np.array([[(m_h + big_m) * l**2, big_m * l * r], [big_m * l * r, i_cm + big_m * r**2]])
    stiffness = np.diag([(m_h + big_m) * g * l, big_m * g * r])
    return mass, stiffness


def quadratic_roots(mass: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """Roots w^2 of det(K - w^2 M0) = 0 for a diagonal K, ascending.

    (a d - b^2) w^4 - (K1 d + K2 a) w^2 + K1 K2 = 0, solved without cancellation:
    the larger-magnitude root from the formula, the other from the product of roots.
    """
    (a, b), (_, d) = mass
    k1, k2 = stiffness[0, 0], stiffness[1, 1]
    qa, qb, qc = a * d - b * b, -(k1 * d + k2 * a), k1 * k2
    big = -(qb + math.copysign(math.sqrt(qb * qb - 4.0 * qa * qc), qb)) / 2.0
    return np.sort([big / qa, qc / big])


ROBOTS = {
    "default": default_robot,
    "offset-cm": lambda: default_robot().replace(**OFFSET_ROBOT_CHANGES),
    "inverted": inverted_robot,
}


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("alpha_deg", [2.0, 45.0, 100.0])
def test_linearisation_is_the_double_pendulum(name, alpha_deg):
    robot, alpha = ROBOTS[name](), alpha_deg * DEG
    expected_mass, expected_stiffness = closed_form_matrices(robot, alpha)
    system = linearise(robot, alpha)
    np.testing.assert_allclose(system.mass, expected_mass, rtol=1e-12)
    np.testing.assert_allclose(np.diag(system.stiffness), np.diag(expected_stiffness), rtol=1e-10)
    # Off the diagonal K is zero: the potential has no theta-psi cross term.
    assert abs(system.stiffness[0, 1]) < 1e-10 * abs(system.stiffness[0, 0])
    # The default robot has no damping, and the rates enter only quadratically.
    np.testing.assert_allclose(system.damping, 0.0, atol=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("alpha_deg", [2.0, 45.0, 100.0])
def test_omega_squared_are_the_roots_of_the_characteristic_quadratic(name, alpha_deg):
    robot, alpha = ROBOTS[name](), alpha_deg * DEG
    modes = linear_modes(robot, alpha)
    expected = quadratic_roots(*closed_form_matrices(robot, alpha))
    np.testing.assert_allclose(modes.omega_squared, expected, rtol=1e-10)
    stable = expected > 0
    np.testing.assert_allclose(modes.frequencies[stable], np.sqrt(expected[stable]) / (2 * math.pi),
                               rtol=1e-10)


@pytest.mark.parametrize("alpha_deg", [2.0, 100.0])
def test_mode_shapes_solve_the_eigenproblem_and_are_normalised(alpha_deg):
    modes = linear_modes(default_robot(), alpha_deg * DEG)
    for i in range(2):
        shape = modes.shapes[:, i]
        residual = (modes.stiffness - modes.omega_squared[i] * modes.mass) @ shape
        assert np.max(np.abs(residual)) < 1e-9 * np.max(np.abs(modes.stiffness))
        assert np.max(np.abs(shape)) == 1.0
        assert shape[np.argmax(np.abs(shape))] == 1.0
    # The two shapes are orthogonal in the mass metric.
    cross = modes.shapes[:, 0] @ modes.mass @ modes.shapes[:, 1]
    assert abs(cross) < 1e-10 * np.max(modes.modal_masses())


def test_default_robot_modes_are_a_cable_swing_and_a_body_rocking():
    """The slow mode swings cable and body together; the fast one rocks the body against it."""
    for alpha_deg in (2.0, 100.0):
        modes = linear_modes(default_robot(), alpha_deg * DEG)
        assert modes.labels == ("cable, in-phase", "body, anti-phase")
        assert np.all(modes.stable) and np.all(modes.growth_rates == 0.0)
        assert modes.cable_share[0] > 0.8 and modes.cable_share[1] < 0.2


def test_point_mass_double_pendulum_limit():
    """Hook m1 on l1 = l and the whole body as a point m2 at l2 = r: the textbook formula.

    The platform's centre of mass is put at r and every inertia made negligible; what
    remains of I_cm (the arms' tiny masses and inertias) bounds the agreement.
    """
    m1, m2_platform, l1, l2 = 3.0, 100.0, 5.0, 0.7
    robot = default_robot().replace(**{
        "cable.hook_mass": m1, "cable.length": l1,
        "platform.mass": m2_platform, "platform.inertia": 1e-9, "platform.cm_depth": l2,
        "arms.mass": 1e-9, "arms.inertia": 1e-12,
    })
    alpha = 100.0 * DEG
    m2 = mass_properties.body_mass(robot)
    l2 = mass_properties.hook_to_centre_of_mass(robot, alpha)
    i_cm = mass_properties.inertia_about_centre_of_mass(robot, alpha, alpha)
    # In the fast mode the hook recoils, so the body's point mass swings with the
    # reduced mass m1 m2 / (m1 + m2): I_cm relative to that inertia bounds the error.
    residual = i_cm / (m1 * m2 / (m1 + m2) * l2**2)
    assert residual < 1e-8  # the limit is really reached
    g = robot.gravity
    total = m1 + m2
    root = math.sqrt(total * (total * (l1 + l2) ** 2 - 4 * m1 * l1 * l2))
    expected = g / (2 * m1 * l1 * l2) * np.array([total * (l1 + l2) - root, total * (l1 + l2) + root])
    modes = linear_modes(robot, alpha)
    np.testing.assert_allclose(modes.omega_squared, expected, rtol=10 * residual)
    # The same robot with a real platform inertia is outside that tolerance: the
    # comparison can tell.
    heavier = linear_modes(robot.replace(**{"platform.inertia": 1e-3}), alpha)
    assert abs(heavier.omega_squared[1] / expected[1] - 1) > 10 * residual


def zero_crossing_period(time: np.ndarray, signal: np.ndarray) -> float:
    """Mean period from the zero crossings, located by linear interpolation, s.

    Near a zero the signal of a sinusoid is nearly straight, so the interpolation
    error is of third order in the sample spacing.
    """
    index = np.flatnonzero(np.sign(signal[:-1]) * np.sign(signal[1:]) < 0)
    t0, t1, s0, s1 = time[index], time[index + 1], signal[index], signal[index + 1]
    crossings = t0 - s0 * (t1 - t0) / (s1 - s0)
    return 2.0 * (crossings[-1] - crossings[0]) / (len(crossings) - 1)


@pytest.mark.parametrize("alpha_deg", [2.0, 100.0])
@pytest.mark.parametrize("mode", [0, 1])
def test_small_swing_of_the_nonlinear_model_has_the_modal_period(alpha_deg, mode):
    robot, alpha = default_robot(), alpha_deg * DEG
    modes = linear_modes(robot, alpha)
    theta0, psi0 = 0.1 * DEG * modes.shapes[:, mode]
    period = modes.periods[mode]
    result = simulate(robot, theta0=theta0, psi0=psi0, arms="fixed", alpha0=alpha,
                      duration=12.5 * period, sample_rate=1000.0)
    assert not result.events
    measured = zero_crossing_period(result.time, result["psi"])
    assert measured == pytest.approx(period, rel=1e-3)
    # Started on one mode shape, the motion stays on it: theta / psi keeps the shape's ratio.
    peak = np.argmax(np.abs(result["psi"]))
    ratio = modes.shapes[0, mode] / modes.shapes[1, mode]
    assert result["theta"][peak] / result["psi"][peak] == pytest.approx(ratio, rel=1e-2, abs=1e-3)


def test_inverted_body_has_an_unstable_mode():
    robot = inverted_robot()
    sign_change = mass_properties.sign_change_angle(robot)
    assert sign_change is not None and 2.0 * DEG < sign_change < robot.arms.stop_angle
    alpha = 2.0 * DEG
    assert mass_properties.hook_to_centre_of_mass(robot, alpha) < 0
    modes = linear_modes(robot, alpha)
    assert modes.omega_squared[0] < 0 < modes.omega_squared[1]
    assert list(modes.stable) == [False, True]
    assert math.isnan(modes.frequencies[0]) and modes.frequencies[1] > 0
    assert modes.growth_rates[0] == pytest.approx(math.sqrt(-modes.omega_squared[0]), rel=1e-15)
    assert modes.growth_rates[1] == 0.0
    assert modes.dominant[0] == "body"
    # Past the sign change the body hangs again.
    assert np.all(linear_modes(robot, robot.arms.stop_angle).stable)


def test_nonlinear_model_leaves_the_inverted_equilibrium_at_the_growth_rate():
    """From rest on the unstable shape, x(t) = x0 cosh(sigma t) while the motion is small."""
    robot, alpha = inverted_robot(), 2.0 * DEG
    modes = linear_modes(robot, alpha)
    sigma, shape = modes.growth_rates[0], modes.shapes[:, 0]
    amplitude = 1e-6  # rad; grows 100-fold below, staying linear to about 1e-8
    duration = math.acosh(100.0) / sigma
    result = simulate(robot, theta0=amplitude * shape[0], psi0=amplitude * shape[1], arms="fixed",
                      alpha0=alpha, duration=duration, sample_rate=2000.0)
    expected = amplitude * shape[1] * np.cosh(sigma * result.time)
    np.testing.assert_allclose(result["psi"], expected, rtol=1e-4)


def test_modes_along_opening_dataset():
    robot = default_robot()
    alphas = np.deg2rad([2.0, 30.0, 60.0, 100.0])
    data = modes_along_opening(robot, alphas)
    assert dict(data.sizes) == {"alpha": 4, "mode": 2}
    assert data["frequency"].attrs["units"] == "Hz"
    assert data["omega_squared"].attrs["units"] == "rad^2/s^2"
    assert data["r"].attrs["units"] == "m" and data["alpha"].attrs["units"] == "rad"
    np.testing.assert_allclose(data["r"], mass_properties.hook_to_centre_of_mass(robot, alphas), rtol=1e-15)
    np.testing.assert_allclose(data["alpha_deg"], [2.0, 30.0, 60.0, 100.0])
    for k, alpha in enumerate(alphas):
        modes = linear_modes(robot, alpha)
        np.testing.assert_array_equal(data["frequency"][k], modes.frequencies)
        np.testing.assert_array_equal(data["shape_theta"][k], modes.shapes[0])
        np.testing.assert_array_equal(data["shape_psi"][k], modes.shapes[1])
        assert tuple(data["label"][k].values) == modes.labels


def test_inverted_robot_along_the_opening_turns_stable_past_the_sign_change():
    robot = inverted_robot()
    data = modes_along_opening(robot, np.deg2rad(np.linspace(2.0, 100.0, 50)))
    unstable = data["omega_squared"].sel(mode=0) < 0
    np.testing.assert_array_equal(unstable, data["r"] < 0)
    assert np.all(np.isnan(data["frequency"].sel(mode=0)[unstable]))
    assert np.all(data["growth_rate"].sel(mode=0)[unstable] > 0)
    assert np.all(data["omega_squared"].sel(mode=1) > 0)


def test_modes_against_cable_length():
    robot = default_robot()
    lengths = np.arange(1.0, 11.0)
    alpha = 100.0 * DEG
    data = modes_against_cable_length(robot, lengths, alpha)
    assert dict(data.sizes) == {"cable_length": 10, "mode": 2}
    assert data["cable_length"].attrs["units"] == "m"
    assert float(data["alpha"]) == alpha
    at_five = linear_modes(robot, alpha)  # the default cable is 5 m
    np.testing.assert_allclose(data["frequency"].sel(cable_length=5.0), at_five.frequencies, rtol=1e-14)
    # Both frequencies fall as the cable lengthens ...
    assert np.all(np.diff(data["frequency"], axis=0) < 0)
    # Interlacing (Rayleigh quotients on the subspaces psi = 0 and theta = 0): the slow
    # mode lies below both the cable's simple pendulum sqrt(g / l) and the body rocking
    # on a hook held still, sqrt(M g r / I_hook); the fast mode lies above both.
    simple = np.sqrt(robot.gravity / lengths) / (2 * math.pi)
    big_m = mass_properties.body_mass(robot)
    r = mass_properties.hook_to_centre_of_mass(robot, alpha)
    i_hook = mass_properties.inertia_about_hook(robot, alpha, alpha)
    rocking = math.sqrt(big_m * robot.gravity * r / i_hook) / (2 * math.pi)
    slow, fast = data["frequency"].sel(mode=0).values, data["frequency"].sel(mode=1).values
    assert np.all(slow < np.minimum(simple, rocking)) and np.all(fast > np.maximum(simple, rocking))
    # A longer cable decouples them: the slow mode approaches the simple pendulum
    # (27 % below it at 1 m, 3 % at 10 m, where the body adds about r / 2 l).
    deviation = np.abs(slow / simple - 1)
    assert np.all(np.diff(deviation) < 0) and deviation[-1] < 0.04


def test_bad_inputs_are_reported():
    with pytest.raises(ValueError, match="model"):
        linear_modes(default_robot(), 1.0, model="nope")
    with pytest.raises(ValueError, match="alphas"):
        modes_along_opening(default_robot(), [])
    with pytest.raises(ValueError, match="alpha"):
        linear_modes(default_robot(), math.nan)
