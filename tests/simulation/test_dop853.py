"""The DOP853 building blocks on an ODE with a known solution."""

from __future__ import annotations

import numpy as np

from siro.simulation import dop853
from siro.simulation.regenerate_tableau import TABLEAU_PATH, tableau_source


def test_committed_tableau_matches_scipy():
    assert TABLEAU_PATH.read_text() == tableau_source(), "run python -m siro.simulation.regenerate_tableau"


def _oscillator(y: np.ndarray) -> np.ndarray:
    return np.array([y[1], -y[0]])


def _step(h: float):
    """One DOP853 step of y'' = -y from (1, 0): solution (cos t, -sin t)."""
    y = np.array([1.0, 0.0])
    k = np.zeros((dop853.N_STAGES_EXTENDED, 2))
    stage, y_new = np.empty(2), np.empty(2)
    k[0] = _oscillator(y)
    for s in range(1, dop853.N_STAGES):
        dop853.stage_state(k, s, h, y, stage)
        k[s] = _oscillator(stage)
    dop853.solution(k, h, y, y_new)
    k[dop853.N_STAGES] = _oscillator(y_new)
    for s in range(dop853.N_STAGES + 1, dop853.N_STAGES_EXTENDED):
        dop853.stage_state(k, s, h, y, stage)
        k[s] = _oscillator(stage)
    return y, y_new, k


def _exact(t: float) -> np.ndarray:
    return np.array([np.cos(t), -np.sin(t)])


def test_step_is_eighth_order():
    errors = []
    for h in (0.8, 0.4):
        _, y_new, _ = _step(h)
        errors.append(np.abs(y_new - _exact(h)).max())
    # local error O(h^9): halving h divides it by about 2^9 = 512
    assert 300 < errors[0] / errors[1] < 900


def test_dense_output_is_seventh_order_and_exact_at_the_ends():
    errors = []
    for h in (0.8, 0.4):
        y, y_new, k = _step(h)
        coefficients = np.empty((7, 2))
        dop853.dense_coefficients(k, h, y, y_new, coefficients)
        assert np.array_equal(dop853.interpolate(coefficients, y, 0.0), y)
        np.testing.assert_allclose(dop853.interpolate(coefficients, y, 1.0), y_new, rtol=0, atol=1e-15)
        errors.append(np.abs(dop853.interpolate(coefficients, y, 0.37) - _exact(0.37 * h)).max())
    # interpolation error O(h^8): halving h divides it by about 2^8 = 256
    assert 120 < errors[0] / errors[1] < 600


def test_error_estimate_tracks_the_true_error_and_controls_the_step():
    y, y_new, k = _step(0.8)
    norm_large = dop853.error_norm(k, 0.8, y, y_new, 1e-10, 1e-12)
    y, y_new, k = _step(0.1)
    norm_small = dop853.error_norm(k, 0.1, y, y_new, 1e-10, 1e-12)
    assert norm_large > 1.0 > norm_small  # reject the big step, accept the small one
    assert dop853.step_factor(norm_large) < 1.0 < dop853.step_factor(norm_small)
    assert dop853.step_factor(0.0) == dop853.MAX_FACTOR
