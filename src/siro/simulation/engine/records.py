"""The compiled engine's vocabulary: named flags and the small records it passes around.

numba compiles a ``typing.NamedTuple`` into a plain struct, so the records below cost
nothing at run time while every function reads ``system.contact.stiffness`` instead of
``contact[2]``: the long positional lists of the engine collapse into a few records.

* :class:`System`: what is integrated (model, arm kinematics, parameters, stops,
  contact law); fixed for a run.
* :class:`EngineSettings`: step control and capacities (integers as integers).
* :class:`Mode`: each arm's discrete state, mutated in place by the transitions.
* :class:`Step`: one accepted step's dense output, for event location.
* :class:`EventLog`: the event record arrays, one named field per column.

Units: rad, rad/s, s, N m and J.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import structural_basis

# -- flags -------------------------------------------------------------------------
# rigid contact: an arm's phase
FREE = 0
LOCKED_SHOULDER = 1
LOCKED_BODY = 2

# compliant contact: an arm's episode on a stop
OUT = 0
COMPRESSION = 1
RESTITUTION = 2
RESTING = 3

# the two stops of an arm (also the index into System.stops)
SHOULDER = 0
BODY = 1

# event kinds, and the arm of an event that concerns both arms
STOP_HIT = 0
LOCK = 1
UNLOCK = 2
BOTH_ARMS = 2

# why a run ended
OK = 0
TOO_MANY_EVENTS = 1
STEP_TOO_SMALL = 2
TOO_MANY_STEPS = 3
INTERRUPTED = 4
TIME_BUDGET = 5
STATUS_MESSAGES: dict[int, str] = {
    OK: "ok",
    TOO_MANY_EVENTS: "more events than the event capacity (chattering?)",
    STEP_TOO_SMALL: "step size fell below 1e-14 s (stiff or singular dynamics)",
    TOO_MANY_STEPS: "step limit reached",
    INTERRUPTED: "interrupted",
    TIME_BUDGET: "wall-time budget spent",
}

# The control array of a running loop (int64, CONTROL_SIZE entries), shared with the
# thread that waits for it (siro.simulation.hybrid): that thread writes a status into
# REQUEST (INTERRUPTED, or TIME_BUDGET for the case named in TARGET) and the loop
# stops at its next step with that status; the compiled entry points write the case
# they are running into CURRENT (-1 before: numba may still be compiling or loading),
# so that a budget is counted per case and from the start of the integration.
REQUEST = 0
TARGET = 1
CURRENT = 2
CONTROL_SIZE = 3

#: Number of event slots: two per arm (see :mod:`siro.simulation.engine.events`).
N_SLOTS = 4


class ContactLaw(NamedTuple):
    """How the stops act.

    Attributes
    ----------
    compliant : bool
        Hunt-Crossley contact (True) or rigid impacts with locking (False).
    restitution : float
        Rigid: Newton's coefficient of restitution.
    stiffness, exponent, damping : float
        Compliant: the torque ``k d^n (1 + c/k d')``, with ``k`` in N m/rad^n and
        ``damping = c`` in N m s/rad^(n+1).
    lock_velocity : float
        Rigid: a rebound slower than this (rad/s) is plastic and the arm locks.
    """

    compliant: bool
    restitution: float
    stiffness: float
    exponent: float
    damping: float
    lock_velocity: float


class System(NamedTuple):
    """The hybrid system of one run.

    Attributes
    ----------
    model, arm_mode : int
        See :mod:`siro.model.equations`.
    p : ndarray, shape (14,)
        Parameter vector.
    basis : ndarray, shape (4, k)
        ``structural_basis(arm_mode)``: the free coordinates as columns.
    stops : ndarray, shape (2,)
        ``(stop_angle, fold_angle)`` in rad, indexed by SHOULDER and BODY.
    contact : ContactLaw
    """

    model: int
    arm_mode: int
    p: np.ndarray
    basis: np.ndarray
    stops: np.ndarray
    contact: ContactLaw


class EngineSettings(NamedTuple):
    """Step control of one run (see :class:`siro.simulation.SolverSettings`).

    Attributes
    ----------
    rtol, atol : float
        DOP853 tolerances.
    first_step, max_step : float
        s.
    max_steps : int
        Accepted plus rejected steps before giving up.
    event_capacity : int
        Most events recorded.
    """

    rtol: float
    atol: float
    first_step: float
    max_step: float
    max_steps: int
    event_capacity: int


class Mode(NamedTuple):
    """Each arm's discrete state; the arrays are updated in place at events.

    Attributes
    ----------
    active : ndarray of bool, shape (k,)
        Which structural coordinates are free (rigid contact: not locked).
    phase : ndarray of int, shape (2,)
        Rigid contact: FREE, LOCKED_SHOULDER or LOCKED_BODY.
    contact_phase : ndarray of int, shape (2,)
        Compliant contact: OUT, COMPRESSION, RESTITUTION or RESTING.
    contact_stop : ndarray of int, shape (2,)
        Compliant contact: the stop of the current episode.
    open_event : ndarray of int, shape (2,)
        Compliant contact: the record of the episode's ``stop_hit``, -1 if none.
    """

    active: np.ndarray
    phase: np.ndarray
    contact_phase: np.ndarray
    contact_stop: np.ndarray
    open_event: np.ndarray


class Step(NamedTuple):
    """One accepted step, as event location needs it.

    Attributes
    ----------
    coefficients : ndarray
        DOP853 dense-output coefficients.
    y_old : ndarray, shape (8,)
        State at the step's start.
    h, t : float
        Step size and start time, s.
    """

    coefficients: np.ndarray
    y_old: np.ndarray
    h: float
    t: float


class EventLog(NamedTuple):
    """The engine's event records, row ``i`` the ``i``-th event.

    The field order is that of :meth:`siro.simulation.result.Event.from_records`.

    Attributes
    ----------
    time : ndarray, shape (capacity,)
        s.
    kind : ndarray of int
        STOP_HIT, LOCK or UNLOCK.
    arm : ndarray of int
        0, 1 or BOTH_ARMS.
    stop : ndarray of int
        SHOULDER or BODY.
    before, after : ndarray, shape (capacity, 8)
        States just before and just after.
    energy_lost : ndarray
        J.
    """

    time: np.ndarray
    kind: np.ndarray
    arm: np.ndarray
    stop: np.ndarray
    before: np.ndarray
    after: np.ndarray
    energy_lost: np.ndarray


@numba.njit(cache=True)
def new_system(model: int, arm_mode: int, p: np.ndarray, stops: np.ndarray, contact: ContactLaw) -> System:
    """A :class:`System`, with the structural basis of ``arm_mode`` worked out."""
    return System(model, arm_mode, p, structural_basis(arm_mode), stops, contact)


@numba.njit(cache=True)
def new_event_log(capacity: int) -> EventLog:
    """An :class:`EventLog` with room for ``capacity`` events."""
    return EventLog(
        np.empty(capacity), np.empty(capacity, dtype=np.int64), np.empty(capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.int64), np.empty((capacity, 8)), np.empty((capacity, 8)),
        np.empty(capacity),
    )


@numba.njit(cache=True)
def _append(log: EventLog, count: int, t: float, kind: int, arm: int, stop: int) -> bool:
    """Write an event's time, kind, arm and stop at ``count``; whether there was room for it."""
    if count >= log.time.shape[0]:
        return False
    log.time[count] = t
    log.kind[count] = kind
    log.arm[count] = arm
    log.stop[count] = stop
    return True


@numba.njit(cache=True)
def record_impact(log: EventLog, count: int, t: float, arm: int, stop: int, before: np.ndarray,
                  after: np.ndarray, lost: float) -> int:
    """Append a ``stop_hit``; returns the new count (past the capacity: counted, not kept)."""
    if _append(log, count, t, STOP_HIT, arm, stop):
        log.before[count] = before
        log.after[count] = after
        log.energy_lost[count] = lost
    return count + 1


@numba.njit(cache=True)
def record_transition(log: EventLog, count: int, t: float, kind: int, arm: int, stop: int,
                      y: np.ndarray) -> int:
    """Append an event of ``kind`` that leaves the state ``y`` as it is (no loss)."""
    if _append(log, count, t, kind, arm, stop):
        log.before[count] = y
        log.after[count] = y
        log.energy_lost[count] = 0.0
    return count + 1
