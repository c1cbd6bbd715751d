"""The compiled engine's vocabulary: named flags and the small records it passes around.

numba compiles a ``typing.NamedTuple`` into a plain struct, so the records below cost
nothing at run time while every function reads ``system.contact.stiffness`` instead of
``contact[2]``: the long positional lists of the engine collapse into a few records.

* :class:`System`: what is integrated (model, arm kinematics, parameters, stops,
  contact law, silo wall); fixed for a run.
* :class:`EngineSettings`: step control and capacities (integers as integers).
* :class:`Mode`: each arm's and each contact point's discrete state, mutated in
  place by the transitions.
* :class:`Step`: one accepted step's dense output, for event location.
* :class:`EventLog`: the event record arrays, one named field per column.

Units: rad, rad/s, s, N m and J; m, m/s, N and N s for the wall.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.contact_points import N_POINTS, POINT_ARMS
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

# rigid wall contact: a point's phase (compliant wall contact uses OUT, COMPRESSION
# and RESTITUTION above)
AWAY = 0
STICKING = 1
SLIDING = 2
LEAVING = 3  # just off the wall (a bounce, a leave): not yet clear of it by CONTACT_DEPTH

# what an event concerns: the two stops of an arm (also the index into
# System.stops), then the two walls, then the hook's lock
SHOULDER = 0
BODY = 1
RIGHT_WALL = 2
LEFT_WALL = 3
HOOK = 4

# event kinds, and the arm of an event that concerns both arms or neither (a point
# of the body on the wall)
STOP_HIT = 0
LOCK = 1
UNLOCK = 2
WALL_HIT = 3
WALL_LEAVE = 4
WALL_STICK = 5
WALL_SLIP = 6
HOOK_LOCK = 7
HOOK_RELEASE = 8
BOTH_ARMS = 2
NO_ARM = 3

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

#: The event slots (see :mod:`siro.simulation.engine.events`): two per arm, then two
#: per contact point from WALL_SLOTS on.
WALL_SLOTS = 4
N_SLOTS = WALL_SLOTS + 2 * N_POINTS
#: Where the forces of the engine's force vector start for the wall: the stop torques
#: take its first four entries, then each point has its normal force and its
#: tangential (friction) force (see :func:`siro.simulation.engine.dynamics.accelerations`).
WALL_FORCES = 4
N_FORCES = WALL_FORCES + 2 * N_POINTS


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


class WallLaw(NamedTuple):
    """The silo wall of a run, in the swing plane.

    Attributes
    ----------
    enabled : bool
        Whether there is a wall (False: free space, the engine of before the wall).
    right, left : float
        Distances of the wall lines ``x = right`` and ``x = -left`` from the cable
        pivot, m.
    friction : float
        Coulomb coefficient between a point and the wall.
    restitution : float
        Rigid: Newton's coefficient of the normal speed.
    stiffness, exponent, damping : float
        Compliant: the normal force ``k d^n + c d^n d'`` on a penetration ``d`` (m),
        ``k`` in N/m^n and ``c`` in N s/m^(n+1).
    rest_speed : float
        Rigid: a rebound slower than this (m/s) is plastic and the point stays on
        the wall (sticking or sliding), which ends a Zeno sequence of bounces.
    slip_speed : float
        Compliant: the sliding speed (m/s) over which the friction force reaches its
        Coulomb value ``mu N`` (``mu N v / sqrt(v^2 + slip_speed^2)``).
    """

    enabled: bool
    right: float
    left: float
    friction: float
    restitution: float
    stiffness: float
    exponent: float
    damping: float
    rest_speed: float
    slip_speed: float


#: Where ``System.drive`` keeps the hanging point's position, after the three inputs,
#: and whether the hook is locked (1.0: ``psi - theta`` held, :mod:`siro.simulation.engine.hook`).
HANGING_POINT = 3
HOOK_LOCKED = 4
DRIVE_SIZE = 5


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
    wall : WallLaw
    drive : ndarray, shape (DRIVE_SIZE,)
        What the actuators apply now: the hinge torques ``tau1, tau2`` (N m, positive
        opens the arm) and the hanging point's acceleration ``x_p''`` (m/s^2), then
        the hanging point's position at the last tick (m, at HANGING_POINT: the walls
        are that much nearer on its side, until the next tick), and at HOOK_LOCKED
        1.0 while the hook joint is locked; zero in a passive run, written by a
        controller's ticks (:mod:`siro.simulation.engine.controller`).
    """

    model: int
    arm_mode: int
    p: np.ndarray
    basis: np.ndarray
    stops: np.ndarray
    contact: ContactLaw
    wall: WallLaw
    drive: np.ndarray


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


#: The rows of :attr:`Mode.ints` (int64, shape (INT_ROWS, N_POINTS)): an arm's rows in
#: columns 0 and 1, a contact point's in its column.
PHASE = 0  # rigid stops: FREE, LOCKED_SHOULDER or LOCKED_BODY
CONTACT_PHASE = 1  # compliant stops: OUT, COMPRESSION, RESTITUTION or RESTING
CONTACT_STOP = 2  # compliant stops: the stop of the current episode
OPEN_EVENT = 3  # compliant stops: the record of the episode's stop_hit, -1 if none
WALL_PHASE = 4  # rigid wall: AWAY, STICKING, SLIDING or LEAVING; compliant: OUT, COMPRESSION or RESTITUTION
WALL_SIDE = 5  # RIGHT_WALL or LEFT_WALL: the wall of the current contact
WALL_EVENT = 6  # the record of the contact's wall_hit, -1 if none is open
INT_ROWS = 7
#: The rows of :attr:`Mode.floats` (float64, shape (FLOAT_ROWS, N_POINTS)), a point's in its column.
SLIDE = 0  # rigid wall, sliding: the sign of the point's vertical velocity
PEAK_FORCE = 1  # the largest normal force of the open contact so far, N
LEAVE_GAP = 2  # rigid wall, LEAVING: the point's gap when it came off the wall, m
FLOAT_ROWS = 3


class Mode(NamedTuple):
    """Each arm's and each contact point's discrete state; the arrays are updated in place at events.

    Two tables with named rows instead of an array per quantity: numba counts a
    reference for every array of a record at every call that takes it, and the
    per-step functions all take the mode (three arrays here against eleven).

    Attributes
    ----------
    active : ndarray of bool, shape (k,)
        Which structural coordinates are free (rigid contact: not locked).
    ints : ndarray of int64, shape (INT_ROWS, N_POINTS)
        Rows PHASE, CONTACT_PHASE, CONTACT_STOP and OPEN_EVENT per arm (columns 0
        and 1), WALL_PHASE, WALL_SIDE and WALL_EVENT per contact point; on the wall
        means phase 1 or 2 for both laws (STICKING, SLIDING; COMPRESSION, RESTITUTION).
    floats : ndarray, shape (FLOAT_ROWS, N_POINTS)
        Rows SLIDE, PEAK_FORCE and LEAVE_GAP per contact point.
    """

    active: np.ndarray
    ints: np.ndarray
    floats: np.ndarray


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
        STOP_HIT, LOCK, UNLOCK, WALL_HIT, WALL_LEAVE, WALL_STICK or WALL_SLIP.
    arm : ndarray of int
        0, 1, BOTH_ARMS or NO_ARM (a point of the body).
    stop : ndarray of int
        SHOULDER, BODY, RIGHT_WALL or LEFT_WALL.
    before, after : ndarray, shape (capacity, 8)
        States just before and just after.
    energy_lost : ndarray
        J.
    point : ndarray of int
        Wall events: the contact point (:data:`siro.model.contact_points.POINT_NAMES`);
        -1 for the stops' events.
    normal_speed : ndarray
        ``wall_hit``: the point's speed into the wall, m/s (NaN otherwise).
    impulse : ndarray
        Rigid ``wall_hit``: the normal impulse, N s (NaN otherwise).
    peak_force : ndarray
        ``wall_hit``: the largest normal force of the contact it opens (compliant:
        the whole episode; rigid: while the point stays on the wall, 0 for a bounce),
        N (NaN otherwise).
    """

    time: np.ndarray
    kind: np.ndarray
    arm: np.ndarray
    stop: np.ndarray
    before: np.ndarray
    after: np.ndarray
    energy_lost: np.ndarray
    point: np.ndarray
    normal_speed: np.ndarray
    impulse: np.ndarray
    peak_force: np.ndarray


@numba.njit(cache=True)
def new_system(model: int, arm_mode: int, p: np.ndarray, stops: np.ndarray, contact: ContactLaw,
               wall: WallLaw) -> System:
    """A :class:`System`, with the structural basis of ``arm_mode`` worked out."""
    return System(model, arm_mode, p, structural_basis(arm_mode), stops, contact, wall, np.zeros(DRIVE_SIZE))


def no_wall() -> WallLaw:
    """The :class:`WallLaw` of a run in free space."""
    return WallLaw(False, np.inf, np.inf, 0.0, 0.0, 1.0, 1.0, 0.0, 1e-3, 1e-3)


@numba.njit(cache=True)
def new_mode(active: np.ndarray, phase: np.ndarray) -> Mode:
    """A :class:`Mode` with these arm phases, every contact episode closed and no point on the wall."""
    ints = np.zeros((INT_ROWS, N_POINTS), dtype=np.int64)
    ints[PHASE, :2] = phase
    ints[OPEN_EVENT] = -1
    ints[WALL_EVENT] = -1
    return Mode(active, ints, np.zeros((FLOAT_ROWS, N_POINTS)))


@numba.njit(cache=True)
def new_event_log(capacity: int) -> EventLog:
    """An :class:`EventLog` with room for ``capacity`` events."""
    return EventLog(
        np.empty(capacity), np.empty(capacity, dtype=np.int64), np.empty(capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.int64), np.empty((capacity, 8)), np.empty((capacity, 8)),
        np.empty(capacity), np.empty(capacity, dtype=np.int64), np.empty(capacity), np.empty(capacity),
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
    log.point[count] = -1
    log.normal_speed[count] = np.nan
    log.impulse[count] = np.nan
    log.peak_force[count] = np.nan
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


@numba.njit(cache=True)
def point_arm(point: int) -> int:
    """The arm a contact point belongs to as events name it: 0, 1 or NO_ARM."""
    arm = POINT_ARMS[point]
    return NO_ARM if arm < 0 else arm


@numba.njit(cache=True)
def record_wall_hit(log: EventLog, count: int, t: float, wall: int, point: int, before: np.ndarray,
                    after: np.ndarray, lost: float) -> int:
    """Append a ``wall_hit`` of ``point`` on ``wall``; :func:`record_approach` adds its speed and impulse."""
    if count < log.time.shape[0]:
        record_impact(log, count, t, point_arm(point), wall, before, after, lost)
        log.kind[count] = WALL_HIT
        log.point[count] = point
        log.peak_force[count] = 0.0
    return count + 1


@numba.njit(cache=True)
def record_approach(log: EventLog, index: int, normal_speed: float, impulse: float) -> None:
    """Give the ``wall_hit`` at record ``index`` its speed into the wall (m/s) and impulse (N s, NaN: none)."""
    if 0 <= index < log.time.shape[0]:
        log.normal_speed[index] = normal_speed
        log.impulse[index] = impulse


@numba.njit(cache=True)
def record_wall_change(log: EventLog, count: int, t: float, kind: int, wall: int, point: int,
                       y: np.ndarray) -> int:
    """Append a ``wall_leave``, ``wall_stick`` or ``wall_slip`` of ``point`` at the state ``y``."""
    if count < log.time.shape[0]:
        record_transition(log, count, t, kind, point_arm(point), wall, y)
        log.point[count] = point
    return count + 1
