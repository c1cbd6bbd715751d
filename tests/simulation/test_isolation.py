"""The exact isolation of an arm slot's crossings on a step's interpolant."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest

from siro.simulation import dop853
from siro.simulation.engine.isolation import NO_ROOT, bernstein, first_root
from siro.simulation.engine.records import Step


def _bernstein_of_monomial(a: np.ndarray) -> np.ndarray:
    """Degree-7 Bernstein coefficients of sum a_j x^j (the textbook change of basis)."""
    return np.array([sum(comb(i, j) / comb(7, j) * a[j] for j in range(i + 1)) for i in range(8)])


def test_bernstein_coefficients_are_the_interpolant():
    rng = np.random.default_rng(3)
    step = Step(rng.normal(size=(7, 8)), rng.normal(size=8), 0.1, 0.0)
    for component in range(8):
        b = bernstein(step, component, -2.0, 0.25)
        for x in np.linspace(0.0, 1.0, 11):
            value = sum(b[i] * comb(7, i) * x**i * (1 - x) ** (7 - i) for i in range(8))
            expected = -2.0 * dop853.interpolate(step.coefficients, step.y_old, x)[component] + 0.25
            assert value == pytest.approx(expected, abs=1e-13)


@pytest.mark.parametrize(("centre", "half_width"), [(0.3, 1e-3), (0.7, 1e-5), (0.05, 1e-7)])
def test_a_narrow_excursion_past_zero_and_back_is_found(centre: float, half_width: float):
    # w^2 - (x - c)^2 times a positive factor: above zero only on (c - w, c + w), far
    # narrower than the eighth of a step that sampling at eight points would resolve
    poly = np.polynomial.polynomial
    a = poly.polymul([half_width**2 - centre**2, 2 * centre, -1.0], poly.polypow([1.0, 1.0], 5))
    low, high = first_root(_bernstein_of_monomial(a), 1e-13)
    # the bracket holds the first crossing and ends before the way back
    assert low <= centre - half_width <= high < centre + half_width
    assert poly.polyval(low, a) < 0.0 <= poly.polyval(high, a)


def test_a_polynomial_that_stays_below_zero_has_no_crossing():
    # -(x - 0.5)^2 - 1e-9: touches -1e-9 at mid-step, never zero
    a = np.zeros(8)
    a[:3] = [-0.25 - 1e-9, 1.0, -1.0]
    assert first_root(_bernstein_of_monomial(a), 1e-13) == (NO_ROOT, NO_ROOT)
