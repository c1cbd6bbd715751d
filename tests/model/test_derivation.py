"""The derivation: Lagrange = Kane, generated code up to date, reductions exact."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from siro.description import default_robot, mass_properties
from siro.model import codegen, derivation
from siro.model.equations import (
    FIXED,
    INDEPENDENT,
    PAPER_EQ6,
    RIGID_BODY,
    SYMMETRIC,
    constrained_accelerations,
    mass_and_forcing,
    structural_basis,
)
from siro.model.parameters import PARAMETER_NAMES, parameter_vector


@pytest.fixture(scope="module")
def lagrange() -> derivation.PlanarSystem:
    return derivation.rigid_body_lagrange()


@pytest.fixture(scope="module")
def kane() -> derivation.PlanarSystem:
    return derivation.rigid_body_kane()


def test_lagrange_and_kane_give_the_same_mass_matrix(lagrange, kane):
    difference = (lagrange.mass_matrix - kane.mass_matrix).applyfunc(sp.trigsimp)
    assert difference == sp.zeros(4, 4)


def test_lagrange_and_kane_give_the_same_forcing(lagrange, kane):
    q, qd = derivation.state_symbols()
    symbols = list(derivation.parameter_symbols().values())
    f_lagrange = sp.lambdify([q, qd, symbols], lagrange.forcing)
    f_kane = sp.lambdify([q, qd, symbols], kane.forcing)
    rng = np.random.default_rng(1)
    for _ in range(20):
        state, rates, params = rng.normal(size=4), rng.normal(size=4) * 3, rng.uniform(0.2, 3.0, 14)
        a, b = np.ravel(f_lagrange(state, rates, params)), np.ravel(f_kane(state, rates, params))
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(a).max())


def test_generated_code_is_up_to_date():
    """Regenerating from the derivation must reproduce the committed files byte for byte."""
    for file_name, source in codegen.generated_modules().items():
        committed = (codegen.GENERATED_DIR / file_name).read_text()
        assert committed == source, f"{file_name} is stale: run python -m siro.model.codegen"


def test_parameter_vector_follows_the_names():
    robot = default_robot()
    p = parameter_vector(robot)
    assert p.shape == (len(PARAMETER_NAMES),)
    assert p[PARAMETER_NAMES.index("hinge_offset")] == robot.platform.hinge_offset
    assert p[PARAMETER_NAMES.index("arm_inertia")] == robot.arms.inertia


def _reduced(model, arm_mode, q, qd, p):
    basis = structural_basis(arm_mode)
    mass, forcing = mass_and_forcing(model, q, qd, p)
    return basis.T @ mass @ basis, basis.T @ forcing


def test_fixed_arms_reduce_to_the_textbook_double_pendulum():
    """Point bob on a massless cable carrying a rigid body hinged at the bob.

    M = [[(m_h + M) l^2, M l r cos(theta - psi)], [., I_hook]] and
    f = -[(m_h + M) g l sin(theta) + M l r sin(theta - psi) psi'^2,
          M g r sin(psi) - M l r sin(theta - psi) theta'^2]
    with r and I_hook from the independent mass-properties code (symmetric arms,
    whose centre of mass lies on the body axis).
    """
    robot = default_robot().replace(**{"platform.cm_depth": 0.4})
    p = parameter_vector(robot)
    big_m = mass_properties.body_mass(robot)
    m_h, l, g = robot.cable.hook_mass, robot.cable.length, robot.gravity
    rng = np.random.default_rng(2)
    for alpha in np.deg2rad([2.0, 45.0, 100.0]):
        r = mass_properties.hook_to_centre_of_mass(robot, alpha)
        i_hook = mass_properties.inertia_about_hook(robot, alpha, alpha)
        theta, psi, theta_dot, psi_dot = rng.normal(size=4)
        q = np.array([theta, psi, alpha, alpha])
        qd = np.array([theta_dot, psi_dot, 0.0, 0.0])
        mass, forcing = _reduced(RIGID_BODY, FIXED, q, qd, p)
        c, s = np.cos(theta - psi), np.sin(theta - psi)
        expected_mass = np.array([[(m_h + big_m) * l**2, big_m * l * r * c], [big_m * l * r * c, i_hook]])
        expected_forcing = -np.array([
            (m_h + big_m) * g * l * np.sin(theta) + big_m * l * r * s * psi_dot**2,
            big_m * g * r * np.sin(psi) - big_m * l * r * s * theta_dot**2,
        ])
        np.testing.assert_allclose(mass, expected_mass, rtol=1e-12)
        np.testing.assert_allclose(forcing, expected_forcing, rtol=1e-11, atol=1e-9)


def test_paper_model_at_fixed_arms_differs_only_by_its_k2_error():
    """With c = a, eq (6) at fixed arms is the true double pendulum but with k2 = 2 b m_a l_a.

    So M_psi_psi is short by exactly 2 b m_a l_a sin(alpha) and everything else agrees.
    """
    robot = default_robot()
    p = parameter_vector(robot)
    b, m_a, l_a = robot.platform.hinge_offset, robot.arms.mass, robot.arms.length / 2
    rng = np.random.default_rng(3)
    for alpha in np.deg2rad([5.0, 60.0, 100.0]):
        q = np.array([*rng.normal(size=2), alpha, alpha])
        qd = np.array([*rng.normal(size=2), 0.0, 0.0])
        true_mass, true_forcing = _reduced(RIGID_BODY, FIXED, q, qd, p)
        paper_mass, paper_forcing = _reduced(PAPER_EQ6, FIXED, q, qd, p)
        shortfall = np.zeros((2, 2))
        shortfall[1, 1] = 2 * b * m_a * l_a * np.sin(alpha)
        np.testing.assert_allclose(true_mass - paper_mass, shortfall, atol=1e-10)
        np.testing.assert_allclose(paper_forcing, true_forcing, rtol=1e-12, atol=1e-10)


def test_paper_opening_inertia_vanishes_at_alpha_zero_unlike_the_rigid_bodies():
    robot = default_robot()
    p = parameter_vector(robot)
    q = np.zeros(4)
    paper_mass, _ = _reduced(PAPER_EQ6, SYMMETRIC, q, np.zeros(4), p)
    true_mass, _ = _reduced(RIGID_BODY, SYMMETRIC, q, np.zeros(4), p)
    hinge_inertia = robot.arms.inertia + robot.arms.mass * (robot.arms.length / 2) ** 2
    assert paper_mass[2, 2] == pytest.approx(0.0, abs=1e-12)
    assert true_mass[2, 2] == pytest.approx(2 * hinge_inertia, rel=1e-12)


def test_locked_coordinates_have_zero_acceleration_and_a_reaction():
    robot = default_robot()
    p = parameter_vector(robot)
    q = np.array([0.1, -0.2, 0.3, np.deg2rad(100.0)])
    qd = np.array([0.2, 0.1, 0.5, 0.0])
    mass, forcing = mass_and_forcing(RIGID_BODY, q, qd, p)
    active = np.array([True, True, True, False])
    qdd, residual = constrained_accelerations(mass, forcing, structural_basis(INDEPENDENT), active, np.zeros(4))
    assert qdd[3] == 0.0
    np.testing.assert_allclose(residual[:3], 0.0, atol=1e-10)
    # the reaction is what makes the full equations hold
    generalised = forcing.copy()
    generalised[3] += residual[3]
    np.testing.assert_allclose(mass @ qdd, generalised, rtol=1e-12, atol=1e-10)
