"""The continuous part of the hybrid system: the right-hand side and its contact forces.

With rigid contact a locked arm's coordinate is removed from the free ones (``active``)
and its stop force comes out of the constrained solve as a residual; with compliant
contact every arm is free and a Hunt-Crossley torque acts past a stop. The silo wall
acts as :mod:`siro.simulation.engine.wall` says: a force with compliant contact, a
constraint on each point resting on it with rigid contact.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import (
    ACCELERATION_ROW,
    FIXED,
    FORCING_ROW,
    INDEPENDENT,
    LEAF,
    SYMMETRIC,
    arm_column,
    reduced_equations,
    solve_active,
)
from siro.simulation.engine.records import (
    BODY,
    FREE,
    N_FORCES,
    SHOULDER,
    ContactLaw,
    Mode,
    System,
)
from siro.simulation.engine.drive import drive_forces, driven, driven_mass_and_forcing
from siro.simulation.engine.hook import expand_locked, hook_locked, lock_reduction
from siro.simulation.engine.wall import (
    add_compliant_forces,
    held_accelerations,
    in_contact,
)


@numba.njit(cache=True)
def contact_torque(alpha: float, alpha_dot: float, stops: np.ndarray, contact: ContactLaw) -> float:
    """Hunt-Crossley stop torque on one arm's coordinate, N m (zero out of contact)."""
    torque = 0.0
    for side, sign in ((SHOULDER, 1.0), (BODY, -1.0)):
        depth = sign * (alpha - stops[side])
        if depth > 0.0:
            rate = sign * alpha_dot
            power = depth ** contact.exponent
            force = contact.stiffness * power + contact.damping * power * rate
            torque -= sign * max(force, 0.0)
    return torque


@numba.njit(cache=True)
def active_columns(arm_mode: int, phase: np.ndarray) -> np.ndarray:
    """Which structural coordinates are free, given each arm's phase."""
    basis_size = 2 if arm_mode == FIXED else (3 if arm_mode == SYMMETRIC else 4)
    active = np.ones(basis_size, dtype=np.bool_)
    if arm_mode != FIXED:
        for arm in range(2):
            if phase[arm] != FREE:
                active[arm_column(arm_mode, arm)] = False
    return active


#: Rows of the scratch array of :func:`rates_into` (shape (WORK_ROWS, 4)): the reduced
#: mass matrix (rows 0-3, as :func:`~siro.model.equations.reduced_equations` and
#: :func:`~siro.model.equations.solve_active` lay it out), the reduced forcing, the
#: reduced accelerations, then an applied generalised force.
WORK_ROWS = 9  # rows 7 and 8 for the hook's lock (siro.simulation.engine.hook.SAVED_ROW)
_FORCING, _UDD, _APPLIED = FORCING_ROW, ACCELERATION_ROW, 6


@numba.njit(cache=True)
def new_work() -> np.ndarray:
    """A scratch array for :func:`rates_into`."""
    return np.empty((WORK_ROWS, 4))


@numba.njit(**LEAF)
def reduced_rates(y: np.ndarray, system: System, active: np.ndarray, work: np.ndarray, rates: np.ndarray,
                  row: int, forces: np.ndarray) -> None:
    """:func:`rates_into` where nothing but the stops acts (rigid stops, no wall force),
    the rate into ``rates[row]``: the engine's innermost call.

    Compiled without reference counting and making no view
    (:data:`~siro.model.equations.LEAF`). The generated reduced equations
    (:func:`~siro.model.equations.reduced_equations`) are solved with the held
    columns in ``work``; nothing is allocated. ``forces`` gets the stop torques on
    the held columns and zeros elsewhere.
    """
    arm_mode = system.arm_mode
    reduced_equations(system.model, arm_mode, y, system.p, work)
    if driven(system):
        add_drive(y, system, work)
    _solve(work, active, forces, system)
    _expand(y, arm_mode, work, rates, row)
    for i in range(active.shape[0], forces.shape[0]):
        forces[i] = 0.0


@numba.njit(**LEAF)
def _solve(work: np.ndarray, active: np.ndarray, forces: np.ndarray, system: System) -> None:
    """:func:`~siro.model.equations.solve_active`, on the merged columns while the hook is
    locked (:mod:`siro.simulation.engine.hook`), the forces in the unlocked layout."""
    if hook_locked(system):
        k = active.shape[0]
        lock_reduction(work, k)
        solve_active(work, active[1:], forces)  # psi's column stands for the merged one: free
        expand_locked(work, k, forces)
    else:
        solve_active(work, active, forces)


@numba.njit(**LEAF)
def add_drive(y: np.ndarray, system: System, work: np.ndarray) -> None:
    """``J^T`` of :func:`drive_forces` added to the reduced forcing in ``work``
    (``work[_APPLIED]`` used on the way)."""
    applied = work[_APPLIED]
    drive_forces(y, system, applied)
    forcing = work[_FORCING]
    forcing[0] += applied[0]
    forcing[1] += applied[1]
    if system.arm_mode == INDEPENDENT:
        forcing[2] += applied[2]
        forcing[3] += applied[3]
    elif system.arm_mode == SYMMETRIC:
        forcing[2] += applied[2] + applied[3]


@numba.njit(**LEAF)
def _expand(y: np.ndarray, arm_mode: int, work: np.ndarray, rates: np.ndarray, row: int) -> None:
    """The state's rate ``(qd, J udd)`` into ``rates[row]``, the reduced accelerations ``udd`` in ``work``."""
    for i in range(4):
        rates[row, i] = y[4 + i]
    rates[row, 4] = work[_UDD, 0]
    rates[row, 5] = work[_UDD, 1]
    if arm_mode == INDEPENDENT:
        rates[row, 6] = work[_UDD, 2]
        rates[row, 7] = work[_UDD, 3]
    elif arm_mode == SYMMETRIC:
        rates[row, 6] = rates[row, 7] = work[_UDD, 2]
    else:
        rates[row, 6] = rates[row, 7] = 0.0


@numba.njit(cache=True)
def rates_into(y: np.ndarray, system: System, active: np.ndarray, mode: Mode, work: np.ndarray,
               out: np.ndarray, forces: np.ndarray) -> None:
    """The state's rate into ``out`` (8,) and the contact forces into ``forces`` (N_FORCES,),
    the arms free where ``active`` and the points on the wall as ``mode`` says.

    ``forces`` holds the stop torques of the locked arms on the structural columns
    (``J^T (M qdd - f)``, zero on free columns), then from WALL_FORCES the wall's
    forces on each point while it rests on it with rigid contact. With rigid stops
    and no wall force this is :func:`reduced_rates`; compliant stops and a compliant
    wall add their torques to the reduced forcing; a point resting on the wall is
    held by the constrained solve of
    :func:`siro.simulation.engine.wall.held_accelerations` in full coordinates.
    """
    rates = out.reshape((1, 8))
    compliant = system.contact.compliant
    if system.wall.enabled and not compliant and in_contact(mode):
        q, qd = y[:4], y[4:]
        mass, forcing = driven_mass_and_forcing(y, system)
        qdd, held = held_accelerations(mass, forcing, q, qd, system, active, mode)
        out[:4] = qd
        out[4:] = qdd
        forces[:] = held
        return
    if not compliant:
        reduced_rates(y, system, active, work, rates, 0, forces)
        return
    arm_mode = system.arm_mode
    reduced_equations(system.model, arm_mode, y, system.p, work)
    if driven(system):
        add_drive(y, system, work)
    forcing = work[_FORCING]
    if arm_mode != FIXED:
        for arm in range(2):
            forcing[arm_column(arm_mode, arm)] += contact_torque(y[2 + arm], y[6 + arm], system.stops,
                                                                 system.contact)
    if system.wall.enabled:
        applied = work[_APPLIED]
        applied[:] = 0.0
        add_compliant_forces(y[:4], y[4:], system, applied)
        # the reduced form J^T Q of the wall's generalised force
        forcing[0] += applied[0]
        forcing[1] += applied[1]
        if arm_mode == INDEPENDENT:
            forcing[2] += applied[2]
            forcing[3] += applied[3]
        elif arm_mode == SYMMETRIC:
            forcing[2] += applied[2] + applied[3]
    _solve(work, active, forces, system)
    _expand(y, arm_mode, work, rates, 0)
    forces[active.shape[0]:] = 0.0


@numba.njit(cache=True)
def derivative_and_forces(y: np.ndarray, system: System, mode: Mode) -> tuple[np.ndarray, np.ndarray]:
    """``(derivative, forces)`` of :func:`rates_into` in new arrays, the arms as ``mode.active`` says."""
    out = np.empty(8)
    forces = np.empty(N_FORCES)
    rates_into(y, system, mode.active, mode, new_work(), out, forces)
    return out, forces


@numba.njit(cache=True)
def accelerations(y: np.ndarray, system: System, active: np.ndarray, mode: Mode) -> tuple[np.ndarray, np.ndarray]:
    """``(qdd, forces)`` of :func:`rates_into` in new arrays, the arms free where ``active``."""
    out = np.empty(8)
    forces = np.empty(N_FORCES)
    rates_into(y, system, active, mode, new_work(), out, forces)
    return out[4:], forces


@numba.njit(cache=True)
def derivative(y: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    """Time derivative of the state ``y = (q, qd)``, shape (8,)."""
    return derivative_and_forces(y, system, mode)[0]
