"""Independent audit of the printed equations (1)-(11) of the SIRO paper.

Dandan, Ananiev & Kalaykov, "Modeling and simulation of a silo cleaning robot", §3.

Every printed equation is transcribed here *exactly as printed*, errors included, and
checked with plain sympy against

* the Euler-Lagrange equations of the printed Lagrangian (6) (is (7)-(9) a correct
  consequence of (6)?), and
* the true mechanics of the rigid bodies (hook particle, platform, two uniform arms
  with their own inertia) in the project's conventions (is (1)-(6), (10), (11) right?).

Project conventions: x right, y up, gravity -y, O0 (cable pivot) at the origin.
``theta`` = cable angle from the downward vertical, O1 = l (sin theta, -cos theta).
``psi`` = body tilt (CCW), body unit vectors d = (sin psi, -cos psi) (down),
u = -d, e = (cos psi, sin psi).  Platform CM at O1 + c d; arm i hinged at
O1 + a d +/- b e with direction w1 = cos(a1) u + sin(a1) e, w2 = cos(a2) u - sin(a2) e,
arm CM at mid-length l_a = L/2 along w_i; arm angular velocities psi' - a1', psi' + a2'.

The paper writes ``alpha_2 = -alpha_1 = alpha`` with both of its angles measured in one
rotational sense; in the project's convention (each alpha positive outward) this is
``alpha1 = alpha2 = alpha`` and the map is alpha1_paper = -alpha1, alpha2_paper = alpha2.

Comparisons are exact: a residual is reduced to a canonical polynomial form (trig
functions expanded, sin^2 + cos^2 = 1 eliminated) and must be identically zero, or must
equal exactly the discrepancy stated in the test.
"""

from __future__ import annotations

import pytest
import sympy as sp

# ---------------------------------------------------------------------------------
# Symbols
# ---------------------------------------------------------------------------------
t = sp.Symbol("t")
# paper symbols (M, rho, m_b treated as independent in the algebraic (6)->(7)-(9) checks)
m, M, m_b, m_a, rho = sp.symbols("m M m_b m_a rho", positive=True)
l, l_a, a, b, g = sp.symbols("l l_a a b g", positive=True)
I0, k0, k2 = sp.symbols("I_0 k_0 k_2", positive=True)
k1 = sp.Symbol("k_1", real=True)  # negative in reality: k1 = -4 M rho^2 l_a^2
I_CM, r = sp.symbols("I_CM r", real=True)
# project (true-model) symbols
m_h, m_p, I_p, I_a, c = sp.symbols("m_h m_p I_p I_a c", positive=True)

# generalised coordinates as functions of time
th_f, ps_f, al_f = (sp.Function(n)(t) for n in ("theta", "psi", "alpha"))
a1_f, a2_f = sp.Function("alpha1")(t), sp.Function("alpha2")(t)

# plain symbols that replace q, q', q'' for canonical comparison
th, ps, al, a1, a2 = sp.symbols("theta psi alpha alpha1 alpha2", real=True)
thd, psd, ald, a1d, a2d = sp.symbols("thetad psid alphad alpha1d alpha2d", real=True)
thdd, psdd, aldd = sp.symbols("thetadd psidd alphadd", real=True)

_TIME_TO_PLAIN = [
    (th_f.diff(t, 2), thdd),
    (ps_f.diff(t, 2), psdd),
    (al_f.diff(t, 2), aldd),
    (th_f.diff(t), thd),
    (ps_f.diff(t), psd),
    (al_f.diff(t), ald),
    (a1_f.diff(t), a1d),
    (a2_f.diff(t), a2d),
    (th_f, th),
    (ps_f, ps),
    (al_f, al),
    (a1_f, a1),
    (a2_f, a2),
]

# sin/cos of each angle replaced by polynomial variables for the canonical form
_ANGLES = (th, ps, al, a1, a2)
_SC = {q: sp.symbols(f"s_{q.name} c_{q.name}", real=True) for q in _ANGLES}

# substitutions mapping the paper's aggregate symbols onto the physical parameters
# (paper's m = hook mass, m_b = platform mass, arms m_a, I_0 = I_p + 2 I_a)
PHYS = {M: m_p + 2 * m_a, m_b: m_p, m: m_h, I0: I_p + 2 * I_a}
RHO = {rho: m_a / (m_p + 2 * m_a)}


def plain(expr: sp.Expr) -> sp.Expr:
    """Replace q(t) and its derivatives by plain symbols."""
    return sp.sympify(expr).subs(_TIME_TO_PLAIN)


def canonical(expr: sp.Expr) -> sp.Expr:
    """Canonical polynomial form: numerator, trig expanded, c^2 -> 1 - s^2 for each angle."""
    e = sp.expand_trig(plain(expr))
    reps = {}
    for q, (s_, c_) in _SC.items():
        reps[sp.sin(q)] = s_
        reps[sp.cos(q)] = c_
    e = sp.together(sp.expand(e.subs(reps)))
    num = sp.expand(sp.numer(e))
    for s_, c_ in _SC.values():
        if num.has(c_):
            num = sp.rem(sp.Poly(num, c_), sp.Poly(c_**2 + s_**2 - 1, c_)).as_expr()
            num = sp.expand(num)
    return num


def is_identically_zero(expr: sp.Expr) -> bool:
    return canonical(expr) == 0


def assert_equal(lhs: sp.Expr, rhs: sp.Expr, what: str) -> None:
    rem = canonical(lhs - rhs)
    assert rem == 0, f"{what}: residual (canonical numerator) = {rem}"


def euler_lagrange(lagrangian: sp.Expr, q: sp.Expr) -> sp.Expr:
    """d/dt dL/dq' - dL/dq (time-function form)."""
    qd = q.diff(t)
    return sp.diff(sp.diff(lagrangian, qd), t) - sp.diff(lagrangian, q)


# ---------------------------------------------------------------------------------
# The printed equations, transcribed as printed
# ---------------------------------------------------------------------------------
S, C = sp.sin, sp.cos
Rat = sp.Rational


def printed_eq1(alpha1_p, alpha2_p):
    """(1): CM of the robot relative to O1, body frame (paper's own angle convention)."""
    return sp.Matrix(
        [
            -rho * l_a * (S(alpha1_p) + S(alpha2_p)),
            -a + rho * l_a * (C(alpha1_p) + C(alpha2_p)),
        ]
    )


def printed_eq2(alpha):
    return sp.Matrix([0, -a + 2 * rho * l_a * C(alpha)])


PRINTED_K0 = 2 * m_a * (b**2 + l_a**2)
PRINTED_K1 = 4 * m_b * rho**2 * l_a**2 + 8 * m_a * l_a**2 * rho * (rho - 1)
PRINTED_K2 = 2 * b * m_a * l_a


def printed_eq5(alpha):
    return I0 + k0 + k1 * C(alpha) ** 2 + k2 * S(alpha)


def printed_cartesian(theta, psi, alpha):
    """Unnumbered x_m, y_m, X_M, Y_M after (5)."""
    return (
        sp.Matrix([l * S(theta), -l * C(theta)]),
        sp.Matrix(
            [
                l * S(theta) - 2 * rho * l_a * (C(alpha) * S(psi)) + a * S(psi),
                -l * C(theta) + 2 * rho * l_a * (C(alpha) * C(psi)) - a * C(psi),
            ]
        ),
    )


def printed_eq6():
    """(6), the Lagrangian, in time-function form."""
    T_, P_, A_ = th_f, ps_f, al_f
    Td, Pd, Ad = T_.diff(t), P_.diff(t), A_.diff(t)
    return (
        Rat(1, 2) * (m + M) * (l**2 * Td**2)
        + Rat(1, 2) * M * a**2 * Pd**2
        + M
        * (
            2 * rho**2 * l_a**2 * (Ad**2 * S(A_) ** 2 + Pd**2 * C(A_) ** 2)
            + 2 * l * rho * l_a * Td * (Ad * S(A_) * S(P_ - T_) - Pd * C(A_) * C(P_ - T_))
            + a * l * Td * Pd * C(T_ - P_)
            - 2 * a * rho * l_a * Pd**2 * C(A_)
        )
        + Rat(1, 2) * (I0 + k0 + k1 * C(A_) ** 2 + k2 * S(A_)) * Pd**2
        + (m + M) * g * l * C(T_)
        - M * g * (2 * rho * l_a * C(A_) * C(P_) - a * C(P_))
    )


def printed_eq6_potential():
    """V such that (6) = T - V: the last line of (6) with its sign flipped."""
    return -(m + M) * g * l * C(th) + M * g * (2 * rho * l_a * C(al) * C(ps) - a * C(ps))


# plain-symbol forms of (7)-(11): (lhs, rhs) exactly as printed
def printed_eq7():
    lhs = -(m + M) * g * l * S(th)
    rhs = (
        (m + M) * l**2 * thdd
        + a * M * l * (psdd * C(th - ps) + psd**2 * S(th - ps))
        + 2
        * M
        * l
        * rho
        * l_a
        * (
            aldd * S(al) * S(ps - th)
            + ald**2 * C(al) * S(ps - th)
            - psdd * C(al) * C(ps - th)
            + 2 * ald * psd * S(al) * C(ps - th)
            + psd**2 * C(al) * S(ps - th)
        )
    )
    return lhs, rhs


def printed_eq8():
    lhs = M * g * (2 * rho * l_a * C(al) * S(ps) - a * S(ps))
    rhs = (
        M * a**2 * psdd
        - (k1 * ald * S(al) * C(al) - k2 * ald * C(al)) * psd
        + M
        * (
            4 * rho**2 * l_a**2 * (psdd * C(al) ** 2 - 2 * psd * ald * S(al) * C(al))
            - 2 * l * rho * l_a * (thdd * C(al) * C(ps - th) + thd**2 * C(al) * S(ps - th))
            + a * l * (thdd * C(th - ps) - thd**2 * S(th - ps))
            - 4 * a * rho * l_a * (psdd * C(al) - psd * ald * S(al))
        )
        + (I0 + k0 + k1 * C(al) ** 2 + k2 * (S(al))) * psdd
    )
    return lhs, rhs


def printed_eq9():
    lhs = (
        M * (4 * rho**2 * l_a**2 * (-(psd**2) * S(al) * C(al)) + psd * S(al) * C(ps - th))
        + 2 * a * rho * l_a * psd**2 * S(al)
        + Rat(1, 2) * (-2 * k1 * S(al) * C(al) + k2 * (C(al))) * psd**2
        + 2 * M * g * rho * l_a * S(al) * C(ps)
    )
    rhs = (
        4 * M * rho**2 * l_a**2 * aldd * S(al) ** 2
        + 2 * M * rho**2 * l_a**2 * ald**2 * C(al) * S(al)
        + 2 * M * l * rho * l_a * (thdd * S(al) * S(ps - th) + thd * (psd - thd) * S(al) * C(ps - th))
    )
    return lhs, rhs


def printed_eq10():
    lhs = (m + M) * l * thdd
    rhs = -(m + M) * g * S(th) - a * M * (psdd * C(th - ps) + psd**2 * S(th - ps))
    return lhs, rhs


def printed_eq11():
    lhs = (I_CM + M * a) * psdd + M * g * a * S(ps)
    rhs = -M * a * l * (thdd * C(th - ps) + thd**2 * S(th - ps))
    return lhs, rhs


# ---------------------------------------------------------------------------------
# True rigid-body model (project conventions), time-function form
# ---------------------------------------------------------------------------------
def _vec(x, y):
    return sp.Matrix([x, y])


def true_positions(theta, psi, alpha1, alpha2, cm_depth=c):
    """O1, platform CM, arm CMs (world frame)."""
    d = _vec(S(psi), -C(psi))
    u = -d
    e = _vec(C(psi), S(psi))
    o1 = l * _vec(S(theta), -C(theta))
    p_cm = o1 + cm_depth * d
    w1 = C(alpha1) * u + S(alpha1) * e
    w2 = C(alpha2) * u - S(alpha2) * e
    arm1 = o1 + a * d + b * e + l_a * w1
    arm2 = o1 + a * d - b * e + l_a * w2
    return o1, p_cm, arm1, arm2


def true_energies(symmetric: bool, cm_depth=c):
    """(T, V) of the hook particle, platform and two uniform arms."""
    if symmetric:
        q1, q2 = al_f, al_f
    else:
        q1, q2 = a1_f, a2_f
    o1, p_cm, arm1, arm2 = true_positions(th_f, ps_f, q1, q2, cm_depth)

    def ke(mass, pos):
        v = pos.diff(t)
        return Rat(1, 2) * mass * (v.T * v)[0, 0]

    psd_ = ps_f.diff(t)
    T = (
        ke(m_h, o1)
        + ke(m_p, p_cm)
        + Rat(1, 2) * I_p * psd_**2
        + ke(m_a, arm1)
        + Rat(1, 2) * I_a * (psd_ - q1.diff(t)) ** 2
        + ke(m_a, arm2)
        + Rat(1, 2) * I_a * (psd_ + q2.diff(t)) ** 2
    )
    V = g * (m_h * o1[1] + m_p * p_cm[1] + m_a * arm1[1] + m_a * arm2[1])
    return T, V


def to_physical(expr: sp.Expr) -> sp.Expr:
    """Paper aggregates -> physical parameters (M = m_p + 2 m_a, rho = m_a/M, ...)."""
    return sp.sympify(expr).subs(PHYS).subs(RHO)


TRUE_K2 = 4 * b * m_a * l_a
R_HOOK_CM = a - 2 * rho * l_a * C(al)  # hook-to-CM distance at c = a, symmetric arms


# ---------------------------------------------------------------------------------
# Fixtures: the slow sympy work, done once per module
# ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def el6():
    """Euler-Lagrange expressions d/dt dL/dq' - dL/dq of printed (6), plain symbols."""
    L6 = printed_eq6()
    return {name: sp.expand(plain(euler_lagrange(L6, q))) for name, q in (("theta", th_f), ("psi", ps_f), ("alpha", al_f))}


@pytest.fixture(scope="module")
def true_sym():
    """True (T, V) with alpha1 = alpha2 = alpha and c = a, plus its Euler-Lagrange forms."""
    T, V = true_energies(symmetric=True, cm_depth=a)
    L = T - V
    el = {name: sp.expand(plain(euler_lagrange(L, q))) for name, q in (("theta", th_f), ("psi", ps_f), ("alpha", al_f))}
    return {"T": T, "V": V, "EL": el}


@pytest.fixture(scope="module")
def double_pendulum():
    """Rigid double pendulum: particle m (hook) + rigid body M, CM at r from O1, inertia I_CM."""
    o1 = l * _vec(S(th_f), -C(th_f))
    cm = o1 + r * _vec(S(ps_f), -C(ps_f))
    v1, v2 = o1.diff(t), cm.diff(t)
    T = Rat(1, 2) * m * (v1.T * v1)[0, 0] + Rat(1, 2) * M * (v2.T * v2)[0, 0] + Rat(1, 2) * I_CM * ps_f.diff(t) ** 2
    V = g * (m * o1[1] + M * cm[1])
    L = T - V
    return {name: sp.expand(plain(euler_lagrange(L, q))) for name, q in (("theta", th_f), ("psi", ps_f))}


def _as_el_form(printed, el_expr, qdd):
    """Printed (lhs, rhs) as 'rhs - lhs' or 'lhs - rhs', scaled to match el_expr's q'' coefficient."""
    lhs, rhs = printed
    diff_ = sp.expand(rhs - lhs)
    c_print = sp.expand(diff_).coeff(qdd)
    c_el = sp.expand(el_expr).coeff(qdd)
    scale = sp.simplify(c_el / c_print)
    return sp.expand(scale * diff_), scale


# ---------------------------------------------------------------------------------
# (1), (2) and the unnumbered Cartesian coordinates: centre of mass
# ---------------------------------------------------------------------------------
def _true_cm_body_frame(alpha1, alpha2, cm_depth):
    """CM relative to O1 in the body frame (psi = theta = 0)."""
    o1, p_cm, arm1, arm2 = true_positions(0, 0, alpha1, alpha2, cm_depth)
    Mt = m_p + 2 * m_a
    return (m_p * (p_cm - o1) + m_a * (arm1 - o1) + m_a * (arm2 - o1)) / Mt


def test_eq1_cm_correct_with_angle_map_and_c_equal_a():
    true_cm = _true_cm_body_frame(a1, a2, a)
    paper = to_physical(printed_eq1(-a1, a2))
    for i in range(2):
        assert_equal(true_cm[i], paper[i], f"eq (1) component {i}")


def test_eq1_assumes_platform_cm_at_hinge_depth():
    """With c != a, (1)'s Y_R misses m_p (a - c)/M (the paper's c = a assumption)."""
    true_cm = _true_cm_body_frame(a1, a2, c)
    paper = to_physical(printed_eq1(-a1, a2))
    assert_equal(true_cm[0], paper[0], "eq (1) X_R with c != a")
    assert_equal(true_cm[1] - paper[1], m_p * (a - c) / (m_p + 2 * m_a), "eq (1) Y_R offset")
    assert not is_identically_zero(true_cm[1] - paper[1])


def test_eq1_naive_angle_map_is_wrong():
    """Reading the paper's alpha_i as the project's alpha_i would put the CM off-axis."""
    true_cm = _true_cm_body_frame(al, al, a)
    naive = to_physical(printed_eq1(al, al))
    assert_equal(true_cm[0], 0, "true X_R, symmetric arms")
    assert_equal(true_cm[0] - naive[0], 2 * m_a * l_a * S(al) / (m_p + 2 * m_a), "naive map")


def test_eq2_symmetric_cm_correct():
    true_cm = _true_cm_body_frame(al, al, a)
    paper = to_physical(printed_eq2(al))
    for i in range(2):
        assert_equal(true_cm[i], paper[i], f"eq (2) component {i}")


def test_cartesian_coordinates_of_m_and_M_correct():
    o1, p_cm, arm1, arm2 = true_positions(th, ps, al, al, a)
    Mt = m_p + 2 * m_a
    cm = (m_p * p_cm + m_a * arm1 + m_a * arm2) / Mt
    xm, XM = printed_cartesian(th, ps, al)
    for i in range(2):
        assert_equal(o1[i], xm[i], f"x_m/y_m {i}")
        assert_equal(cm[i], to_physical(XM[i]), f"X_M/Y_M {i}")


# ---------------------------------------------------------------------------------
# (5): inertia about the CM, frozen configuration
# ---------------------------------------------------------------------------------
def _true_icm_symmetric():
    """Parallel-axis inertia of the frozen symmetric configuration about its CM (c = a)."""
    o1, p_cm, arm1, arm2 = true_positions(0, 0, al, al, a)
    Mt = m_p + 2 * m_a
    cm = (m_p * p_cm + m_a * arm1 + m_a * arm2) / Mt

    def d2(p):
        v = p - cm
        return (v.T * v)[0, 0]

    return I_p + 2 * I_a + m_p * d2(p_cm) + m_a * d2(arm1) + m_a * d2(arm2)


def test_eq5_k0_k1_correct_k2_half_the_true_value():
    true_i = _true_icm_symmetric()
    printed = to_physical(printed_eq5(al).subs({k0: PRINTED_K0, k1: PRINTED_K1, k2: PRINTED_K2}))
    # the printed form is short by exactly 2 b m_a l_a sin(alpha)
    assert_equal(true_i - printed, 2 * b * m_a * l_a * S(al), "eq (5) residual")
    assert not is_identically_zero(true_i - printed)
    # with k2 = 4 b m_a l_a it is exact
    fixed = to_physical(printed_eq5(al).subs({k0: PRINTED_K0, k1: PRINTED_K1, k2: TRUE_K2}))
    assert_equal(true_i, fixed, "eq (5) with k2 = 4 b m_a l_a")


def test_eq5_k1_simplifies_to_minus_4_M_rho2_la2():
    assert_equal(to_physical(PRINTED_K1), to_physical(-4 * M * rho**2 * l_a**2), "k1")


# ---------------------------------------------------------------------------------
# (6): the Lagrangian against the true energies
# ---------------------------------------------------------------------------------
def test_eq6_potential_energy_correct(true_sym):
    V6 = to_physical(printed_eq6_potential())
    assert_equal(true_sym["V"], V6, "eq (6) potential")


def test_eq6_kinetic_energy_drops_arm_terms(true_sym):
    L6 = printed_eq6()
    V6 = printed_eq6_potential()
    T6 = plain(L6) + V6
    T6_phys = to_physical(T6.subs({k0: PRINTED_K0, k1: PRINTED_K1, k2: PRINTED_K2}))
    T_true = true_sym["T"]
    rho_phys = m_a / (m_p + 2 * m_a)
    spin = I_a * ald**2  # arms' own spin: 1/2 I_a [(psi'-a')^2 + (psi'+a')^2] - I_a psi'^2
    relative = m_a * l_a**2 * (1 - 2 * rho_phys * S(al) ** 2) * ald**2  # arms' motion relative to the CM
    k2_part = Rat(1, 2) * (TRUE_K2 - PRINTED_K2) * S(al) * psd**2  # = b m_a l_a sin(alpha) psi'^2
    assert_equal(T_true - T6_phys, spin + relative + k2_part, "T_true - T_(6)")
    assert not is_identically_zero(T_true - T6_phys)


def test_eq6_relative_motion_term_by_koenig_decomposition():
    """The 'relative' term above is 1/2 sum m_i |d(p_i - p_CM)/dalpha|^2 alpha'^2 (body frame)."""
    o1, p_cm, arm1, arm2 = true_positions(0, 0, al, al, a)
    Mt = m_p + 2 * m_a
    cm = (m_p * p_cm + m_a * arm1 + m_a * arm2) / Mt

    def half_m_v2(mass, p):
        v = (p - cm).diff(al)
        return Rat(1, 2) * mass * (v.T * v)[0, 0]

    rel = half_m_v2(m_p, p_cm) + half_m_v2(m_a, arm1) + half_m_v2(m_a, arm2)
    assert_equal(rel, m_a * l_a**2 * (1 - 2 * m_a / Mt * S(al) ** 2), "relative KE coefficient")


def test_eq6_alpha_inertia_vanishes_at_alpha_zero(true_sym):
    T6 = plain(printed_eq6()) + printed_eq6_potential()
    m_aa_6 = sp.diff(T6, ald, 2)
    assert_equal(m_aa_6, 4 * M * rho**2 * l_a**2 * S(al) ** 2, "(6) alpha inertia")
    assert sp.simplify(m_aa_6.subs(al, 0)) == 0  # singular alpha equation at alpha = 0
    m_aa_true = sp.diff(plain(true_sym["T"]), ald, 2)
    assert_equal(m_aa_true, 2 * (I_a + m_a * l_a**2), "true alpha inertia")  # constant: 2 I_hinge


# ---------------------------------------------------------------------------------
# (7), (8), (9) against the Euler-Lagrange equations of the printed (6)
# ---------------------------------------------------------------------------------
def test_eq7_is_euler_lagrange_of_eq6(el6):
    form, scale = _as_el_form(printed_eq7(), el6["theta"], thdd)
    assert scale == 1  # printed rhs - lhs = d/dt dL/dtheta' - dL/dtheta
    assert_equal(form, el6["theta"], "eq (7) vs EL(6)")


def test_eq8_differs_from_euler_lagrange_of_eq6_by_half_k1_term(el6):
    form, scale = _as_el_form(printed_eq8(), el6["psi"], psdd)
    assert scale == 1
    # printed - EL(6) = + k1 alpha' psi' sin(alpha) cos(alpha): d/dt of (1/2 k1 cos^2(a)) * 2 psi'
    # gives -2 k1 a' sin(a) cos(a) psi', the print has -k1 a' sin(a) cos(a) psi'
    assert_equal(form - el6["psi"], k1 * ald * psd * S(al) * C(al), "eq (8) residual")
    assert not is_identically_zero(form - el6["psi"])


def test_eq8_correct_k1_coefficient_is_minus_2(el6):
    lhs, rhs = printed_eq8()
    rhs_fixed = rhs - (-(k1 * ald * S(al) * C(al)) * psd) + (-2 * k1 * ald * S(al) * C(al)) * psd
    assert_equal(rhs_fixed - lhs, el6["psi"], "eq (8) with -2 k1")


def test_eq9_differs_from_euler_lagrange_of_eq6(el6):
    form, scale = _as_el_form(printed_eq9(), el6["alpha"], aldd)
    assert scale == 1  # printed rhs - lhs = d/dt dL/dalpha' - dL/dalpha
    expected = (
        # alpha'^2 term printed 2 M rho^2 l_a^2, EL gives 4 M rho^2 l_a^2
        -2 * M * rho**2 * l_a**2 * ald**2 * S(al) * C(al)
        # printed 'M psi' sin(a) cos(psi-theta)' on the lhs should be
        # 2 M l rho l_a theta' psi' sin(a) cos(psi-theta) (and cancels the rhs theta' psi' term)
        + (2 * l * rho * l_a * thd - 1) * M * psd * S(al) * C(ps - th)
        # '2 a rho l_a psi'^2 sin(a)' is missing the factor M
        + 2 * a * rho * l_a * (M - 1) * psd**2 * S(al)
    )
    assert_equal(form - el6["alpha"], expected, "eq (9) residual")
    assert not is_identically_zero(form - el6["alpha"])


def test_eq9_corrected_form_matches_euler_lagrange_of_eq6(el6):
    lhs = (
        M * (4 * rho**2 * l_a**2 * (-(psd**2) * S(al) * C(al)) + 2 * l * rho * l_a * thd * psd * S(al) * C(ps - th))
        + 2 * M * a * rho * l_a * psd**2 * S(al)
        + Rat(1, 2) * (-2 * k1 * S(al) * C(al) + k2 * C(al)) * psd**2
        + 2 * M * g * rho * l_a * S(al) * C(ps)
    )
    rhs = (
        4 * M * rho**2 * l_a**2 * aldd * S(al) ** 2
        + 4 * M * rho**2 * l_a**2 * ald**2 * C(al) * S(al)
        + 2 * M * l * rho * l_a * (thdd * S(al) * S(ps - th) + thd * (psd - thd) * S(al) * C(ps - th))
    )
    assert_equal(rhs - lhs, el6["alpha"], "corrected eq (9)")


# ---------------------------------------------------------------------------------
# (7), (8), (9) against the true symmetric-arm dynamics
# ---------------------------------------------------------------------------------
def test_eq7_matches_true_theta_equation(true_sym):
    lhs, rhs = printed_eq7()
    assert_equal(to_physical(rhs - lhs), true_sym["EL"]["theta"], "eq (7) vs true")


def test_true_psi_equation_is_el6_with_true_k2(el6, true_sym):
    fixed = el6["psi"].subs({k0: PRINTED_K0, k1: PRINTED_K1, k2: TRUE_K2})
    assert_equal(to_physical(fixed), true_sym["EL"]["psi"], "true psi eq")
    printed = el6["psi"].subs({k0: PRINTED_K0, k1: PRINTED_K1, k2: PRINTED_K2})
    assert_equal(
        true_sym["EL"]["psi"] - to_physical(printed),
        2 * b * m_a * l_a * (S(al) * psdd + C(al) * ald * psd),
        "true - EL(6) psi",
    )


def test_true_alpha_equation_closed_form(true_sym):
    """Correct symmetric opening equation (sum of both arms), c = a."""
    expected = (
        2 * (I_a + m_a * l_a**2) * aldd
        + 2 * m_a * l * l_a * S(al) * (thdd * S(ps - th) - thd**2 * C(ps - th))
        - 2 * m_a * l_a * psd**2 * (a * S(al) + b * C(al))
        - 2 * m_a * g * l_a * S(al) * C(ps)
    )
    assert_equal(true_sym["EL"]["alpha"], expected, "true alpha eq")
    lhs, rhs = printed_eq9()
    printed_phys = to_physical((rhs - lhs).subs({k1: PRINTED_K1, k2: PRINTED_K2}))
    assert not is_identically_zero(printed_phys - expected)


# ---------------------------------------------------------------------------------
# (10), (11): the fixed-alpha double pendulum
# ---------------------------------------------------------------------------------
def test_eq7_eq8_at_fixed_alpha_reduce_to_double_pendulum_with_r(el6, double_pendulum):
    frozen = {ald: 0, aldd: 0}
    icm = printed_eq5(al)
    dp_theta = double_pendulum["theta"].subs({r: R_HOOK_CM})
    dp_psi = double_pendulum["psi"].subs({r: R_HOOK_CM, I_CM: icm})
    assert_equal(el6["theta"].subs(frozen), dp_theta, "EL(6) theta at fixed alpha")
    assert_equal(el6["psi"].subs(frozen), dp_psi, "EL(6) psi at fixed alpha")
    for name, printed in (("theta", printed_eq7()), ("psi", printed_eq8())):
        lhs, rhs = printed
        target = dp_theta if name == "theta" else dp_psi
        assert_equal((rhs - lhs).subs(frozen), target, f"printed eq for {name} at fixed alpha")


def test_eq10_uses_a_instead_of_r(double_pendulum):
    lhs, rhs = printed_eq10()
    form = sp.expand(lhs - rhs)
    el = sp.expand(double_pendulum["theta"] / l)
    assert_equal(
        form - el,
        (a - r) * M * (psdd * C(th - ps) + psd**2 * S(th - ps)),
        "eq (10) residual",
    )
    assert_equal(
        (form - el).subs(r, R_HOOK_CM),
        2 * rho * l_a * C(al) * M * (psdd * C(th - ps) + psd**2 * S(th - ps)),
        "eq (10) residual with r = a - 2 rho l_a cos(alpha)",
    )


def test_eq11_inertia_r_and_sign_errors(double_pendulum):
    lhs, rhs = printed_eq11()
    form = sp.expand(lhs - rhs)
    el = double_pendulum["psi"]
    # correct: (I_CM + M r^2) psi'' + M g r sin(psi) + M r l [theta'' cos(th-ps) - theta'^2 sin(th-ps)] = 0
    assert_equal(
        el,
        (I_CM + M * r**2) * psdd + M * g * r * S(ps) + M * r * l * (thdd * C(th - ps) - thd**2 * S(th - ps)),
        "double pendulum psi",
    )
    assert_equal(
        form - el,
        M * (a - r**2) * psdd
        + M * g * (a - r) * S(ps)
        + M * l * ((a - r) * thdd * C(th - ps) + (a + r) * thd**2 * S(th - ps)),
        "eq (11) residual",
    )


def test_true_dynamics_at_fixed_alpha_is_double_pendulum(true_sym, double_pendulum):
    frozen = {ald: 0, aldd: 0}
    icm = _true_icm_symmetric()
    rr = to_physical(R_HOOK_CM)
    Mt = m_p + 2 * m_a
    for name in ("theta", "psi"):
        dp = double_pendulum[name].subs({r: rr, I_CM: icm, M: Mt, m: m_h})
        assert_equal(true_sym["EL"][name].subs(frozen), dp, f"true {name} at fixed alpha")


# ---------------------------------------------------------------------------------
# dimensional homogeneity
# ---------------------------------------------------------------------------------
_mu, _lam, _tau = sp.symbols("mu lambda tau", positive=True)
_DIM_SCALE = {}
for _s in (m, M, m_b, m_a, m_h, m_p):
    _DIM_SCALE[_s] = _mu * _s
for _s in (l, l_a, a, b, r, c):
    _DIM_SCALE[_s] = _lam * _s
for _s in (I0, k0, k1, k2, I_CM, I_p, I_a):
    _DIM_SCALE[_s] = _mu * _lam**2 * _s
_DIM_SCALE[g] = _lam / _tau**2 * g
for _s in (thd, psd, ald):
    _DIM_SCALE[_s] = _s / _tau
for _s in (thdd, psdd, aldd):
    _DIM_SCALE[_s] = _s / _tau**2


def dimensions_of_terms(expr: sp.Expr) -> set:
    out = set()
    for term in sp.Add.make_args(sp.expand(expr)):
        ratio = sp.powsimp(sp.cancel(term.xreplace(_DIM_SCALE) / term))
        out.add(ratio)
    return out


@pytest.mark.parametrize(
    "name, builder, homogeneous",
    [
        ("(7)", printed_eq7, True),
        ("(8)", printed_eq8, True),
        ("(9)", printed_eq9, False),
        ("(10)", printed_eq10, True),
        ("(11)", printed_eq11, False),
    ],
)
def test_dimensional_homogeneity(name, builder, homogeneous):
    lhs, rhs = builder()
    dims = dimensions_of_terms(lhs - rhs)
    assert (len(dims) == 1) is homogeneous, f"eq {name}: term dimensions {dims}"


def test_eq9_and_eq11_inhomogeneous_terms():
    lhs, rhs = printed_eq9()
    dims9 = dimensions_of_terms(lhs - rhs)
    # energy-like terms ~ mu lam^2 / tau^2; the culprits: M psi' sin cos (mu/tau),
    # 2 a rho l_a psi'^2 sin (lam^2/tau^2)
    assert dims9 == {_mu * _lam**2 / _tau**2, _mu / _tau, _lam**2 / _tau**2}
    lhs, rhs = printed_eq11()
    dims11 = dimensions_of_terms(lhs - rhs)
    # M a psi'' ~ mu lam / tau^2 against mu lam^2 / tau^2
    assert dims11 == {_mu * _lam**2 / _tau**2, _mu * _lam / _tau**2}
