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
    FIXED,
    SYMMETRIC,
    arm_column,
    constrained_accelerations,
    mass_and_forcing,
)
from siro.simulation.engine.records import (
    BODY,
    FREE,
    SHOULDER,
    ContactLaw,
    Mode,
    System,
)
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


@numba.njit(cache=True)
def accelerations(y: np.ndarray, system: System, active: np.ndarray, mode: Mode) -> tuple[np.ndarray, np.ndarray]:
    """``(qdd, forces)`` at state ``y = (q, qd)``, the arms free where ``active`` and the
    points on the wall as ``mode`` says.

    ``forces`` is the residual of ``constrained_accelerations`` (the stop torques of the
    locked arms), followed from WALL_FORCES by the wall's forces on each point while a
    point rests on it with rigid contact.
    """
    q = y[:4]
    qd = y[4:]
    mass, forcing = mass_and_forcing(system.model, q, qd, system.p)
    if system.contact.compliant and system.arm_mode != FIXED:
        for arm in range(2):
            forcing[2 + arm] += contact_torque(q[2 + arm], qd[2 + arm], system.stops, system.contact)
    if system.wall.enabled:
        if system.contact.compliant:
            add_compliant_forces(q, qd, system, forcing)
        elif in_contact(mode):
            return held_accelerations(mass, forcing, q, qd, system, active, mode)
    return constrained_accelerations(mass, forcing, system.basis, active, np.zeros(system.basis.shape[1]))


@numba.njit(cache=True)
def derivative_and_forces(y: np.ndarray, system: System, mode: Mode) -> tuple[np.ndarray, np.ndarray]:
    """``(derivative, forces)``: the state's rate and the contact forces (:func:`accelerations`).

    One solve gives both; the engine uses the forces for the event functions at the
    points where it needs the derivative anyway.
    """
    qdd, residual = accelerations(y, system, mode.active, mode)
    out = np.empty(8)
    out[:4] = y[4:]
    out[4:] = qdd
    return out, residual


@numba.njit(cache=True)
def derivative(y: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    """Time derivative of the state ``y = (q, qd)``, shape (8,)."""
    return derivative_and_forces(y, system, mode)[0]
