"""The discrepancies between the paper's printed equations (1)-(11) and the derivation.

Plain-text forms for reports; ``docs/model.md`` §7 has the same list with LaTeX, and
``tests/model/test_paper_errata.py`` pins every residual symbolically.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Erratum:
    """One printed equation of the paper and what the derivation says of it."""

    equation: str
    verdict: str
    printed: str
    corrected: str
    consequence: str


ERRATA: tuple[Erratum, ...] = (
    Erratum("(1)", "correct if the platform centre of mass is at the hinge depth (c = a)",
            "Y_R = -a + rho l_a (cos a1 + cos a2)", "Y_R = -(m_b c + 2 m_a a)/M + rho l_a (cos a1 + cos a2)",
            "none for the paper's robot; a platform centre of mass off the hinges moves r(alpha)"),
    Erratum("(2)-(4)", "correct", "", "", ""),
    Erratum("(5)", "wrong k2", "k2 = 2 b m_a l_a", "k2 = 4 b m_a l_a",
            "the body's inertia about its centre of mass is short by 2 b m_a l_a sin(alpha)"),
    Erratum("(6)", "kinetic energy incomplete",
            "T = ... + 1/2 I_CM psi'^2 (with (5)'s k2)",
            "T + [I_a + m_a l_a^2 (1 - 2 rho sin^2 alpha)] alpha'^2, and k2 = 4 b m_a l_a",
            "the arms' own spin and their motion relative to the centre of mass are missing: the opening "
            "inertia 4 M rho^2 l_a^2 sin^2 alpha vanishes at alpha = 0 (true: 2 (I_a + m_a l_a^2)), so the "
            "arms open far too fast"),
    Erratum("(7)", "correct", "", "", "the Euler-Lagrange equation of (6), and the true theta equation"),
    Erratum("(8)", "wrong", "-(k1 alpha' sin cos - k2 alpha' cos) psi'",
            "-(2 k1 alpha' sin alpha cos alpha - k2 alpha' cos alpha) psi', with k2 corrected",
            "half of the coupling through which opening arms change the body's spin"),
    Erratum("(9)", "wrong (not the Euler-Lagrange equation of (6))",
            "2 M rho^2 l_a^2 alpha'^2 cos sin; M psi' sin alpha cos(psi - theta); 2 a rho l_a psi'^2 sin alpha",
            "4 M rho^2 l_a^2 alpha'^2 cos sin; 2 M l rho l_a theta' psi' sin alpha cos(psi - theta); "
            "2 M a rho l_a psi'^2 sin alpha",
            "two terms have the wrong dimension"),
    Erratum("(10)", "wrong", "a", "r = a - 2 rho l_a cos alpha (hook to centre of mass)",
            "the coupling of the cable swing to the body uses the hinge depth instead of r"),
    Erratum("(11)", "wrong",
            "(I_CM + M a) psi'' + M g a sin psi = -M a l [theta'' cos(theta - psi) + theta'^2 sin(theta - psi)]",
            "(I_CM + M r^2) psi'' + M g r sin psi = -M r l [theta'' cos(theta - psi) - theta'^2 sin(theta - psi)]",
            "I_CM + M a is not an inertia; the body's pendulum frequency and the sign of the centrifugal "
            "coupling are wrong"),
)
