"""Rigid stops: impacts with restitution, locking and release.

With rigid contact an arm is FREE, LOCKED_SHOULDER or LOCKED_BODY:

* free -> a stop is reached: a generalised impulse along that arm's coordinate
  reverses its rate with restitution ``e`` (Newton's law); other locked arms take an
  impulsive reaction, and are released if it would have to pull (a two-contact
  complementarity solved exactly). If the rebound is below ``lock_velocity`` the
  impact is plastic and the arm locks, provided the stop force it then needs presses
  (otherwise it leaves the stop at rest): this is what ends a Zeno sequence of
  shrinking bounces after finitely many events.
* locked -> the stop force (the generalised constraint torque, from
  :func:`siro.model.equations.constrained_accelerations`) crosses zero, i.e. would
  turn tensile: the arm is released with zero rate (:func:`release`).
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import (
    FIXED,
    SYMMETRIC,
    arm_column,
    mass_and_forcing,
    solve_spd,
    total_energy,
)
from siro.simulation.engine.dynamics import accelerations, active_columns
from siro.simulation.engine.records import (
    BODY,
    BOTH_ARMS,
    FREE,
    LOCK,
    LOCKED_BODY,
    LOCKED_SHOULDER,
    PHASE,
    SHOULDER,
    UNLOCK,
    EventLog,
    Mode,
    System,
    record_impact,
    record_transition,
)

SIMULTANEOUS_ANGLE = 1e-9  # rad: another arm this close to its stop hits with the first


@numba.njit(cache=True)
def impulse(y: np.ndarray, system: System, columns: np.ndarray, targets: np.ndarray,
            n_targets: int) -> tuple[np.ndarray, np.ndarray]:
    """Apply the generalised impulse that sets the rates of ``columns`` to ``targets``.

    Returns ``(new_y, impulses)``; impulses are generalised (N m s) along each column.
    """
    basis = system.basis
    q = y[:4]
    mass, _ = mass_and_forcing(system.model, q, y[4:], system.p)
    reduced = basis.T @ mass @ basis
    k = basis.shape[1]
    u = np.zeros(k)
    # reduced rates: the structural coordinates are columns of J with unit entries
    for c in range(k):
        for row in range(4):
            if basis[row, c] != 0.0:
                u[c] = y[4 + row]
                break
    inverse = np.empty((k, k))
    for c in range(k):
        unit = np.zeros(k)
        unit[c] = 1.0
        inverse[:, c] = solve_spd(reduced, unit)
    schur = np.empty((n_targets, n_targets))
    rhs = np.empty(n_targets)
    for a in range(n_targets):
        rhs[a] = targets[a] - u[columns[a]]
        for b in range(n_targets):
            schur[a, b] = inverse[columns[a], columns[b]]
    impulses = solve_spd(schur, rhs)
    delta_u = np.zeros(k)
    for a in range(n_targets):
        delta_u += inverse[:, columns[a]] * impulses[a]
    new_y = y.copy()
    new_y[4:] = y[4:] + basis @ delta_u
    return new_y, impulses


@numba.njit(cache=True)
def holds(y: np.ndarray, system: System, phase: np.ndarray, arm: int, mode: Mode) -> bool:
    """Whether a locked ``arm`` (its ``phase`` already set) is pressed on its stop, the
    points on the wall as ``mode`` says."""
    active = active_columns(system.arm_mode, phase)
    _, residual = accelerations(y, system, active, mode)
    force = residual[arm_column(system.arm_mode, arm)]
    return force <= 0.0 if phase[arm] == LOCKED_SHOULDER else force >= 0.0


@numba.njit(cache=True)
def _hitting_arms(y: np.ndarray, arm: int, stop_side: int, system: System,
                  phase: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(hitting, sides)``: which arms take part in an impact of ``arm``, and on which stop.

    With independent arms the other one hits too if it is free, within
    ``SIMULTANEOUS_ANGLE`` of a stop and moving into it.
    """
    hitting = np.zeros(2, dtype=np.bool_)
    hitting[arm] = True
    sides = np.array([stop_side, stop_side])
    if system.arm_mode != SYMMETRIC:
        other = 1 - arm
        for side, sign in ((SHOULDER, 1.0), (BODY, -1.0)):
            if phase[other] == FREE and abs(y[2 + other] - system.stops[side]) <= SIMULTANEOUS_ANGLE \
                    and sign * y[6 + other] > 0.0:
                hitting[other] = True
                sides[other] = side
    return hitting, sides


@numba.njit(cache=True)
def _impact_velocities(y: np.ndarray, system: System, phase: np.ndarray,
                       hitting: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(after, locked_now)``: the rates after the impact and which arms stay locked.

    The hitting arms get Newton's rebound (or rest, below the lock velocity); the
    locked ones are held at rest, and those whose impulsive reaction would pull are
    released and the impulse solved again.
    """
    n_arms = 1 if system.arm_mode == SYMMETRIC else 2
    basis = system.basis
    e = system.contact.restitution
    lock_velocity = system.contact.lock_velocity
    locked_now = phase.copy()
    held = phase.copy()
    held_after = y
    for attempt in range(2):
        columns = np.empty(2, dtype=np.int64)
        targets = np.empty(2)
        n = np.int64(0)  # not Literal[int](0): see loop.run's count
        for a in range(n_arms):
            column = arm_column(system.arm_mode, a)
            if hitting[a]:
                rebound = -e * y[6 + a]
                if abs(rebound) < lock_velocity:
                    rebound = 0.0
                columns[n], targets[n] = column, rebound
                n += 1
            elif locked_now[a] != FREE:
                columns[n], targets[n] = column, 0.0
                n += 1
        after, impulses = impulse(y, system, columns, targets, n)
        for a in range(n):
            # the solve meets each target to round-off; make rest exact
            if targets[a] == 0.0:
                for row in range(4):
                    if basis[row, columns[a]] != 0.0:
                        after[4 + row] = 0.0
        if attempt == 1:
            # A release that leaves the arm slower than the lock velocity is round-off in the
            # impulsive reaction, not a real release: keep the arm locked (this is what stops
            # two arms on opposite stops from releasing each other in turn forever).
            for a in range(n_arms):
                if held[a] != FREE and locked_now[a] == FREE and abs(after[6 + a]) < lock_velocity:
                    locked_now[:] = held
                    after = held_after
            break
        released = False
        n = 0
        for a in range(n_arms):
            if hitting[a]:
                n += 1
            elif locked_now[a] != FREE:
                pulls = impulses[n] > 0.0 if locked_now[a] == LOCKED_SHOULDER else impulses[n] < 0.0
                if pulls:
                    locked_now[a] = FREE
                    released = True
                n += 1
        if not released:
            break
        held_after = after
    return after, locked_now


@numba.njit(cache=True)
def rigid_impact(y: np.ndarray, arm: int, stop_side: int, system: System, mode: Mode,
                 log: EventLog, count: int, t: float) -> tuple[np.ndarray, int]:
    """Impact of ``arm`` on ``stop_side`` at ``t``; updates the arms' phases in ``mode`` in place.

    Records the ``stop_hit`` and any release or lock it causes; returns
    ``(state after, event count)``.
    """
    phase = mode.ints[PHASE, :2]
    symmetric = system.arm_mode == SYMMETRIC
    n_arms = 1 if symmetric else 2
    hitting, sides = _hitting_arms(y, arm, stop_side, system, phase)
    y = y.copy()
    for a in range(2):
        if hitting[a] or (symmetric and a == 1):
            y[2 + a] = system.stops[sides[a]]
    before = y.copy()
    energy_before = total_energy(system.model, y[:4], y[4:], system.p)
    after, locked_now = _impact_velocities(y, system, phase, hitting)
    hit_arm = BOTH_ARMS if symmetric or (hitting[0] and hitting[1]) else arm
    lost = energy_before - total_energy(system.model, after[:4], after[4:], system.p)
    count = record_impact(log, count, t, hit_arm, stop_side, before, after, lost)
    for a in range(n_arms):
        if phase[a] != FREE and locked_now[a] == FREE:
            count = record_transition(log, count, t, UNLOCK, a, SHOULDER if phase[a] == LOCKED_SHOULDER else BODY,
                                      after)
            phase[a] = FREE
    for a in range(n_arms):
        if hitting[a] and after[6 + a] == 0.0 and phase[a] == FREE:
            trial = phase.copy()
            trial[a] = LOCKED_SHOULDER if sides[a] == SHOULDER else LOCKED_BODY
            if symmetric:
                trial[1] = trial[0]
            if holds(after, system, trial, a, mode):
                phase[:] = trial
                count = record_transition(log, count, t, LOCK, BOTH_ARMS if symmetric else a, sides[a], after)
    return after, count


@numba.njit(cache=True)
def release(y: np.ndarray, arm: int, system: System, phase: np.ndarray, log: EventLog, count: int,
            t: float) -> int:
    """A locked ``arm``'s stop force turned tensile (or the wall pulls it off): free it at
    rest; returns the event count."""
    stop_side = SHOULDER if phase[arm] == LOCKED_SHOULDER else BODY
    symmetric = system.arm_mode == SYMMETRIC
    count = record_transition(log, count, t, UNLOCK, BOTH_ARMS if symmetric else arm, stop_side, y)
    phase[arm] = FREE
    if symmetric:
        phase[1] = FREE
    return count


@numba.njit(cache=True)
def initial_phase(y: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    """Arms that start on a stop are locked there if the stop presses on them (``mode``: the wall's contacts)."""
    phase = np.zeros(2, dtype=np.int64)
    if system.arm_mode == FIXED or system.contact.compliant:
        return phase
    for arm in range(1 if system.arm_mode == SYMMETRIC else 2):
        for side, locked in ((SHOULDER, LOCKED_SHOULDER), (BODY, LOCKED_BODY)):
            if y[2 + arm] == system.stops[side] and y[6 + arm] == 0.0:
                trial = phase.copy()
                trial[arm] = locked
                if system.arm_mode == SYMMETRIC:
                    trial[1] = locked
                if holds(y, system, trial, arm, mode):
                    phase[:] = trial
    return phase
