"""Independent derivation of the 4-DOF rigid-body equations, checked against the model code.

Written without ``sympy.physics.mechanics`` (which the model derivation uses): explicit
positions of the hook particle, the platform CM and the two arm CMs in terms of plain
symbols ``q = (theta, psi, alpha1, alpha2)``, velocities as Jacobian times ``q'``,
``T = sum 1/2 m |v|^2 + 1/2 I w^2``, ``V = sum m g y``, then Lagrange's equations

    d/dt dL/dq' - dL/dq = Q,   L = T - V,

rearranged as ``M(q) q'' = F(q, q')`` with ``M = d^2 L / dq' dq'`` and
``F = Q + dL/dq - (d/dq dL/dq') q'``.

Viscous damping (generalised forces Q):
* pivot torque -c_pivot theta' on the cable,
* hook joint torque -c_hook (psi' - theta') on the body, reaction +c_hook (psi' - theta')
  on the cable,
* arm hinges: -c_arm alpha_i' on alpha_i.

Conventions: x right, y up, gravity -y, O0 at the origin; O1 = l (sin th, -cos th);
body down d = (sin psi, -cos psi), up u = -d, lateral e = (cos psi, sin psi); platform
CM at O1 + c d; arm hinges at O1 + a d +/- b e; arm directions
w1 = cos(a1) u + sin(a1) e, w2 = cos(a2) u - sin(a2) e, arm CM at L/2 along w_i;
angular velocities psi' (platform), psi' - a1' (arm 1), psi' + a2' (arm 2).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from siro.model.generated import rigid_body

# parameter order of siro.model.parameters.PARAMETER_NAMES (the contract)
_NAMES = (
    "gravity",
    "cable_length",
    "hook_mass",
    "platform_mass",
    "platform_inertia",
    "hinge_depth",
    "hinge_offset",
    "cm_depth",
    "arm_mass",
    "arm_length",
    "arm_inertia",
    "pivot_damping",
    "hook_damping",
    "arm_damping",
)
P = sp.symbols(
    "g l m_h m_p I_p a b c m_a L I_a c_pivot c_hook c_arm",
    positive=True,
)
g, l, m_h, m_p, I_p, a, b, c, m_a, L, I_a, c_pivot, c_hook, c_arm = P
l_a = L / 2

Q = sp.symbols("theta psi alpha1 alpha2", real=True)
QD = sp.symbols("theta_d psi_d alpha1_d alpha2_d", real=True)
th, ps, a1, a2 = Q
thd, psd, a1d, a2d = QD

S, C = sp.sin, sp.cos


def _positions():
    d = sp.Matrix([S(ps), -C(ps)])
    u = -d
    e = sp.Matrix([C(ps), S(ps)])
    o1 = l * sp.Matrix([S(th), -C(th)])
    platform = o1 + c * d
    w1 = C(a1) * u + S(a1) * e
    w2 = C(a2) * u - S(a2) * e
    arm1 = o1 + a * d + b * e + l_a * w1
    arm2 = o1 + a * d - b * e + l_a * w2
    return o1, platform, arm1, arm2


def _derive():
    o1, platform, arm1, arm2 = _positions()
    q = sp.Matrix(Q)
    qd = sp.Matrix(QD)

    def velocity(pos):
        return pos.jacobian(q) * qd

    def half_m_v2(mass, pos):
        v = velocity(pos)
        return sp.Rational(1, 2) * mass * (v.T * v)[0, 0]

    omegas = [(I_p, psd), (I_a, psd - a1d), (I_a, psd + a2d)]
    T = half_m_v2(m_h, o1) + half_m_v2(m_p, platform) + half_m_v2(m_a, arm1) + half_m_v2(m_a, arm2)
    T += sum(sp.Rational(1, 2) * inertia * w**2 for inertia, w in omegas)
    V = g * (m_h * o1[1] + m_p * platform[1] + m_a * arm1[1] + m_a * arm2[1])
    lag = T - V

    gen_force = sp.Matrix(
        [
            -c_pivot * thd + c_hook * (psd - thd),
            -c_hook * (psd - thd),
            -c_arm * a1d,
            -c_arm * a2d,
        ]
    )
    momenta = sp.Matrix([sp.diff(lag, v) for v in QD])
    mass = momenta.jacobian(qd)
    dL_dq = sp.Matrix([sp.diff(lag, x) for x in Q])
    forcing = gen_force + dL_dq - momenta.jacobian(q) * qd
    return {
        "T": T,
        "V": V,
        "mass": mass.applyfunc(sp.expand),
        "forcing": forcing,
        "Q": gen_force,
    }


def _closed_form_mass():
    """The mass matrix written out by hand (see /work/scratch/errata_independent.md)."""
    m_tot = m_h + m_p + 2 * m_a
    s1, c1, s2, c2 = S(a1), C(a1), S(a2), C(a2)
    rel = th - ps
    Mtt = m_tot * l**2
    Mtp = l * (
        m_a * l_a * (s1 - s2) * S(rel) + (m_p * c + 2 * m_a * a - m_a * l_a * (c1 + c2)) * C(rel)
    )
    Mt1 = m_a * l * l_a * C(rel + a1)
    Mt2 = -m_a * l * l_a * C(rel - a2)
    Mpp = (
        I_p
        + 2 * I_a
        + m_p * c**2
        + 2 * m_a * (a**2 + b**2 + l_a**2)
        + 2 * m_a * l_a * (b * (s1 + s2) - a * (c1 + c2))
    )
    Mp1 = -I_a - m_a * l_a * (l_a + b * s1 - a * c1)
    Mp2 = I_a + m_a * l_a * (l_a + b * s2 - a * c2)
    M11 = I_a + m_a * l_a**2
    return sp.Matrix(
        [
            [Mtt, Mtp, Mt1, Mt2],
            [Mtp, Mpp, Mp1, Mp2],
            [Mt1, Mp1, M11, 0],
            [Mt2, Mp2, 0, M11],
        ]
    )


@pytest.fixture(scope="module")
def derived():
    return _derive()


@pytest.fixture(scope="module")
def numeric(derived):
    args = (Q, QD, P)
    mass_f = sp.lambdify(args, derived["mass"], modules="numpy", cse=True)
    forcing_f = sp.lambdify(args, derived["forcing"], modules="numpy", cse=True)
    energy_f = sp.lambdify(args, derived["T"] + derived["V"], modules="numpy", cse=True)
    qgen_f = sp.lambdify(args, derived["Q"], modules="numpy", cse=True)
    # dE/dq and dE/dq' for the power balance check
    E = derived["T"] + derived["V"]
    grad_q = sp.lambdify(args, sp.Matrix([sp.diff(E, x) for x in Q]), modules="numpy", cse=True)
    grad_qd = sp.lambdify(args, sp.Matrix([sp.diff(E, x) for x in QD]), modules="numpy", cse=True)

    def mass(q, qd, p):
        return np.asarray(mass_f(q, qd, p), dtype=float).reshape(4, 4)

    def forcing(q, qd, p):
        return np.asarray(forcing_f(q, qd, p), dtype=float).reshape(4)

    def energy(q, qd, p):
        return float(energy_f(q, qd, p))

    def vec(f):
        return lambda q, qd, p: np.asarray(f(q, qd, p), dtype=float).reshape(4)

    return {
        "mass": mass,
        "forcing": forcing,
        "energy": energy,
        "Q": vec(qgen_f),
        "dE_dq": vec(grad_q),
        "dE_dqd": vec(grad_qd),
    }


def random_parameters(rng: np.random.Generator) -> np.ndarray:
    """A random positive parameter vector in PARAMETER_NAMES order, cm_depth != hinge_depth."""
    values = {
        "gravity": rng.uniform(5.0, 15.0),
        "cable_length": rng.uniform(0.3, 3.0),
        "hook_mass": rng.uniform(0.1, 5.0),
        "platform_mass": rng.uniform(1.0, 20.0),
        "platform_inertia": rng.uniform(0.05, 2.0),
        "hinge_depth": rng.uniform(0.05, 0.6),
        "hinge_offset": rng.uniform(0.05, 0.5),
        "cm_depth": 0.0,
        "arm_mass": rng.uniform(0.2, 5.0),
        "arm_length": rng.uniform(0.2, 1.5),
        "arm_inertia": rng.uniform(0.01, 1.0),
        "pivot_damping": rng.uniform(0.01, 2.0),
        "hook_damping": rng.uniform(0.01, 2.0),
        "arm_damping": rng.uniform(0.01, 2.0),
    }
    if rng.random() < 0.5:  # platform CM below the hinges
        values["cm_depth"] = values["hinge_depth"] + rng.uniform(0.02, 0.3)
    else:  # platform CM between the hook and the hinges
        values["cm_depth"] = values["hinge_depth"] * rng.uniform(0.1, 0.8)
    assert abs(values["cm_depth"] - values["hinge_depth"]) > 1e-3
    return np.array([values[n] for n in _NAMES], dtype=np.float64)


def random_states(n: int = 20, seed: int = 20240611):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = rng.uniform(-np.pi, np.pi, 4)
        qd = rng.uniform(-3.0, 3.0, 4)
        out.append((q, qd, random_parameters(rng)))
    return out


STATES = random_states()


def _close(actual, expected, what):
    expected = np.asarray(expected, dtype=float)
    actual = np.asarray(actual, dtype=float)
    scale = max(float(np.max(np.abs(expected))), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=1e-10, atol=1e-10 * scale, err_msg=what)


# ---------------------------------------------------------------------------------
# Self-consistency of the derivation (no model code involved)
# ---------------------------------------------------------------------------------
def test_mass_matrix_closed_form(derived):
    diff = (derived["mass"] - _closed_form_mass()).applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
    assert diff == sp.zeros(4, 4), diff


def test_kinetic_energy_is_quadratic_form(derived):
    qd = sp.Matrix(QD)
    quad = sp.Rational(1, 2) * (qd.T * derived["mass"] * qd)[0, 0]
    assert sp.expand(quad - derived["T"]) == 0


def test_mass_matrix_symmetric_positive_definite(numeric):
    for q, qd, p in STATES:
        mm = numeric["mass"](q, qd, p)
        np.testing.assert_allclose(mm, mm.T, rtol=0, atol=1e-14 * np.abs(mm).max())
        assert np.all(np.linalg.eigvalsh(mm) > 0)


def test_power_balance(numeric):
    """dE/dt = q' . Q_damping along the motion q'' = M^-1 F: checks F against E."""
    for q, qd, p in STATES:
        qdd = np.linalg.solve(numeric["mass"](q, qd, p), numeric["forcing"](q, qd, p))
        dEdt = numeric["dE_dq"](q, qd, p) @ qd + numeric["dE_dqd"](q, qd, p) @ qdd
        dissipation = qd @ numeric["Q"](q, qd, p)
        th_d, ps_d, a1_d, a2_d = qd
        cp, ch, ca = p[11], p[12], p[13]
        expected = -cp * th_d**2 - ch * (ps_d - th_d) ** 2 - ca * (a1_d**2 + a2_d**2)
        assert dissipation == pytest.approx(expected, rel=1e-12)
        assert dEdt == pytest.approx(expected, rel=1e-9, abs=1e-9 * abs(numeric["dE_dqd"](q, qd, p) @ qdd))


def test_static_equilibrium_hanging_closed_arms(numeric):
    """theta = psi = 0, arms vertical, at rest: no generalised force (arms balanced upright)."""
    rng = np.random.default_rng(3)
    p = random_parameters(rng)
    f = numeric["forcing"](np.zeros(4), np.zeros(4), p)
    np.testing.assert_allclose(f, 0.0, atol=1e-12)


def test_gravity_opens_arms(numeric):
    """Arms tipped outward by a small angle at rest feel a positive (opening) force."""
    rng = np.random.default_rng(4)
    p = random_parameters(rng)
    q = np.array([0.0, 0.0, 0.1, 0.1])
    f = numeric["forcing"](q, np.zeros(4), p)
    m_arm, half_length = p[8], p[9] / 2
    expected = m_arm * p[0] * half_length * np.sin(0.1)
    assert f[2] == pytest.approx(expected, rel=1e-12)
    assert f[3] == pytest.approx(expected, rel=1e-12)


# ---------------------------------------------------------------------------------
# Comparison with the generated model code
# ---------------------------------------------------------------------------------
@pytest.mark.parametrize("index", range(len(STATES)))
def test_generated_mass_matrix_matches(numeric, index):
    q, qd, p = STATES[index]
    _close(rigid_body.mass_matrix(q.copy(), p.copy()), numeric["mass"](q, qd, p), f"mass matrix, state {index}")


@pytest.mark.parametrize("index", range(len(STATES)))
def test_generated_forcing_matches(numeric, index):
    q, qd, p = STATES[index]
    _close(rigid_body.forcing(q.copy(), qd.copy(), p.copy()), numeric["forcing"](q, qd, p), f"forcing, state {index}")


@pytest.mark.parametrize("index", range(len(STATES)))
def test_generated_energy_matches(numeric, index):
    q, qd, p = STATES[index]
    _close(rigid_body.energy(q.copy(), qd.copy(), p.copy()), numeric["energy"](q, qd, p), f"energy, state {index}")
