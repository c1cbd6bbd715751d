"""The largest-Lyapunov estimator on systems whose exponent is known, and on the robot."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from siro.analysis.lyapunov import largest_lyapunov, largest_lyapunov_map
from siro.analysis.swing_lyapunov import (
    swing_advance,
    swing_lyapunov,
    swing_norm_weights,
)
from siro.description import default_robot
from siro.simulation import simulate


def linear_flow(matrix: np.ndarray, interval: float):
    """``advance`` of ``x' = A x``: the exact propagator ``expm(A dt)``, cached for one dt."""
    propagator = expm(matrix * interval)

    def advance(x: np.ndarray, dt: float) -> np.ndarray:
        assert dt == interval
        return propagator @ x

    return advance


def test_logistic_map_has_exponent_ln2():
    # x -> 4x(1-x) is conjugate to the tent map: lambda = ln 2 exactly, per iteration.
    estimate = largest_lyapunov_map(lambda x: 4.0 * x * (1.0 - x), 0.3, n_iterations=50_000, transient=100)
    assert estimate.discrete
    assert estimate.running.shape == (50_000,)
    assert estimate.exponent == pytest.approx(math.log(2.0), rel=0.02)
    # The spread is an honest error bar: small, and the error within a few of it.
    assert 0.0 < estimate.spread < 0.01
    assert abs(estimate.exponent - math.log(2.0)) < 4.0 * estimate.spread + 1e-3


def test_the_discrete_flag_is_the_same_loop_as_the_map_adapter():
    logistic = lambda x: 4.0 * x * (1.0 - x)
    direct = largest_lyapunov(lambda x, dt: logistic(x), [0.3], interval=2, n_intervals=500, discrete=True)
    adapted = largest_lyapunov_map(logistic, 0.3, n_iterations=1000, iterations_per_interval=2)
    np.testing.assert_array_equal(direct.local, adapted.local)
    assert direct.elapsed[-1] == 1000.0


def test_linear_flow_has_the_largest_eigenvalue():
    # Eigenvalues 0.3 and -0.5; A is not normal, so the perturbation has to align first.
    matrix = np.array([[0.3, 1.0], [0.0, -0.5]])
    interval = 1.0
    # The reference sits at the origin: a linear flow's separation obeys the same law
    # anywhere, and a growing reference would swamp a 1e-8 separation in round-off.
    estimate = largest_lyapunov(linear_flow(matrix, interval), np.zeros(2), interval=interval,
                                n_intervals=200, transient=20)
    assert estimate.exponent == pytest.approx(0.3, rel=0.01)
    assert estimate.running.shape == (200,)
    np.testing.assert_allclose(estimate.elapsed, np.arange(1, 201) * interval)


def test_harmonic_oscillator_has_exponent_zero():
    # x'' = -4 x in (x, x'), measured unweighted: the norm oscillates by up to a factor
    # omega = 2 but does not grow, so lambda -> 0 like ln(2) / T.
    matrix = np.array([[0.0, 1.0], [-4.0, 0.0]])
    estimate = largest_lyapunov(linear_flow(matrix, 0.3), np.array([1.0, 0.0]), interval=0.3,
                                n_intervals=1000)
    assert abs(estimate.exponent) < 0.02
    # ... and the local rates really do swing both ways (the test is not vacuous).
    assert estimate.local.max() > 0.5 and estimate.local.min() < -0.5


def test_zero_weight_components_are_slaved_to_the_reference():
    # The unmeasured y grows at 1/s and would feed x at 1/s too; reset to the reference
    # at every renormalisation it carries no perturbation, leaving x's own 0.1/s.
    matrix = np.array([[0.1, 1.0], [0.0, 1.0]])
    slaved = largest_lyapunov(linear_flow(matrix, 0.5), np.zeros(2), interval=0.5, n_intervals=100,
                              norm_weights=[1.0, 0.0])
    assert slaved.exponent == pytest.approx(0.1, rel=1e-9)
    free = largest_lyapunov(linear_flow(matrix, 0.5), np.zeros(2), interval=0.5, n_intervals=100)
    assert free.exponent == pytest.approx(1.0, rel=0.05)


def test_estimate_is_immutable():
    estimate = largest_lyapunov_map(lambda x: 4.0 * x * (1.0 - x), 0.3, n_iterations=100)
    with pytest.raises(ValueError):
        estimate.running[0] = 0.0
    with pytest.raises(AttributeError):
        estimate.exponent = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("bad, match", [
    ({"perturbation": 0.0}, "perturbation"),
    ({"interval": -1.0}, "interval"),
    ({"n_intervals": 0}, "n_intervals"),
    ({"transient": -1}, "transient"),
    ({"norm_weights": [1.0, -1.0]}, "norm_weights"),
    ({"norm_weights": [0.0, 0.0]}, "norm_weights"),
    ({"norm_weights": [1.0]}, "norm_weights"),
    ({"direction": [0.0, 0.0]}, "direction"),
])
def test_invalid_arguments_are_named(bad, match):
    arguments = {"interval": 1.0, "n_intervals": 3, **bad}
    with pytest.raises(ValueError, match=match):
        largest_lyapunov(lambda x, dt: x, np.zeros(2), **arguments)


def test_a_map_needs_whole_intervals_and_a_merge_is_reported():
    with pytest.raises(ValueError, match="whole number"):
        largest_lyapunov(lambda x, dt: x, [0.0], interval=1.5, n_intervals=2, discrete=True)
    with pytest.raises(FloatingPointError, match="merged"):
        largest_lyapunov_map(lambda x: 0.0 * x, 0.3, n_iterations=5)


@pytest.fixture(scope="module")
def robot():
    return default_robot()


def test_swing_weights_make_rates_into_angles(robot):
    omega = math.sqrt(robot.gravity / robot.cable.length)
    np.testing.assert_allclose(swing_norm_weights(robot), [1, 1, 0, 0, 1 / omega, 1 / omega, 0, 0])


def test_chained_restarts_follow_one_long_run(robot):
    # The wrapper's reference trajectory is a chain of restarts: it must be the motion,
    # opening, impacts and locking included.
    run = simulate(robot, theta0=math.radians(2.5), duration=10.0, sample_rate=2.0)
    advance = swing_advance(robot)
    state = run.states[0]
    for row in run.states[1:]:
        state = advance(state, 0.5)
        np.testing.assert_allclose(state, row, atol=1e-8)


def test_robot_at_rest_with_fixed_arms_is_not_chaotic(robot):
    # The reference stays at the equilibrium; the perturbation is a small linear
    # two-mode oscillation, so its weighted norm stays bounded: lambda ~ ln(ratio) / T.
    estimate = swing_lyapunov(robot, theta0=0.0, arms="fixed", duration=60.0)
    assert estimate.running.shape == (120,)
    assert estimate.elapsed[-1] == pytest.approx(60.0)
    assert abs(estimate.exponent) < 0.02


def test_chaotic_double_pendulum_has_a_positive_exponent(robot):
    # At high energy (body swung past horizontal) the fixed-arm double pendulum is
    # chaotic: the estimator must see it, or the small values above would mean nothing.
    estimate = swing_lyapunov(robot, theta0=math.radians(90.0), psi0=math.radians(170.0), arms="fixed",
                              duration=60.0, wall=False)
    assert estimate.exponent > 0.2
