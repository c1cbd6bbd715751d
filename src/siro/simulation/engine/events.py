"""Event functions and their location on a step's dense output.

Each arm has two event slots (``2 * arm`` and ``2 * arm + 1``); what they measure
depends on the arm's mode:

* rigid, free: ``alpha - stop_angle`` (shoulder reached) and ``fold_angle - alpha``
  (body reached);
* rigid, locked: the stop force, signed so that it rises through zero when it would
  turn tensile (the arm is then released);
* compliant: the penetration and its rate, per episode phase (onset, maximum
  compression, separation or coming to rest).

Each contact point has two more (from WALL_SLOTS), for the silo wall
(:func:`siro.simulation.engine.wall.wall_slot_values`).

All event functions are written to trigger when they rise through zero; a root is
located on the step's 7th-order interpolant by the Illinois method to about 1e-13 s.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import FIXED, SYMMETRIC, arm_column
from siro.simulation import dop853
from siro.simulation.engine.dynamics import accelerations
from siro.simulation.engine.records import (
    BODY,
    COMPRESSION,
    FREE,
    LOCKED_SHOULDER,
    N_FORCES,
    N_SLOTS,
    OUT,
    RESTITUTION,
    SHOULDER,
    WALL_SLOTS,
    Mode,
    Step,
    System,
)
from siro.simulation.engine.wall import in_contact, state_only, wall_slot_values

NEVER = -1.0  # value of an unused event slot: never rises through zero
SCAN_POINTS = 8  # interior samples of a step's interpolant for state-only event slots
DEPARTING = 1e-300  # a slot on zero at a restart counts as just below it
NO_EVENT = 2.0  # the fraction returned when a step holds no event (past its end)


@numba.njit(cache=True)
def interpolate_state(step: Step, x: float) -> np.ndarray:
    """Dense-output state at fraction ``x`` of the step."""
    return dop853.interpolate(step.coefficients, step.y_old, x)


@numba.njit(cache=True)
def slot_values(y: np.ndarray, residual: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    """The event functions at ``y`` given the contact forces ``residual`` (see :func:`event_values`)."""
    values = np.full(N_SLOTS, NEVER)
    if system.wall.enabled:
        wall_slot_values(y, residual, system, mode, values)
    if system.arm_mode == FIXED:
        return values
    stops = system.stops
    n_arms = 1 if system.arm_mode == SYMMETRIC else 2
    for arm in range(n_arms):
        alpha = y[2 + arm]
        alpha_dot = y[6 + arm]
        slot = 2 * arm
        if not system.contact.compliant:
            if mode.phase[arm] == FREE:
                values[slot] = alpha - stops[SHOULDER]
                values[slot + 1] = stops[BODY] - alpha
            elif mode.phase[arm] == LOCKED_SHOULDER:
                values[slot] = residual[arm_column(system.arm_mode, arm)]
            else:
                values[slot] = -residual[arm_column(system.arm_mode, arm)]
        else:
            sign = 1.0 if mode.contact_stop[arm] == SHOULDER else -1.0
            depth = sign * (alpha - stops[mode.contact_stop[arm]])
            rate = sign * alpha_dot
            episode = mode.contact_phase[arm]
            if episode == OUT:
                values[slot] = alpha - stops[SHOULDER]
                values[slot + 1] = stops[BODY] - alpha
            elif episode == COMPRESSION:
                values[slot] = -rate
            elif episode == RESTITUTION:
                values[slot] = -depth
                values[slot + 1] = rate
            else:
                values[slot] = -depth
    return values


@numba.njit(cache=True)
def _values(y: np.ndarray, system: System, mode: Mode, with_forces: bool) -> np.ndarray:
    """:func:`event_values`; without ``with_forces`` the force slots (of locked arms, of
    points resting on the wall) are left unused, which spares the solve for the
    accelerations."""
    residual = np.zeros(N_FORCES)  # the forces' layout, zero where free
    if with_forces and not system.contact.compliant and (mode.phase[0] != FREE or mode.phase[1] != FREE
                                                         or (system.wall.enabled and in_contact(mode))):
        _, residual = accelerations(y, system, mode.active, mode)
    return slot_values(y, residual, system, mode)


@numba.njit(cache=True)
def _scanned(slot: int, system: System, mode: Mode) -> bool:
    """Whether a slot depends on the state alone: then it is sampled inside a step."""
    if slot >= WALL_SLOTS:
        return state_only(slot, system, mode)
    return system.contact.compliant or mode.phase[slot // 2] == FREE


@numba.njit(cache=True)
def event_values(y: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    """The four event functions (two slots per arm), each triggering on a rise through 0."""
    return _values(y, system, mode, True)


@numba.njit(cache=True)
def departing(values: np.ndarray) -> np.ndarray:
    """Event values at a restart: a slot sitting exactly on zero is leaving it.

    Marking it just negative lets an immediate return (a rebound within the first
    step) register as a crossing.
    """
    for slot in range(values.shape[0]):
        if values[slot] == 0.0:
            values[slot] = -DEPARTING
    return values


@numba.njit(cache=True)
def _location_tolerance(step: Step) -> float:
    """Width of the final bracket of :func:`locate`, as a fraction of the step (about 1e-13 s)."""
    return 1e-13 * max(1.0, abs(step.t)) / step.h


@numba.njit(cache=True)
def locate(slot: int, bracket: tuple[float, float, float, float], step: Step, system: System,
           mode: Mode) -> float:
    """Fraction of the step where event ``slot`` rises through zero (Illinois method).

    ``bracket`` is ``(low, f_low, high, f_high)``, fractions of the step and the slot's
    values there. Returns the upper end of the final bracket, so the located state has
    crossed.
    """
    low, f_low, high, f_high = bracket
    tolerance = _location_tolerance(step)
    side = 0
    for _ in range(200):
        if high - low <= tolerance:
            break
        spread = f_high - f_low
        # Illinois halvings can wear a tiny end value down to zero: bisect then
        x = (low * f_high - high * f_low) / spread if spread > 0.0 else 0.5 * (low + high)
        if not (low < x < high):
            x = 0.5 * (low + high)
        value = event_values(interpolate_state(step, x), system, mode)[slot]
        # strictly above zero: a slot that sits on zero where it departs has not crossed
        if value > 0.0:
            high, f_high = x, value
            if side == 1:
                f_low *= 0.5
            side = 1
        else:
            low, f_low = x, value
            if side == -1:
                f_high *= 0.5
            side = -1
    return high


@numba.njit(cache=True)
def earliest_event(g_old: np.ndarray, g_new: np.ndarray, step: Step, system: System,
                   mode: Mode) -> tuple[float, int]:
    """``(fraction, slot)`` of the first event in the step, or ``(NO_EVENT, -1)`` if none.

    Slots that depend on the state alone (an arm's angle or rate) are also sampled at
    ``SCAN_POINTS`` interior points of the interpolant, so that an excursion away from
    a stop and back (a rebound) shorter than the step is not missed; stop-force slots
    of locked arms vary slowly and are checked at the step's ends only. A crossing
    that the samples step over before the event found is located too
    (:func:`_hidden_crossing`).
    """
    fraction, which = NO_EVENT, -1
    scanned = np.zeros(N_SLOTS, dtype=np.bool_)
    for slot in range(N_SLOTS):
        if g_old[slot] == NEVER and g_new[slot] == NEVER:
            continue
        if _scanned(slot, system, mode):
            scanned[slot] = True
        elif g_old[slot] < 0.0 and g_new[slot] >= 0.0:
            x = locate(slot, (0.0, g_old[slot], 1.0, g_new[slot]), step, system, mode)
            if x < fraction:
                fraction, which = x, slot
    if not scanned.any():
        return fraction, which
    # one evaluation per interior point serves every scanned slot
    x_low, f_low = 0.0, g_old
    for j in range(1, SCAN_POINTS + 1):
        x_high = j / SCAN_POINTS
        if j == SCAN_POINTS:
            f_high = g_new
        else:
            f_high = _values(interpolate_state(step, x_high), system, mode, False)
        crossed = False
        for slot in range(N_SLOTS):
            if scanned[slot] and f_low[slot] < 0.0 and f_high[slot] >= 0.0:
                x = locate(slot, (x_low, f_low[slot], x_high, f_high[slot]), step, system, mode)
                crossed = True
                if x < fraction:
                    fraction, which = x, slot
        if crossed or x_high >= fraction:
            break
        x_low, f_low = x_high, f_high
    if which < 0:
        return fraction, which
    # x_low is now the start of the sub-interval that holds the event found
    return _hidden_crossing(fraction, which, x_low, f_low, scanned, step, system, mode)


@numba.njit(cache=True)
def _hidden_crossing(fraction: float, which: int, x_low: float, f_low: np.ndarray, scanned: np.ndarray,
                     step: Step, system: System, mode: Mode) -> tuple[float, int]:
    """The earliest crossing of a scanned slot hidden before the event found, else ``(fraction, which)``.

    The scan compares each slot at the ends of its sub-intervals only, so a slot that
    rises through zero and falls back between two of them goes unseen. With rigid
    stops that is a free arm reaching its stop soon after a restart: the step is
    integrated as if the stop were not there, and the arm turns back in the free
    motion (issue 11: an arm 2.3e-7 rad short of its stop at the start of a 28 ms
    step). When another event is found later in the same sub-interval, the arm is
    past its stop there; left so, its slot would start the next step above zero,
    never rise through it, and the arm would go through the stop. A slot above zero
    at the lower edge of the event's bracket (``fraction`` less the location
    tolerance) and below it at ``x_low`` has crossed first: it is located on
    ``[x_low, edge]``. Slots that cross within the tolerance of the event are one
    instant and are left to the transition, as before (``SIMULTANEOUS_ANGLE`` in
    :mod:`siro.simulation.engine.rigid`, the other arm in
    ``siro.simulation.engine.loop._handle_event``).
    """
    edge = fraction - _location_tolerance(step)
    if edge <= x_low:
        return fraction, which
    values = _values(interpolate_state(step, edge), system, mode, False)
    for slot in range(N_SLOTS):
        if scanned[slot] and f_low[slot] < 0.0 and values[slot] > 0.0:
            x = locate(slot, (x_low, f_low[slot], edge, values[slot]), step, system, mode)
            if x < fraction:
                fraction, which = x, slot
    return fraction, which
