"""The hook lock: cable and body turned as one, ``psi - theta`` held (issue 13's rigid connection).

While ``system.drive[HOOK_LOCKED]`` is set, every right-hand side solves the reduced
equations on the arm mode's columns with the first two (theta, psi) merged into one,
``u_theta = u_psi = v_0`` (:func:`lock_reduction`, then :func:`expand_locked`): the
basis ``J T`` with ``T = [[1, 0], [1, 0], [0, I]]``, so ``T^T (J^T M J) T`` and
``T^T J^T f`` (``siro.model.actuation.hook_locked_basis`` is the same basis). The
forces come back in the unlocked layout, the lock's torque ``lambda`` on the psi
column and ``-lambda`` on theta's (``J^T (M qdd - f) = C^T lambda`` with the
constraint ``C = (-1, 1, 0, ...)``), so every reader of the stop forces is unchanged.

Locking is a perfectly plastic impulse that takes ``psi' - theta'`` to zero with the
locked arms held (:func:`lock`, a ``hook_lock`` event with its energy loss: zero when
it locks at a zero relative rate); releasing (:func:`release`, ``hook_release``)
changes no rate.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import ACCELERATION_ROW, FORCING_ROW, LEAF, mass_and_forcing, solve_spd
from siro.simulation.engine.records import (
    HOOK,
    HOOK_LOCK,
    HOOK_LOCKED,
    HOOK_RELEASE,
    NO_ARM,
    EventLog,
    System,
    record_transition,
)

#: Rows of the engine's work array (:mod:`siro.simulation.engine.dynamics`) where the
#: lock keeps the unlocked psi row of ``J^T M J`` and ``J^T f``'s psi entry.
SAVED_ROW, SAVED_FORCE = 7, 8


@numba.njit(**LEAF)
def hook_locked(system: System) -> bool:
    """Whether the hook joint is locked."""
    return system.drive[HOOK_LOCKED] > 0.0


@numba.njit(**LEAF)
def _entry(work: np.ndarray, a: int, b: int) -> float:
    """``(J^T M J)[a, b]`` from the upper triangle the generated code writes."""
    return work[a, b] if a <= b else work[b, a]


@numba.njit(**LEAF)
def lock_reduction(work: np.ndarray, k: int) -> None:
    """``T^T K T`` and ``T^T f`` in place of ``K = J^T M J`` (upper triangle, k x k) and ``f``;
    the unlocked psi row and force kept in SAVED_ROW and SAVED_FORCE."""
    for b in range(k):
        work[SAVED_ROW, b] = _entry(work, 1, b)
    work[SAVED_FORCE, 0] = work[FORCING_ROW, 1]
    # row 0 first, each entry from columns not yet overwritten, then the arms' block
    merged = work[0, 0] + 2.0 * work[0, 1] + work[1, 1]
    work[0, 0] = merged
    for j in range(1, k - 1):
        work[0, j] = work[0, j + 1] + work[1, j + 1]
    for i in range(1, k - 1):
        for j in range(i, k - 1):
            work[i, j] = work[i + 1, j + 1]
    work[FORCING_ROW, 0] = work[FORCING_ROW, 0] + work[FORCING_ROW, 1]
    for j in range(1, k - 1):
        work[FORCING_ROW, j] = work[FORCING_ROW, j + 1]


@numba.njit(**LEAF)
def expand_locked(work: np.ndarray, k: int, forces: np.ndarray) -> None:
    """The locked solve's accelerations and forces back in the unlocked layout: ``u = T v``,
    the arms' stop forces one column on, and the lock's torque on theta and psi."""
    for i in range(k - 1, 1, -1):
        work[ACCELERATION_ROW, i] = work[ACCELERATION_ROW, i - 1]
        forces[i] = forces[i - 1]
    work[ACCELERATION_ROW, 1] = work[ACCELERATION_ROW, 0]
    torque = -work[SAVED_FORCE, 0]
    for b in range(k):
        torque += work[SAVED_ROW, b] * work[ACCELERATION_ROW, b]
    forces[0] = -torque
    forces[1] = torque


@numba.njit(cache=True)
def lock(y: np.ndarray, system: System, active: np.ndarray, log: EventLog, count: int,
         t: float) -> tuple[np.ndarray, int]:
    """Lock the hook at ``(t, y)``: the plastic impulse on the structural rates with the
    ``active`` columns free (the locked arms held); returns ``(state after, count)``."""
    basis = system.basis
    k = basis.shape[1]
    mass, _ = mass_and_forcing(system.model, y[:4], y[4:], system.p)
    reduced = basis.T @ mass @ basis
    u = np.zeros(k)
    for c in range(k):  # the structural columns are unit columns of J
        for row in range(4):
            if basis[row, c] != 0.0:
                u[c] = y[4 + row]
                break
    # the free columns of the locked basis, as a matrix T: v0 turns cable and body, then the free arms
    n = 1
    for c in range(2, k):
        if active[c]:
            n += 1
    merge = np.zeros((k, n))
    merge[0, 0] = merge[1, 0] = 1.0
    column = 1
    for c in range(2, k):
        if active[c]:
            merge[c, column] = 1.0
            column += 1
    v = solve_spd(merge.T @ reduced @ merge, merge.T @ (reduced @ u))
    after = merge @ v
    lost = 0.5 * (u @ reduced @ u - after @ reduced @ after)
    new_y = y.copy()
    new_y[4:] = basis @ after
    system.drive[HOOK_LOCKED] = 1.0
    count = record_transition(log, count, t, HOOK_LOCK, NO_ARM, HOOK, y)
    if count <= log.time.shape[0]:
        log.after[count - 1] = new_y
        log.energy_lost[count - 1] = lost
    return new_y, count


@numba.njit(cache=True)
def release(y: np.ndarray, system: System, log: EventLog, count: int, t: float) -> int:
    """Release the hook's lock at ``(t, y)`` (no rate changes); returns the event count."""
    system.drive[HOOK_LOCKED] = 0.0
    return record_transition(log, count, t, HOOK_RELEASE, NO_ARM, HOOK, y)
