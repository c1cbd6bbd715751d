"""The Dormand-Prince 8(5,3) Runge-Kutta scheme: tableau, error norm, dense output.

The coefficients are the published DOP853 tableau (Hairer, Norsett & Wanner,
*Solving Ordinary Differential Equations I*, 2nd ed., §II.10). They are read once
from SciPy's copy by ``python -m siro.simulation.regenerate_tableau`` into the generated module
:mod:`siro.simulation.dop853_tableau` (exact float literals), so that a simulation does
not pay for importing ``scipy.integrate``; a test checks the two are identical. The
functions here do not evaluate the right-hand side: the engine's loop
(:mod:`siro.simulation.engine.loop`) owns the stage loop so that numba can inline its
right-hand side. Step-size control follows the rules of the reference Fortran code:
order-7 exponent, safety factor 0.9, growth bounded to [0.2, 10].
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import LEAF
from siro.simulation.dop853_tableau import E3, E5, N_STAGES, N_STAGES_EXTENDED, A, B, D

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0


@numba.njit(**LEAF)
def stage_state(k: np.ndarray, stage: int, h: float, y: np.ndarray, out: np.ndarray) -> None:
    """``out = y + h * sum_j A[stage, j] k[j]`` over the stages already computed."""
    for i in range(y.shape[0]):
        acc = 0.0
        for j in range(stage):
            acc += A[stage, j] * k[j, i]
        out[i] = y[i] + h * acc


@numba.njit(**LEAF)
def solution(k: np.ndarray, h: float, y: np.ndarray, out: np.ndarray) -> None:
    """The 8th-order step ``out = y + h * sum_j B[j] k[j]``."""
    for i in range(y.shape[0]):
        acc = 0.0
        for j in range(N_STAGES):
            acc += B[j] * k[j, i]
        out[i] = y[i] + h * acc


@numba.njit(**LEAF)
def error_norm(
    k: np.ndarray, h: float, y: np.ndarray, y_new: np.ndarray, rtol: float, atol: float
) -> float:
    """Scaled RMS error of a step from the embedded 5th and 3rd order estimates.

    ``k`` must hold the first ``N_STAGES + 1`` stages (the last one at the new point).
    A value <= 1 accepts the step.
    """
    n = y.shape[0]
    err5_sq = 0.0
    err3_sq = 0.0
    for i in range(n):
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        e5 = 0.0
        e3 = 0.0
        for j in range(N_STAGES + 1):
            e5 += E5[j] * k[j, i]
            e3 += E3[j] * k[j, i]
        err5_sq += (e5 / scale) ** 2
        err3_sq += (e3 / scale) ** 2
    if err5_sq == 0.0 and err3_sq == 0.0:
        return 0.0
    return abs(h) * err5_sq / np.sqrt((err5_sq + 0.01 * err3_sq) * n)


@numba.njit(**LEAF)
def step_factor(norm: float) -> float:
    """Factor for the next step size from the error norm of the current one."""
    if norm == 0.0:
        return MAX_FACTOR
    return min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * norm**ERROR_EXPONENT))


@numba.njit(**LEAF)
def dense_coefficients(k: np.ndarray, h: float, y_old: np.ndarray, y_new: np.ndarray,
                       coefficients: np.ndarray) -> None:
    """The 7th-order interpolant's coefficients, into ``coefficients`` (7, n).

    ``k`` must hold all ``N_STAGES_EXTENDED`` stages, the three extra ones
    evaluated at ``C[13:]`` with ``A[13:]``.
    """
    for i in range(y_old.shape[0]):
        delta = y_new[i] - y_old[i]
        coefficients[0, i] = delta
        coefficients[1, i] = h * k[0, i] - delta
        coefficients[2, i] = 2.0 * delta - h * (k[N_STAGES, i] + k[0, i])
        for row in range(4):
            acc = 0.0
            for j in range(N_STAGES_EXTENDED):
                acc += D[row, j] * k[j, i]
            coefficients[3 + row, i] = h * acc


@numba.njit(**LEAF)
def interpolate_into(coefficients: np.ndarray, y_old: np.ndarray, x: float, out: np.ndarray) -> None:
    """State at the fraction ``x`` in [0, 1] of a step, into ``out`` (nested Horner in x and 1 - x)."""
    for i in range(y_old.shape[0]):
        value = 0.0
        for row in range(6, -1, -1):
            value += coefficients[row, i]
            # the interpolant alternates factors x and (1 - x), innermost first
            value *= x if (6 - row) % 2 == 0 else 1.0 - x
        out[i] = value + y_old[i]


@numba.njit(cache=True)
def interpolate(coefficients: np.ndarray, y_old: np.ndarray, x: float) -> np.ndarray:
    """:func:`interpolate_into` in a new array."""
    out = np.empty(y_old.shape[0])
    interpolate_into(coefficients, y_old, x, out)
    return out
