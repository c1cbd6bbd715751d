"""The Poincaré section at the cable's turning points: accuracy, impacts and normal modes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import eigh

from siro.analysis.poincare import poincare_section
from siro.description import default_robot
from siro.description.mass_properties import body_mass, hook_to_centre_of_mass
from siro.model.equations import RIGID_BODY, mass_and_forcing
from siro.model.parameters import parameter_vector
from siro.simulation import Event, simulate
from siro.simulation.result import STATE_NAMES, energies


@pytest.fixture(scope="module")
def robot():
    return default_robot()


@pytest.fixture(scope="module")
def template(robot):
    """A real result whose histories the synthetic tests replace (fixed arms: after = start)."""
    return simulate(robot, arms="fixed", duration=0.1, sample_rate=100.0)


def synthetic(template, time, theta, theta_dot, psi=None, psi_dot=None, events=()):
    states = np.zeros((time.size, 8))
    states[:, 0], states[:, 4] = theta, theta_dot
    if psi is not None:
        states[:, 1], states[:, 5] = psi, psi_dot
    return dataclasses.replace(template, time=time, states=states, events=tuple(events))


def state(theta: float, theta_dot: float) -> dict[str, float]:
    values = dict.fromkeys(STATE_NAMES, 0.0)
    values.update(theta=theta, theta_dot=theta_dot)
    return values


@pytest.mark.parametrize("rate", [10.0, 20.0])
def test_crossings_meet_the_documented_hermite_accuracy(template, rate):
    omega, nu, shift = 1.4, 2.9, 0.123
    time = np.arange(0.0, 30.0, 1.0 / rate)
    theta = 0.05 * np.cos(omega * (time - shift))
    psi = 0.2 * np.sin(nu * time + 0.4)
    section = poincare_section(synthetic(
        template, time, theta, -0.05 * omega * np.sin(omega * (time - shift)),
        psi, 0.2 * nu * np.cos(nu * time + 0.4)))
    exact = shift + 2.0 * math.pi / omega * np.arange(section.time.size)
    assert section.time.size == 7  # maxima at 0.123 s and every 4.49 s after
    h = 1.0 / rate
    # The documented estimate; measured errors reach 99 % of it at 10 Hz, hence 1.2.
    time_bound = 1.2 * math.sqrt(3.0) / 216.0 * omega**2 * h**3
    np.testing.assert_allclose(section.time, exact, rtol=0, atol=time_bound)
    np.testing.assert_allclose(section.theta, 0.05, rtol=1e-6)
    psi_exact = 0.2 * np.sin(nu * exact + 0.4)
    psi_dot_exact = 0.2 * nu * np.cos(nu * exact + 0.4)
    # Interpolation error plus the state's change over the time error.
    np.testing.assert_allclose(section.psi, psi_exact, rtol=0,
                               atol=0.2 * nu**4 * h**4 / 384 + 0.2 * nu * time_bound)
    np.testing.assert_allclose(section.psi_dot, psi_dot_exact, rtol=0,
                               atol=math.sqrt(3.0) / 216.0 * h**3 * 0.2 * nu**4 + 0.2 * nu**2 * time_bound)


def test_an_impact_inside_a_bracket_is_spliced_in(template):
    # theta = -(t - 1)^2 until an impact at 0.75 s sets theta_dot from 0.5 to 0.04 rad/s;
    # then theta_dot = 0.04 - 2 (t - 0.75): a maximum at 0.77 s, inside the 10 Hz bracket
    # [0.7, 0.8] that holds the impact.
    time = np.round(np.arange(0.0, 1.2, 0.1), 12)
    impact = 0.75
    theta_impact = -(impact - 1.0) ** 2
    after = time >= impact
    theta = np.where(after, theta_impact + 0.04 * (time - impact) - (time - impact) ** 2, -(time - 1.0) ** 2)
    theta_dot = np.where(after, 0.04 - 2.0 * (time - impact), -2.0 * (time - 1.0))
    event = Event(impact, "stop_hit", 1, "shoulder", state(theta_impact, 0.5), state(theta_impact, 0.04), 0.0)
    section = poincare_section(synthetic(template, time, theta, theta_dot, events=[event]))
    # Exact: the piece after the impact is a quadratic, which the cubic reproduces.
    np.testing.assert_allclose(section.time, [0.77], rtol=0, atol=1e-12)
    np.testing.assert_allclose(section.theta, [theta_impact + 0.04 * 0.02 - 0.02**2], rtol=0, atol=1e-12)
    # Without the event's states the cubic spans the kink and misses by milliseconds.
    blind = poincare_section(synthetic(template, time, theta, theta_dot))
    assert abs(blind.time[0] - 0.77) > 1e-3


def test_an_impact_that_flips_theta_dot_is_no_crossing(template):
    # theta_dot jumps from +0.2 to -0.3 rad/s at 1.25 s: theta has a kinked maximum there,
    # but no state of the run has theta_dot = 0, so nothing lies on the section.
    time = np.round(np.arange(0.0, 2.0, 0.1), 12)
    impact, peak = 1.25, 0.1
    theta = np.where(time < impact, peak + 0.2 * (time - impact), peak - 0.3 * (time - impact))
    theta_dot = np.where(time < impact, 0.2, -0.3)
    event = Event(impact, "stop_hit", 1, "shoulder", state(peak, 0.2), state(peak, -0.3), 0.0)
    section = poincare_section(synthetic(template, time, theta, theta_dot, events=[event]))
    assert section.time.size == 0


@pytest.fixture(scope="module")
def opened(robot):
    """The study's theta0 = 2.5 deg case in free space: independent arms, rigid stops, both locked by 1.5 s."""
    return simulate(robot, theta0=math.radians(2.5), duration=20.0, sample_rate=100.0, wall=False)


def test_default_after_is_the_later_opening(robot, opened):
    section = poincare_section(opened)
    assert section.after == max(opened.opening_times().values())
    assert section.time.size > 0 and np.all(section.time >= section.after)
    assert np.all(np.diff(section.time) > 0)
    everything = poincare_section(opened, after=0.0)
    assert everything.time.size >= section.time.size
    with pytest.raises(ValueError, match="did not both open"):
        poincare_section(simulate(robot, theta0=0.01, duration=0.5, sample_rate=100.0))


def test_every_point_of_an_opened_run_lies_on_its_energy_surface(robot, opened):
    # The later arm's shoulder impact, the default `after`, flips theta_dot from +0.16 to
    # -0.04 rad/s. Once both arms are locked the run is conservative, so every state with
    # theta_dot = 0 on the section has the run's energy; the jump's state, taken with
    # theta_dot = 0, would be 0.5 (m_h + M) l^2 theta_dot^2 ~ 3.7 J short.
    last = max((e for e in opened.events if e.kind == "stop_hit"), key=lambda e: e.time)
    assert last.state_before["theta_dot"] > 0.0 > last.state_after["theta_dot"]
    section = poincare_section(opened)
    assert section.time[0] > last.time
    stop = robot.arms.stop_angle
    states = np.zeros((section.time.size, 8))
    states[:, 0], states[:, 1], states[:, 2:4], states[:, 5] = section.theta, section.psi, stop, section.psi_dot
    energy = energies(RIGID_BODY, states, parameter_vector(robot))
    run_energy = opened.energy[opened.time > last.time]
    assert np.ptp(run_energy) < 1e-6  # J: the integrator conserves it far below the test's tolerance
    # Hermite error at 100 Hz: psi_dot within ~1e-7 rad/s, a few 1e-5 J at most.
    np.testing.assert_allclose(energy, run_energy.mean(), rtol=0, atol=1e-3)


def normal_modes(robot):
    """Frequencies (rad/s) and M0-orthonormal mode shapes of the opened robot's small swing.

    K v = omega^2 M0 v with M0 the (theta, psi) block of the mass matrix at rest with the
    arms on the shoulder stops and K = diag((m_h + M) g l, M g r) the potential's Hessian.
    """
    stop = robot.arms.stop_angle
    mass, _ = mass_and_forcing(RIGID_BODY, np.array([0.0, 0.0, stop, stop]), np.zeros(4),
                               parameter_vector(robot))
    m0 = mass[:2, :2]
    body = body_mass(robot)
    stiffness = np.diag([(robot.cable.hook_mass + body) * robot.gravity * robot.cable.length,
                         body * robot.gravity * hook_to_centre_of_mass(robot, stop)])
    squared, shapes = eigh(stiffness, m0)
    return np.sqrt(squared), shapes, m0


@pytest.mark.parametrize("mode", [0, 1])
def test_a_single_normal_mode_collapses_to_one_point(robot, mode):
    omegas, shapes, _ = normal_modes(robot)
    shape = shapes[:, mode] / shapes[0, mode]  # theta amplitude 1 ...
    theta0, psi0 = 1e-3 * shape  # ... scaled to 1 mrad: nonlinear terms ~1e-7 relative
    result = simulate(robot, theta0=theta0, psi0=psi0, alpha0=robot.arms.stop_angle, arms="fixed",
                      duration=60.0, sample_rate=100.0)
    section = poincare_section(result)
    period = 2.0 * math.pi / omegas[mode]
    assert section.time.size == pytest.approx(60.0 / period, abs=1)
    np.testing.assert_allclose(section.return_times(), period, rtol=1e-4)
    np.testing.assert_allclose(section.time, period * np.arange(1, section.time.size + 1), rtol=1e-4)
    # One point: theta back at its amplitude, psi at its (in- or anti-phase) amplitude,
    # psi at rest with it.
    np.testing.assert_allclose(section.theta, theta0, rtol=1e-4)
    np.testing.assert_allclose(section.psi, psi0, rtol=1e-4)
    np.testing.assert_allclose(section.psi_dot, 0.0, atol=1e-4 * omegas[mode] * abs(psi0))


def test_two_modes_lie_on_the_invariant_torus(robot):
    # A mix of both modes is quasi-periodic: the section is a closed curve on which each
    # mode's amplitude eta^2 + (eta_dot / omega)^2 stays what it was at the start.
    omegas, shapes, m0 = normal_modes(robot)
    q0 = 1e-3 * shapes[:, 0] / shapes[0, 0] + 0.5e-3 * shapes[:, 1] / abs(shapes[0, 1])
    result = simulate(robot, theta0=q0[0], psi0=q0[1], alpha0=robot.arms.stop_angle, arms="fixed",
                      duration=100.0, sample_rate=100.0)
    section = poincare_section(result)
    assert section.time.size > 15
    q = np.vstack([section.theta, section.psi])
    q_dot = np.vstack([np.zeros_like(section.psi_dot), section.psi_dot])
    eta, eta_dot = shapes.T @ m0 @ q, shapes.T @ m0 @ q_dot
    amplitudes = np.sqrt(eta**2 + (eta_dot / omegas[:, None]) ** 2)
    start = np.abs(shapes.T @ m0 @ q0)
    np.testing.assert_allclose(amplitudes, start[:, None] * np.ones_like(amplitudes), rtol=1e-3)
    # ... and it is a curve, not a point: the body's phase moves from crossing to crossing.
    assert np.ptp(section.psi) > 0.3 * start[1] * abs(shapes[1, 1])
