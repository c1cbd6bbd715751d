"""The generated reduced equations are the full ones restricted to each arm mode's basis."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from siro.description import default_robot
from siro.model.equations import (
    ACCELERATION_ROW,
    ARM_MODES,
    FIXED,
    FORCING_ROW,
    MODEL_IDS,
    SYMMETRIC,
    constrained_accelerations,
    mass_and_forcing,
    reduced_equations,
    solve_active,
    structural_basis,
)
from siro.model.parameters import parameter_vector


def _state(arm_mode: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A random state of the arm mode: symmetric arms at one angle, fixed arms at rest."""
    q = rng.uniform(-1.0, 1.0, 4) + np.array([0.0, 0.0, 1.0, 1.0])
    qd = rng.uniform(-2.0, 2.0, 4)
    if arm_mode == SYMMETRIC:
        q[3], qd[3] = q[2], qd[2]
    if arm_mode == FIXED:
        qd[2:] = 0.0
    return q, qd


@pytest.mark.parametrize("model", MODEL_IDS.values())
@pytest.mark.parametrize("arm_mode", ARM_MODES.values())
def test_reduced_equations_are_the_projected_full_ones(model: int, arm_mode: int):
    rng = np.random.default_rng(7)
    p = parameter_vector(default_robot())
    basis = structural_basis(arm_mode)
    k = basis.shape[1]
    for _ in range(20):
        q, qd = _state(arm_mode, rng)
        mass, forcing = mass_and_forcing(model, q, qd, p)
        work = np.full((6, 4), np.nan)
        reduced_equations(model, arm_mode, np.concatenate([q, qd]), p, work)
        reduced_mass, reduced_forcing = work[:4], work[FORCING_ROW]
        expected_mass = basis.T @ mass @ basis
        upper = np.triu_indices(k)
        np.testing.assert_allclose(reduced_mass[:k, :k][upper], expected_mass[upper], rtol=1e-12,
                                   atol=1e-12 * np.abs(expected_mass).max())
        expected_forcing = basis.T @ forcing
        np.testing.assert_allclose(reduced_forcing[:k], expected_forcing, rtol=1e-12,
                                   atol=1e-12 * np.abs(expected_forcing).max())


@pytest.mark.parametrize("arm_mode", ARM_MODES.values())
def test_solve_active_holds_the_locked_coordinates_as_the_general_solve(arm_mode: int):
    rng = np.random.default_rng(11)
    p = parameter_vector(default_robot())
    basis = structural_basis(arm_mode)
    k = basis.shape[1]
    for active in itertools.product((True, False), repeat=k):
        active = np.array(active)
        q, qd = _state(arm_mode, rng)
        mass, forcing = mass_and_forcing(0, q, qd, p)
        qdd, residual = constrained_accelerations(mass, forcing, basis, active, np.zeros(k))
        work, held = np.empty((6, 4)), np.empty(4)
        reduced_equations(0, arm_mode, np.concatenate([q, qd]), p, work)
        solve_active(work, active, held)
        udd = work[ACCELERATION_ROW]
        np.testing.assert_allclose(basis @ udd[:k], qdd, rtol=1e-10, atol=1e-10 * max(1.0, np.abs(qdd).max()))
        assert np.all(udd[:k][~active] == 0.0) and np.all(held[:k][active] == 0.0)
        np.testing.assert_allclose(held[:k][~active], residual[~active], rtol=1e-10,
                                   atol=1e-10 * max(1.0, np.abs(residual).max()))
