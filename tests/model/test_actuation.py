"""The actuated model: Lagrange = Kane, held still it is the passive model, closed forms, energy."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from siro.description import default_robot, mass_properties
from siro.model import derivation
from siro.model.actuation import (
    LENGTH,
    ROBOT_FREE,
    X_P,
    accelerations,
    hook_locked_basis,
)
from siro.model.equations import (
    FIXED,
    INDEPENDENT,
    RIGID_BODY,
    mass_and_forcing,
    structural_basis,
)
from siro.model.generated import actuated
from siro.model.parameters import parameter_vector


@pytest.fixture(scope="module")
def lagrange() -> derivation.PlanarSystem:
    return derivation.rigid_body_lagrange(driven=True)


@pytest.fixture(scope="module")
def kane() -> derivation.PlanarSystem:
    return derivation.rigid_body_kane(driven=True)


def driven_accelerations(q, qd, driven, u, p):
    """The robot's four accelerations and the drives' two forces, x_p'' and l'' prescribed."""
    qdd, reaction = accelerations(q, qd, ROBOT_FREE, np.concatenate([np.zeros(4), driven]), u, p)
    assert np.all(qdd[4:] == driven)
    np.testing.assert_allclose(reaction[:4], 0.0, atol=1e-9)
    return qdd[:4], reaction[4:]


def _damped_robot():
    return default_robot().replace(**{"damping.pivot": 3.0, "damping.hook": 2.0, "damping.arms": 1.5,
                                      "platform.cm_depth": 0.45})


def test_lagrange_and_kane_agree_on_the_actuated_model(lagrange, kane):
    assert (lagrange.mass_matrix - kane.mass_matrix).applyfunc(sp.trigsimp) == sp.zeros(6, 6)
    q, qd = derivation.state_symbols(driven=True)
    inputs = list(derivation.input_symbols().values())
    params = list(derivation.parameter_symbols().values())
    f_lagrange = sp.lambdify([q, qd, inputs, params], lagrange.forcing)
    f_kane = sp.lambdify([q, qd, inputs, params], kane.forcing)
    rng = np.random.default_rng(4)
    for _ in range(10):
        args = rng.normal(size=6), rng.normal(size=6) * 2, rng.normal(size=4) * 50, rng.uniform(0.2, 3.0, 14)
        a, b = np.ravel(f_lagrange(*args)), np.ravel(f_kane(*args))
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(a).max())


def test_each_actuator_load_acts_on_its_own_coordinate_only(lagrange):
    """Opening torques on the arm angles, the tension against l, the trolley's force on x_p."""
    inputs = derivation.input_symbols()
    expected = {"tau1": 2, "tau2": 3, "trolley_force": X_P}
    for name, symbol in inputs.items():
        column = [sp.simplify(entry) for entry in lagrange.forcing.diff(symbol)]
        want = [0] * 6
        if name == "tension":
            want[LENGTH] = -1
        else:
            want[expected[name]] = 1
        assert column == want, name


def test_held_still_the_actuated_model_is_the_passive_one_symbolically(lagrange):
    passive = derivation.rigid_body_lagrange()
    q, qd = derivation.state_symbols(driven=True)
    still = {q[LENGTH]: derivation.parameter_symbols()["cable_length"], qd[X_P]: 0, qd[LENGTH]: 0,
             **{symbol: 0 for symbol in derivation.input_symbols().values()}}
    mass = lagrange.mass_matrix[:4, :4].subs(still)
    forcing = lagrange.forcing[:4, :].subs(still)
    assert (mass - passive.mass_matrix).applyfunc(sp.simplify) == sp.zeros(4, 4)
    assert (forcing - passive.forcing).applyfunc(sp.simplify) == sp.zeros(4, 1)
    assert sp.simplify(lagrange.energy.subs(still) - passive.energy) == 0


def test_held_still_the_generated_actuated_code_is_the_passive_code():
    robot = _damped_robot()
    p = parameter_vector(robot)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q4, qd4 = rng.normal(size=4), rng.normal(size=4)
        q = np.concatenate([q4, [rng.normal(), robot.cable.length]])
        qd = np.concatenate([qd4, [0.0, 0.0]])
        mass, forcing = mass_and_forcing(RIGID_BODY, q4, qd4, p)
        np.testing.assert_allclose(actuated.mass_matrix(q, p)[:4, :4], mass, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(actuated.forcing(q, qd, np.zeros(2), p)[:4], forcing, rtol=1e-12,
                                   atol=1e-11 * np.abs(forcing).max())
        qdd, _ = driven_accelerations(q, qd, np.zeros(2), np.zeros(2), p)
        np.testing.assert_allclose(qdd, np.linalg.solve(mass, forcing), rtol=1e-10, atol=1e-10)


def _hanging(robot, theta: float) -> tuple[np.ndarray, np.ndarray]:
    """The robot at rest, cable and body at ``theta``, both arms folded up along the body."""
    return np.array([theta, theta, 0.0, 0.0, 0.3, robot.cable.length]), np.zeros(6)


def test_an_accelerating_trolley_holds_the_robot_at_the_tilted_equilibrium():
    """Pivot accelerating at a: everything hangs along the effective gravity (-a, -g),
    at theta = psi = -atan(a/g), and stays; the trolley pulls m a, the cable m sqrt(g^2 + a^2).
    With the arms folded up along the body, every centre of mass is on the body axis."""
    robot = default_robot()
    p = parameter_vector(robot)
    mass = mass_properties.total_mass(robot)
    g = robot.gravity
    for a in (0.5, -1.2, 3.0):
        q, qd = _hanging(robot, -np.arctan2(a, g))
        qdd, drive = driven_accelerations(q, qd, np.array([a, 0.0]), np.zeros(2), p)
        np.testing.assert_allclose(qdd, 0.0, atol=1e-12)
        assert drive[0] == pytest.approx(mass * a, rel=1e-12)
        assert -drive[1] == pytest.approx(mass * np.hypot(g, a), rel=1e-12)


def test_a_winch_accelerating_the_hanging_robot_changes_the_tension_only():
    """Lowering at l'' = b (down): the robot falls at b, so the tension is m (g - b)."""
    robot = default_robot()
    p = parameter_vector(robot)
    mass = mass_properties.total_mass(robot)
    for b in (0.0, 0.4, -2.0):
        q, qd = _hanging(robot, 0.0)
        qd[LENGTH] = 0.7
        qdd, drive = driven_accelerations(q, qd, np.array([0.0, b]), np.zeros(2), p)
        np.testing.assert_allclose(qdd, 0.0, atol=1e-12)
        assert -drive[1] == pytest.approx(mass * (robot.gravity - b), rel=1e-12)
        assert drive[0] == pytest.approx(0.0, abs=1e-9)


def test_a_hinge_torque_opens_its_arm_and_the_body_takes_the_reaction():
    """At rest with gravity balanced by nothing else, the opening torque's share of alpha1''
    is (M^-1)[2, 2] tau and psi'' gets (M^-1)[1, 2] tau: the torque acts on alpha1 alone."""
    robot = default_robot()
    p = parameter_vector(robot)
    q, qd = _hanging(robot, 0.0)
    base, _ = driven_accelerations(q, qd, np.zeros(2), np.zeros(2), p)
    driven, _ = driven_accelerations(q, qd, np.zeros(2), np.array([40.0, 0.0]), p)
    inverse = np.linalg.inv(actuated.mass_matrix(q, p)[:4, :4])
    np.testing.assert_allclose(driven - base, inverse[:, 2] * 40.0, rtol=1e-12, atol=1e-14)
    assert driven[2] > base[2]


def test_energy_changes_by_the_work_of_the_actuators_and_the_damping():
    """E(t) - E(0) = integral of tau . alpha' + F_x x_p' + F_l l' - damping losses,
    along a run with every actuator moving smoothly and every joint damped."""
    robot = _damped_robot()
    p = parameter_vector(robot)
    c_pivot, c_hook, c_arm = robot.damping.pivot, robot.damping.hook, robot.damping.arms

    def driven(t: float) -> np.ndarray:
        return np.array([0.3 * np.sin(1.3 * t), -0.2 * np.cos(0.7 * t)])

    def torques(t: float) -> np.ndarray:
        return np.array([30.0 * np.sin(2.0 * t), -20.0 + 5.0 * t])

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        q, qd = y[:6], y[6:12]
        acc = driven(t)
        qdd, drive = driven_accelerations(q, qd, acc, torques(t), p)
        theta_dot, psi_dot, a1_dot, a2_dot = qd[:4]
        damping = (c_pivot * theta_dot**2 + c_hook * (psi_dot - theta_dot) ** 2
                   + c_arm * (a1_dot**2 + a2_dot**2))
        power = torques(t) @ qd[2:4] + drive @ qd[4:6] - damping
        return np.concatenate([qd, qdd, acc, [power]])

    q0 = np.array([0.05, -0.1, 0.2, 0.4, 0.0, robot.cable.length])
    qd0 = np.array([0.1, 0.0, 0.3, -0.2, 0.2, 0.1])
    # the state: q, q' (x_p' and l' integrated from the prescribed accelerations), the work
    solution = solve_ivp(rhs, (0.0, 3.0), np.concatenate([q0, qd0, [0.0]]), method="DOP853",
                         rtol=1e-11, atol=1e-12)
    y = solution.y[:, -1]
    energy0 = actuated.energy(q0, qd0, p)
    energy = actuated.energy(y[:6], y[6:12], p)
    work = y[12]
    assert abs(work) > 10.0  # the actuators did real work
    assert energy - energy0 == pytest.approx(work, rel=1e-8, abs=1e-8)


def test_the_locked_hook_with_fixed_arms_is_the_textbook_compound_pendulum():
    """psi = theta and arms fixed: one rigid body about the pivot, I_O = m_h l^2 + I_hook
    + M (l^2 + 2 l r), and small swings at omega^2 = g (m_h l + M (l + r)) / I_O."""
    robot = default_robot().replace(**{"platform.cm_depth": 0.4})
    p = parameter_vector(robot)
    m_h, l, g = robot.cable.hook_mass, robot.cable.length, robot.gravity
    body = mass_properties.body_mass(robot)
    basis = hook_locked_basis(structural_basis(FIXED))
    assert basis.shape == (4, 1)
    for alpha in np.deg2rad([2.0, 60.0, 100.0]):
        r = mass_properties.hook_to_centre_of_mass(robot, alpha)
        i_hook = mass_properties.inertia_about_hook(robot, alpha, alpha)
        i_pivot = m_h * l**2 + i_hook + body * (l**2 + 2 * l * r)
        q = np.array([0.0, 0.0, alpha, alpha])
        mass, _ = mass_and_forcing(RIGID_BODY, q, np.zeros(4), p)
        reduced_mass = (basis.T @ mass @ basis)[0, 0]
        assert reduced_mass == pytest.approx(i_pivot, rel=1e-12)
        # stiffness by a central difference of the gravity torque along the locked swing
        h = 1e-6
        torques = [(basis.T @ mass_and_forcing(RIGID_BODY, np.array([s, s, alpha, alpha]), np.zeros(4), p)[1])[0]
                   for s in (-h, h)]
        stiffness = -(torques[1] - torques[0]) / (2 * h)
        assert stiffness / reduced_mass == pytest.approx(g * (m_h * l + body * (l + r)) / i_pivot, rel=1e-8)


def test_the_locked_hook_keeps_the_arm_columns():
    basis = hook_locked_basis(structural_basis(INDEPENDENT))
    np.testing.assert_array_equal(basis, [[1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])


def test_the_passive_models_trolley_coupling_is_the_actuated_x_p_column():
    """What the engine adds for a moving hanging point: -x_p'' times this column."""
    from siro.model.generated import rigid_body

    robot = default_robot()
    p = parameter_vector(robot)
    rng = np.random.default_rng(6)
    out = np.empty(4)
    for _ in range(10):
        y = rng.normal(size=8)
        rigid_body.trolley_coupling(y, p, out)
        q = np.concatenate([y[:4], [0.0, robot.cable.length]])
        np.testing.assert_allclose(out, actuated.mass_matrix(q, p)[:4, X_P], rtol=1e-13, atol=1e-13)
