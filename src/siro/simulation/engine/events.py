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
How a step's crossings are found, and which need a bound on the step, is
:func:`earliest_event`'s to say.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.contact_points import ARM_LENGTH, CABLE_LENGTH, reach
from siro.model.equations import FIXED, LEAF, SYMMETRIC, arm_column
from siro.simulation import dop853
from siro.simulation.engine.dynamics import accelerations
from siro.simulation.engine.isolation import bernstein, first_root
from siro.simulation.engine.records import (
    BODY,
    COMPRESSION,
    CONTACT_PHASE,
    CONTACT_STOP,
    FREE,
    LOCKED_SHOULDER,
    N_FORCES,
    N_SLOTS,
    OUT,
    PHASE,
    RESTITUTION,
    SHOULDER,
    WALL_SLOTS,
    Mode,
    Step,
    System,
)
from siro.simulation.engine.wall import (
    in_contact,
    left_wall,
    right_wall,
    smallest_gap,
    state_only,
    wall_slot_values,
)

NEVER = -1.0  # value of an unused event slot: never rises through zero
SCAN_POINTS = 8  # interior samples of a step's interpolant: the wall's gaps, a stop force a stage saw turn
DEPARTING = 1e-300  # a slot on zero at a restart counts as just below it
NO_EVENT = 2.0  # the fraction returned when a step holds no event (past its end)
#: How far an arm's slot that departs from zero (an arm just released, just bounced)
#: must rise again to count as a return, in the slot's unit (rad, rad/s): far above the
#: interpolant's rounding next to zero (1e-16 on angles of order 1), far below anything
#: physical.
DEPARTING_LEVEL = 1e-12


@numba.njit(cache=True)
def interpolate_state(step: Step, x: float) -> np.ndarray:
    """Dense-output state at fraction ``x`` of the step."""
    return dop853.interpolate(step.coefficients, step.y_old, x)


@numba.njit(**LEAF)
def slot_line(slot: int, system: System, mode: Mode) -> tuple[int, float, float]:
    """An arm's event slot that is affine in one state component, ``value = scale * y[component] + offset``,
    as ``(component, scale, offset)``; component -1 for a slot that is not (unused, or
    a locked arm's stop force).

    These are the slots whose crossings :func:`earliest_event` isolates exactly on a
    step's interpolant (:func:`~siro.simulation.engine.isolation.first_root`).
    """
    arm, sub = slot // 2, slot % 2
    if system.arm_mode == FIXED or (system.arm_mode == SYMMETRIC and arm == 1):
        return -1, 0.0, 0.0
    stops = system.stops
    angle, rate = 2 + arm, 6 + arm
    if system.contact.compliant:
        episode = mode.ints[CONTACT_PHASE, arm]
    else:
        if mode.ints[PHASE, arm] != FREE:
            return -1, 0.0, 0.0
        episode = OUT
    if episode == OUT:
        # the shoulder reached (alpha - stop) or the body (fold - alpha)
        if sub == 0:
            return angle, 1.0, -stops[SHOULDER]
        return angle, -1.0, stops[BODY]
    sign = 1.0 if mode.ints[CONTACT_STOP, arm] == SHOULDER else -1.0
    stop = stops[mode.ints[CONTACT_STOP, arm]]
    if episode == COMPRESSION:
        # the deepest point: minus the penetration's rate
        return (rate, -sign, 0.0) if sub == 0 else (-1, 0.0, 0.0)
    if episode == RESTITUTION and sub == 1:
        # compressing again: the penetration's rate
        return rate, sign, 0.0
    # separation (restitution) or coming off the stop (resting): minus the penetration
    return (angle, -sign, sign * stop) if sub == 0 else (-1, 0.0, 0.0)


@numba.njit(cache=True)
def slot_values(y: np.ndarray, residual: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    """The event functions at ``y`` given the contact forces ``residual`` (see :func:`event_values`)."""
    values = np.full(N_SLOTS, NEVER)
    if system.wall.enabled:
        wall_slot_values(y, residual, system, mode, values)
    arm_slot_values(y, residual, system, mode, values)
    return values


@numba.njit(**LEAF)
def arm_slot_values(y: np.ndarray, residual: np.ndarray, system: System, mode: Mode, values: np.ndarray) -> None:
    """The arms' slots of :func:`slot_values` (the first WALL_SLOTS) into ``values``, the
    others left as they are: in free space, where the wall's slots stay unused, the
    event functions of a step without an allocation or a reference count."""
    values[:WALL_SLOTS] = NEVER
    if system.arm_mode == FIXED:
        return
    for slot in range(WALL_SLOTS):
        component, scale, offset = slot_line(slot, system, mode)
        if component >= 0:
            values[slot] = scale * y[component] + offset
    if not system.contact.compliant:
        for arm in range(1 if system.arm_mode == SYMMETRIC else 2):
            force = residual[arm_column(system.arm_mode, arm)]
            if mode.ints[PHASE, arm] == LOCKED_SHOULDER:
                values[2 * arm] = force
            elif mode.ints[PHASE, arm] != FREE:
                values[2 * arm] = -force


@numba.njit(cache=True)
def _values(y: np.ndarray, system: System, mode: Mode, with_forces: bool) -> np.ndarray:
    """:func:`event_values`; without ``with_forces`` the force slots (of locked arms, of
    points resting on the wall) are left unused, which spares the solve for the
    accelerations."""
    residual = np.zeros(N_FORCES)  # the forces' layout, zero where free
    if with_forces and not system.contact.compliant and (mode.ints[PHASE, 0] != FREE or mode.ints[PHASE, 1] != FREE
                                                         or (system.wall.enabled and in_contact(mode))):
        _, residual = accelerations(y, system, mode.active, mode)
    return slot_values(y, residual, system, mode)


@numba.njit(**LEAF)
def _scanned(slot: int, system: System, mode: Mode) -> bool:
    """Whether a wall slot depends on the state alone: then it is sampled inside a step."""
    return slot >= WALL_SLOTS and state_only(slot, system, mode)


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
           mode: Mode, level: float = 0.0) -> float:
    """Fraction of the step where event ``slot`` rises through ``level`` (zero by default; Illinois method).

    ``bracket`` is ``(low, f_low, high, f_high)``, fractions of the step and the slot's
    values less ``level`` there. Returns the upper end of the final bracket, so the
    located state has crossed.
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
        value = event_values(interpolate_state(step, x), system, mode)[slot] - level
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
def _clear_during(step: Step, system: System, mode: Mode) -> bool:
    """Whether no point can reach a wall during the step.

    A point's abscissa moves by at most ``l |d theta| + R |d psi| + L (|d alpha1| +
    |d alpha2|)`` (cable length, :func:`~siro.model.contact_points.reach`, arm length:
    the largest lever of each coordinate), and each coordinate's excursion from the
    step's start is bounded by its interpolant's Bernstein coefficients
    (:func:`~siro.simulation.engine.isolation.bernstein`): while the smallest gap at the start exceeds that, no gap can
    close inside the step.
    """
    if in_contact(mode):
        return False
    p = system.p
    shift = 0.0
    for c in range(4):
        b = bernstein(step, c, 1.0, -step.y_old[c])
        lever = p[CABLE_LENGTH] if c == 0 else (reach(p) if c == 1 else p[ARM_LENGTH])
        shift += lever * max(b.max(), -b.min())
    return smallest_gap(step.y_old[:4], p, right_wall(system), left_wall(system)) > shift


# How :func:`earliest_event` looks for a slot's crossing in a step: not at all, isolated
# on the interpolant, sampled inside the step, bracketed by the step's ends, or by the
# SCAN_POINTS points of the interpolant (a stage saw a stop force turn).
_SKIP, _ISOLATE, _SCAN, _ENDS, _STAGES = 0, 1, 2, 3, 4


@numba.njit(**LEAF)
def _treatment(slot: int, g_old: np.ndarray, g_new: np.ndarray, system: System, mode: Mode,
               force_range: np.ndarray) -> int:
    """How :func:`earliest_event` looks for a crossing of ``slot`` in the step (``_SKIP`` ... ``_STAGES``)."""
    if g_old[slot] == NEVER and g_new[slot] == NEVER:
        return _SKIP
    if slot < WALL_SLOTS and slot_line(slot, system, mode)[0] >= 0:
        return _SKIP if g_old[slot] >= 0.0 else _ISOLATE
    if _scanned(slot, system, mode):
        return _SCAN
    if g_old[slot] < 0.0 and g_new[slot] >= 0.0:
        return _ENDS
    if slot < WALL_SLOTS and g_old[slot] < 0.0 and _crossed_at_a_stage(slot, system, mode, force_range):
        return _STAGES
    return _SKIP


@numba.njit(**LEAF)
def quiet(g_old: np.ndarray, g_new: np.ndarray, system: System, mode: Mode, force_range: np.ndarray) -> bool:
    """Whether :func:`earliest_event` has no slot to look at in the step: then it finds no
    event and samples nothing. Compiled without reference counting (the loop asks at
    every step; a step with an arm locked or none free asks no more)."""
    for slot in range(N_SLOTS):
        if _treatment(slot, g_old, g_new, system, mode, force_range) != _SKIP:
            return False
    return True


@numba.njit(cache=True)
def earliest_event(g_old: np.ndarray, g_new: np.ndarray, step: Step, system: System, mode: Mode,
                   force_range: np.ndarray) -> tuple[float, int, bool]:
    """``(fraction, slot, scanned)`` of the first event in the step (``(NO_EVENT, -1)`` if
    none), and whether a wall slot was sampled inside the step.

    * An arm's slot that is affine in the state (the angle to a stop, the rate in a
      compliant contact) is a degree-7 polynomial on the step's interpolant: its first
      crossing is isolated exactly (:func:`~siro.simulation.engine.isolation.first_root`), however short an excursion
      past zero and back, so these slots need no bound on the step.
    * A locked arm's stop force is checked at the step's ends and, through
      ``force_range`` (its extremes over the step's stages), at every node of the
      step: a crossing seen only at a stage is bracketed on the interpolant
      (:func:`_force_crossing`). The slots of a point on the wall (forces,
      accelerations) vary slowly and are checked at the step's ends only.
    * The other wall slots (the gaps) are not polynomials: unless the step is clear
      of the walls (:func:`_clear_during`), they are sampled at ``SCAN_POINTS``
      interior points, which sees every excursion longer than an eighth of the step;
      the loop bounds the step by ``max_step`` when it does (see
      :func:`siro.simulation.engine.loop.run`). A crossing that the samples step over
      before the event found is located too (:func:`_hidden_crossing`).
    """
    fraction, which = NO_EVENT, np.int64(-1)  # not Literal[int](-1): see loop.run's count
    scanned = np.zeros(N_SLOTS, dtype=np.bool_)
    tolerance = _location_tolerance(step)
    for slot in range(N_SLOTS):
        treatment = _treatment(slot, g_old, g_new, system, mode, force_range)
        if treatment == _ISOLATE:
            component, scale, offset = slot_line(slot, system, mode)
            # a slot departing from zero counts as just below it, and returns only once it
            # is clearly above: the interpolant's rounding there is not a crossing
            level = DEPARTING_LEVEL if g_old[slot] == -DEPARTING else 0.0
            b = bernstein(step, component, scale, offset - level)
            b[0] = g_old[slot] - level
            low, high = first_root(b, tolerance)
            if low < fraction:
                x = low
                if high > low:
                    f_low = b[0] if low == 0.0 else _values(interpolate_state(step, low), system, mode,
                                                             False)[slot] - level
                    f_high = _values(interpolate_state(step, high), system, mode, False)[slot] - level
                    x = locate(slot, (low, f_low, high, f_high), step, system, mode, level)
                if x < fraction:
                    fraction, which = x, slot
        elif treatment == _SCAN:
            scanned[slot] = True
        elif treatment == _ENDS:
            x = locate(slot, (0.0, g_old[slot], 1.0, g_new[slot]), step, system, mode)
            if x < fraction:
                fraction, which = x, slot
        elif treatment == _STAGES:
            x = _force_crossing(slot, g_old[slot], step, system, mode)
            if x < fraction:
                fraction, which = x, slot
    if not scanned.any() or _clear_during(step, system, mode):
        return fraction, which, False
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
        return fraction, which, True
    # x_low is now the start of the sub-interval that holds the event found
    fraction, which = _hidden_crossing(fraction, which, x_low, f_low, scanned, step, system, mode)
    return fraction, which, True


@numba.njit(**LEAF)
def _crossed_at_a_stage(slot: int, system: System, mode: Mode, force_range: np.ndarray) -> bool:
    """Whether a locked arm's stop-force slot was at or above zero at one of the step's stages."""
    arm = slot // 2
    if system.contact.compliant or slot % 2 == 1 or mode.ints[PHASE, arm] == FREE:
        return False
    column = arm_column(system.arm_mode, arm)
    if mode.ints[PHASE, arm] == LOCKED_SHOULDER:
        return force_range[1, column] >= 0.0
    return force_range[0, column] <= 0.0


@numba.njit(cache=True)
def _force_crossing(slot: int, g_start: float, step: Step, system: System, mode: Mode) -> float:
    """The first crossing of a stop-force slot inside the step, bracketed at SCAN_POINTS
    points of the interpolant (a stage saw the force turn, the step's end did not);
    NO_EVENT if the interpolant shows none."""
    x_low, f_low = 0.0, g_start
    for j in range(1, SCAN_POINTS):
        x_high = j / SCAN_POINTS
        f_high = event_values(interpolate_state(step, x_high), system, mode)[slot]
        if f_high >= 0.0:
            return locate(slot, (x_low, f_low, x_high, f_high), step, system, mode)
        x_low, f_low = x_high, f_high
    return NO_EVENT


@numba.njit(cache=True)
def _hidden_crossing(fraction: float, which: int, x_low: float, f_low: np.ndarray, scanned: np.ndarray,
                     step: Step, system: System, mode: Mode) -> tuple[float, int]:
    """The earliest crossing of a sampled wall slot hidden before the event found, else ``(fraction, which)``.

    The scan compares each slot at the ends of its sub-intervals only, so a slot that
    rises through zero and falls back between two of them goes unseen (issue 11 met
    it with an arm's stop, whose slots are now isolated exactly; a point's gap to the
    wall is still sampled). When another event is found later in the same
    sub-interval, the point is past the wall there; left so, its slot would start the
    next step above zero, never rise through it, and the point would go through the
    wall. A slot above zero at the lower edge of the event's bracket (``fraction``
    less the location tolerance) and below it at ``x_low`` has crossed first: it is
    located on ``[x_low, edge]``. Slots that cross within the tolerance of the event
    are one instant and are left to the transition
    (``siro.simulation.engine.loop._handle_event``).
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
