"""The points of the planar robot that can touch the silo wall, compiled for the engine.

The geometry is that of :mod:`siro.model.kinematics` (``x`` right, ``y`` up, the cable
pivot O0 at the origin): the hook O1, the two hinges at the ends of the body's
crossbar and the two arm tips. Every body is a straight segment, so against a straight
wall the point of a body nearest to it is always one of its ends: these five points
are every point that can touch.

Each point is a sum of vectors of fixed length that turn with the coordinates:
``O1 = l r(theta)``, the hinge adds ``a d(psi) +- b e(psi)`` and the tip ``L w``,
where ``w`` turns at ``psi' - alpha1'`` for arm 1 and ``psi' + alpha2'`` for arm 2.
A vector ``v`` turning at ``omega = c . q'`` has the velocity ``R v omega`` (``R`` the
quarter turn) and the acceleration ``R v omega' - v omega^2``; summing the terms gives
the point's Jacobian ``dP/dq`` and the part of its acceleration that does not depend
on ``q''`` (the bias), which the wall constraints need.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)

HOOK = 0
HINGE1 = 1
HINGE2 = 2
TIP1 = 3
TIP2 = 4
N_POINTS = 5
#: The names of the points, in their index order.
POINT_NAMES: tuple[str, ...] = ("hook", "hinge1", "hinge2", "tip1", "tip2")
#: The arm a point belongs to (0 or 1), -1 for the body's points.
POINT_ARMS: tuple[int, ...] = (-1, -1, -1, 0, 1)

# parameter vector indices (siro.model.parameters.PARAMETERS)
CABLE_LENGTH = 1
_HINGE_DEPTH = 5
_HINGE_OFFSET = 6
ARM_LENGTH = 9


@numba.njit(cache=True)
def _terms(q: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(vectors, rates)``: the turning vectors (5, 2) and their rate coefficients (5, 4).

    Rows: cable ``l r``, depth ``a d``, crossbar ``b e``, arm 1 ``L w1``, arm 2 ``L w2``.
    """
    theta, psi, alpha1, alpha2 = q[0], q[1], q[2], q[3]
    length, depth, offset, arm = p[CABLE_LENGTH], p[_HINGE_DEPTH], p[_HINGE_OFFSET], p[ARM_LENGTH]
    s_psi, c_psi = np.sin(psi), np.cos(psi)
    vectors = np.empty((5, 2))
    vectors[0, 0], vectors[0, 1] = length * np.sin(theta), -length * np.cos(theta)
    vectors[1, 0], vectors[1, 1] = depth * s_psi, -depth * c_psi
    vectors[2, 0], vectors[2, 1] = offset * c_psi, offset * s_psi
    # w1 = cos(a1) u + sin(a1) e and w2 = cos(a2) u - sin(a2) e, with u = -d
    vectors[3, 0], vectors[3, 1] = arm * np.sin(alpha1 - psi), arm * np.cos(alpha1 - psi)
    vectors[4, 0], vectors[4, 1] = -arm * np.sin(alpha2 + psi), arm * np.cos(alpha2 + psi)
    rates = np.zeros((5, 4))
    rates[0, 0] = 1.0
    rates[1, 1] = 1.0
    rates[2, 1] = 1.0
    rates[3, 1], rates[3, 2] = 1.0, -1.0
    rates[4, 1], rates[4, 3] = 1.0, 1.0
    return vectors, rates


@numba.njit(cache=True)
def _signs() -> np.ndarray:
    """How each point sums the terms: rows points, columns the terms of :func:`_terms`."""
    signs = np.zeros((N_POINTS, 5))
    signs[:, 0] = 1.0
    signs[1:, 1] = 1.0
    for point, side in ((HINGE1, 1.0), (HINGE2, -1.0), (TIP1, 1.0), (TIP2, -1.0)):
        signs[point, 2] = side
    signs[TIP1, 3] = 1.0
    signs[TIP2, 4] = 1.0
    return signs


@numba.njit(cache=True)
def contact_positions(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The five points at coordinates ``q`` (rad), shape (5, 2), m."""
    vectors, _ = _terms(q, p)
    return _signs() @ vectors


@numba.njit(cache=True)
def contact_kinematics(q: np.ndarray, qd: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, Jacobians and acceleration biases of the five points.

    Parameters
    ----------
    q, qd : ndarray, shape (4,)
        ``theta, psi, alpha1, alpha2`` (rad) and their rates (rad/s).
    p : ndarray, shape (14,)
        The parameter vector.

    Returns
    -------
    positions : ndarray, shape (5, 2)
        m.
    jacobians : ndarray, shape (5, 2, 4)
        ``dP/dq``, m/rad: a point's velocity is ``jacobians[i] @ qd``.
    biases : ndarray, shape (5, 2)
        A point's acceleration is ``jacobians[i] @ qdd + biases[i]``, m/s^2.
    """
    vectors, rates = _terms(q, p)
    signs = _signs()
    turned = np.empty((5, 2))
    turned[:, 0] = -vectors[:, 1]
    turned[:, 1] = vectors[:, 0]
    omega = rates @ qd
    positions = signs @ vectors
    jacobians = np.zeros((N_POINTS, 2, 4))
    biases = np.zeros((N_POINTS, 2))
    for point in range(N_POINTS):
        for term in range(5):
            sign = signs[point, term]
            if sign == 0.0:
                continue
            for axis in range(2):
                biases[point, axis] -= sign * omega[term] ** 2 * vectors[term, axis]
                for j in range(4):
                    jacobians[point, axis, j] += sign * rates[term, j] * turned[term, axis]
    return positions, jacobians, biases


@numba.njit(cache=True)
def reach(p: np.ndarray) -> float:
    """The farthest any point gets from the hook O1, m: no point is further from O1 than this."""
    return np.hypot(p[_HINGE_DEPTH], p[_HINGE_OFFSET]) + p[ARM_LENGTH]
