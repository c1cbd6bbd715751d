"""Numeric equations of motion and their reductions, callable from compiled code.

Every variant of the planar model is the four-coordinate system
``M(q) q'' = f(q, q') + Q`` of a generated model (:mod:`siro.model.generated`)
restricted to a *structural basis* ``J`` (constant, shape ``(4, k)``):

* ``independent`` arms: ``J = I`` (coordinates theta, psi, alpha1, alpha2);
* ``symmetric`` arms, ``alpha1 = alpha2``: ``J = [e0, e1, e2 + e3]``;
* ``fixed`` arms: ``J = [e0, e1]`` (the 2-DOF double pendulum at the given alpha).

With ``q' = J u`` the reduced equations are ``J^T M J u' = J^T f + J^T Q``: exact,
because ``J`` is constant. On top of that, any structural coordinate can be
*prescribed* (a locked arm: zero acceleration; a driven arm: a given ``alpha''(t)``);
:func:`constrained_accelerations` then returns the generalised torque that the stop
or the actuator must supply, which is how stop forces and drive torques are computed.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.generated import paper_eq6, rigid_body

RIGID_BODY = 0
PAPER_EQ6 = 1
MODEL_IDS: dict[str, int] = {"rigid-body": RIGID_BODY, "paper": PAPER_EQ6}

#: How the engine's innermost functions are compiled: without numba's reference counting.
#: Every call counts, atomically, a reference for each array it takes (and each view it
#: makes), and on the engine's right-hand side those counts cost more than the
#: equations (measured: 60 % of a run's time in ``NRT_incref``/``NRT_decref``). A leaf
#: function that allocates nothing and keeps no array needs none: its caller holds them.
LEAF = {"cache": True, "_nrt": False}

INDEPENDENT = 0
SYMMETRIC = 1
FIXED = 2
ARM_MODES: dict[str, int] = {"independent": INDEPENDENT, "symmetric": SYMMETRIC, "fixed": FIXED}


@numba.njit(cache=True)
def mass_and_forcing(model: int, q: np.ndarray, qd: np.ndarray, p: np.ndarray):
    """``(M, f)`` of the chosen model, shapes (4, 4) and (4,), without contact torques."""
    if model == PAPER_EQ6:
        return paper_eq6.mass_matrix(q, p), paper_eq6.forcing(q, qd, p)
    return rigid_body.mass_matrix(q, p), rigid_body.forcing(q, qd, p)


#: The rows of the work array of :func:`reduced_equations` and :func:`solve_active`
#: (shape (>= 6, 4)): rows 0-3 the reduced mass matrix, then the reduced forcing, then
#: the reduced accelerations.
FORCING_ROW = 4
ACCELERATION_ROW = 5


@numba.njit(**LEAF)
def reduced_equations(model: int, arm_mode: int, y: np.ndarray, p: np.ndarray, work: np.ndarray) -> None:
    """``J^T M J`` and ``J^T f`` of an arm mode at the state ``y = (q, qd)``, into ``work``:
    the mass matrix's upper triangle in ``work[:k, :k]``, the forcing in
    ``work[FORCING_ROW, :k]``, without contact torques.

    The generated ``reduced_*`` functions: reduced at derivation time and allocation
    free, so this is the engine's right-hand side (the same equations as
    :func:`mass_and_forcing` restricted to :func:`structural_basis`, with both
    symmetric arms at one angle and fixed arms at rest).
    """
    if model == PAPER_EQ6:
        if arm_mode == INDEPENDENT:
            paper_eq6.reduced_independent(y, p, work)
        elif arm_mode == SYMMETRIC:
            paper_eq6.reduced_symmetric(y, p, work)
        else:
            paper_eq6.reduced_fixed(y, p, work)
    elif arm_mode == INDEPENDENT:
        rigid_body.reduced_independent(y, p, work)
    elif arm_mode == SYMMETRIC:
        rigid_body.reduced_symmetric(y, p, work)
    else:
        rigid_body.reduced_fixed(y, p, work)


@numba.njit(**LEAF)
def solve_active(work: np.ndarray, active: np.ndarray, residual: np.ndarray) -> None:
    """Reduced accelerations with the inactive coordinates held (zero acceleration), in place.

    Parameters
    ----------
    work : ndarray, shape (>= 6, 4)
        In: ``J^T M J`` in the upper triangle of ``work[:k, :k]`` and ``J^T f`` plus
        the applied generalised torques in ``work[FORCING_ROW]`` (:func:`reduced_equations`).
        Out: the reduced accelerations in ``work[ACCELERATION_ROW]``, zero where
        inactive; the lower triangle of the active block holds its Cholesky factor.
    active : ndarray of bool, shape (k,)
    residual : ndarray, shape (>= k,)
        Out: zero where active; where inactive the generalised torque that holds the
        coordinate, ``(J^T M J udd - J^T f)`` (as :func:`constrained_accelerations`).
    """
    k = active.shape[0]
    f, u = FORCING_ROW, ACCELERATION_ROW  # rows, not views: a view costs two atomic reference counts
    if k == 2 and active[0] and active[1]:
        # the double pendulum of fixed or locked arms, by Cramer's rule
        a, b, d = work[0, 0], work[0, 1], work[1, 1]
        determinant = a * d - b * b
        if determinant <= 0.0:
            raise ValueError("mass matrix is not positive definite")
        work[u, 0] = (d * work[f, 0] - b * work[f, 1]) / determinant
        work[u, 1] = (a * work[f, 1] - b * work[f, 0]) / determinant
        residual[0] = residual[1] = 0.0
        return
    # Cholesky of the active block into the lower triangle, reading the upper one
    for i in range(k):
        if not active[i]:
            continue
        for j in range(i + 1):
            if not active[j]:
                continue
            acc = work[j, i]
            for m in range(j):
                if active[m]:
                    acc -= work[i, m] * work[j, m]
            if i == j:
                if acc <= 0.0:
                    raise ValueError("mass matrix is not positive definite")
                work[i, i] = np.sqrt(acc)
            else:
                work[i, j] = acc / work[j, j]
    for i in range(k):
        work[u, i] = 0.0
        if active[i]:
            acc = work[f, i]
            for m in range(i):
                if active[m]:
                    acc -= work[i, m] * work[u, m]
            work[u, i] = acc / work[i, i]
    for i in range(k - 1, -1, -1):
        if active[i]:
            acc = work[u, i]
            for m in range(i + 1, k):
                if active[m]:
                    acc -= work[m, i] * work[u, m]
            work[u, i] = acc / work[i, i]
    # a held coordinate's row of the mass matrix is untouched (upper triangle, or below
    # the diagonal in a column the factor skips)
    for c in range(k):
        residual[c] = 0.0
        if not active[c]:
            acc = -work[f, c]
            for b in range(k):
                if active[b]:
                    acc += (work[c, b] if c <= b else work[b, c]) * work[u, b]
            residual[c] = acc


@numba.njit(**LEAF)
def total_energy(model: int, q: np.ndarray, qd: np.ndarray, p: np.ndarray) -> float:
    """Kinetic plus potential energy of the chosen model, J (zero potential at O0)."""
    if model == PAPER_EQ6:
        return paper_eq6.energy(q, qd, p)
    return rigid_body.energy(q, qd, p)


@numba.njit(cache=True)
def structural_basis(arm_mode: int) -> np.ndarray:
    """The constant basis ``J`` of an arm mode, shape (4, k) with k = 4, 3 or 2."""
    if arm_mode == INDEPENDENT:
        return np.eye(4)
    if arm_mode == SYMMETRIC:
        basis = np.zeros((4, 3))
        basis[0, 0] = 1.0
        basis[1, 1] = 1.0
        basis[2, 2] = 1.0
        basis[3, 2] = 1.0
        return basis
    basis = np.zeros((4, 2))
    basis[0, 0] = 1.0
    basis[1, 1] = 1.0
    return basis


@numba.njit(**LEAF)
def arm_column(arm_mode: int, arm: int) -> int:
    """The structural column that moves ``arm`` (0 or 1); -1 when the arms are fixed."""
    if arm_mode == INDEPENDENT:
        return 2 + arm
    if arm_mode == SYMMETRIC:
        return 2
    return -1


@numba.njit(cache=True)
def solve_spd(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve a small (at most 4 x 4) symmetric positive-definite system: :func:`solve_active`
    with every coordinate free, in a new work array (its upper triangle read)."""
    n = rhs.shape[0]
    work = np.empty((ACCELERATION_ROW + 1, 4))
    work[:n, :n] = matrix
    work[FORCING_ROW, :n] = rhs
    solve_active(work, np.ones(n, dtype=np.bool_), np.empty(n))
    return work[ACCELERATION_ROW, :n].copy()


@numba.njit(cache=True)
def constrained_accelerations(
    mass: np.ndarray,
    forcing: np.ndarray,
    basis: np.ndarray,
    active: np.ndarray,
    prescribed: np.ndarray,
):
    """Accelerations with the inactive structural coordinates prescribed.

    Parameters
    ----------
    mass, forcing : ndarray, shapes (4, 4) and (4,)
        ``M`` and ``f`` (plus any applied generalised torques) at the current state.
    basis : ndarray, shape (4, k)
        The structural basis ``J``.
    active : ndarray of bool, shape (k,)
        Which structural coordinates follow the dynamics.
    prescribed : ndarray, shape (k,)
        Accelerations of the inactive coordinates (ignored where active), rad/s^2.

    Returns
    -------
    qdd : ndarray, shape (4,)
        Accelerations of (theta, psi, alpha1, alpha2).
    residual : ndarray, shape (k,)
        ``J^T (M qdd - f)``: zero on active coordinates; on the others the generalised
        torque (N m) that the stop or actuator applies to produce the motion.
    """
    # Explicit loops: with k <= 4 and a basis of 0/1 entries, BLAS calls and temporary
    # arrays cost several times the arithmetic (this is the engine's innermost call).
    k = basis.shape[1]
    reduced_mass = np.zeros((k, k))
    reduced_forcing = np.zeros(k)
    for a in range(k):
        for i in range(4):
            if basis[i, a] == 0.0:
                continue
            reduced_forcing[a] += basis[i, a] * forcing[i]
            for b in range(k):
                for j in range(4):
                    if basis[j, b] != 0.0:
                        reduced_mass[a, b] += basis[i, a] * mass[i, j] * basis[j, b]
    udd = np.empty(k)
    free = np.empty(k, dtype=np.int64)
    n_free = 0
    for c in range(k):
        if active[c]:
            free[n_free] = c
            n_free += 1
            udd[c] = 0.0
        else:
            udd[c] = prescribed[c]
    if n_free > 0:
        block = np.empty((n_free, n_free))
        rhs = np.empty(n_free)
        for a in range(n_free):
            rhs[a] = reduced_forcing[free[a]]
            for c in range(k):
                if not active[c]:
                    rhs[a] -= reduced_mass[free[a], c] * udd[c]
            for b in range(n_free):
                block[a, b] = reduced_mass[free[a], free[b]]
        solution = solve_spd(block, rhs)
        for a in range(n_free):
            udd[free[a]] = solution[a]
    qdd = np.zeros(4)
    residual = np.empty(k)
    for a in range(k):
        for i in range(4):
            qdd[i] += basis[i, a] * udd[a]
        acc = -reduced_forcing[a]
        for b in range(k):
            acc += reduced_mass[a, b] * udd[b]
        residual[a] = acc
    return qdd, residual
