"""Exact isolation of an event function's crossings on a step's interpolant.

An event function that is affine in one state component (an arm's angle to a stop,
its rate in a compliant contact) is, on a DOP853 step, a polynomial of degree 7 in the
fraction x of the step: the 7th-order dense output. In the Bernstein basis of [0, 1]
such a polynomial lies between its smallest and largest coefficient, equals its first
and last at the ends, and has no more roots in (0, 1) than its coefficients have sign
changes. Halving the interval (de Casteljau) until every piece either stays below
zero or holds exactly one crossing finds the first crossing however short an
excursion past zero and back may be: what sampling the step at a few points cannot
promise, and what lets these slots take steps as long as the tolerances allow.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.simulation.engine.records import Step

#: The bracket returned when a polynomial stays below zero on the step.
NO_ROOT = 2.0


@numba.njit(cache=True)
def bernstein(step: Step, component: int, scale: float, offset: float) -> np.ndarray:
    """Bernstein coefficients (degree 7) of ``scale * y[component] + offset`` on a step's interpolant.

    The interpolant is the nested product of :func:`siro.simulation.dop853.interpolate`;
    it is built here in the Bernstein basis of [0, 1], where multiplying a degree-n
    polynomial by x or by 1 - x maps its coefficients exactly to degree n + 1. The
    polynomial lies between the smallest and the largest coefficient (convex hull),
    its values at 0 and 1 are the first and the last, and it has no more roots in
    (0, 1) than the coefficients have sign changes.
    """
    b = np.zeros(8)
    for row in range(6, -1, -1):
        n = 7 - row  # the degree after this row's factor
        for i in range(n):
            b[i] += step.coefficients[row, component]
        if (6 - row) % 2 == 0:  # times x
            for i in range(n, 0, -1):
                b[i] = b[i - 1] * (i / n)
            b[0] = 0.0
        else:  # times 1 - x
            b[n] = 0.0
            for i in range(n):
                b[i] *= (n - i) / n
    for i in range(8):
        b[i] = scale * (b[i] + step.y_old[component]) + offset
    return b


#: Halvings of a step after which a piece that touches zero without ending above it is
#: taken for a tangency, not a crossing (2^-40 of a step: far below the location tolerance).
MAX_HALVINGS = 40


@numba.njit(cache=True)
def first_root(b: np.ndarray, tolerance: float) -> tuple[float, float]:
    """``(low, high)``: a bracket of the first rise through zero of the polynomial with
    Bernstein coefficients ``b`` on [0, 1], or ``(NO_ROOT, NO_ROOT)`` if it stays below.

    ``b[0] < 0`` (the slot is below zero where the step starts). Depth first, left
    half before right (de Casteljau halvings): an interval whose coefficients are all
    negative holds no crossing; one whose coefficients change sign once, from
    negative to not, holds exactly one. Every crossing is found, a double one (out
    and back inside the step) included: the isolation is exact on the interpolant.
    """
    stack = np.empty((MAX_HALVINGS + 1, 8))
    lows = np.empty(MAX_HALVINGS + 1)
    widths = np.empty(MAX_HALVINGS + 1)
    stack[0] = b
    lows[0], widths[0] = 0.0, 1.0
    top = 1
    left, right, work = np.empty(8), np.empty(8), np.empty(8)
    while top > 0:
        top -= 1
        c = stack[top].copy()
        low, width = lows[top], widths[top]
        changes = 0
        largest = c[0]
        for i in range(1, 8):
            largest = max(largest, c[i])
            if (c[i] >= 0.0) != (c[i - 1] >= 0.0):
                changes += 1
        if largest < 0.0:
            continue
        if c[0] >= 0.0:
            return low, low  # on zero where this piece starts: crossed there
        if (changes == 1 and c[7] >= 0.0) or width <= tolerance or top >= MAX_HALVINGS - 1:
            if c[7] >= 0.0:
                return low, low + width
            # a tangency too narrow to split further: not a crossing
            continue
        # de Casteljau at one half: after r averagings work[0] is the left piece's r-th
        # coefficient and work[7 - r] the right piece's
        work[:] = c
        left[0], right[7] = c[0], c[7]
        for r in range(1, 8):
            for i in range(8 - r):
                work[i] = 0.5 * (work[i] + work[i + 1])
            left[r], right[7 - r] = work[0], work[7 - r]
        half = 0.5 * width
        stack[top], lows[top], widths[top] = right, low + half, half
        stack[top + 1], lows[top + 1], widths[top + 1] = left, low, half
        top += 2
    return NO_ROOT, NO_ROOT
