"""The transitions at the wall's events: impacts, resting contact, sticking and slipping.

Rigid contact (a point's phase AWAY, STICKING, SLIDING or LEAVING):

* AWAY -> a point reaches a wall: an impact. The impulse ``P`` along the wall's
  normal and the friction impulse along it solve a small complementarity problem
  with the other constraints of the instant (the other points on the wall, the
  locked arms): Newton's law ``v_n+ = -e v_n-`` for the point; it sticks
  (``v_t+ = 0``) if the friction impulse that needs lies inside Coulomb's cone
  ``|P_t| <= mu P_n``, and slides with ``P_t = +-mu P_n`` otherwise; a locked arm or
  another point that the impulse would have to pull is let go and the problem solved
  again. A rebound slower than ``rest_speed`` is plastic: the point stays on the
  wall, which ends a Zeno sequence of shrinking bounces after finitely many.
* on the wall -> its normal force turns tensile: the point leaves (``wall_leave``);
  sticking -> the friction force leaves the cone: it slips (``wall_slip``); sliding
  -> its velocity along the wall comes to zero: it sticks if the cone holds the
  force that needs (``wall_stick``), else slides back (``wall_slip``).

Compliant contact follows each point's episode as for the stops, OUT ->
COMPRESSION -> RESTITUTION -> OUT, reporting ``wall_hit`` at the onset (its "after"
state and energy loss at the separation) and ``wall_leave`` at the separation. Each
``wall_hit`` carries the largest normal force of its contact (:func:`note_peaks`).
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.contact_points import N_POINTS, contact_kinematics, contact_positions
from siro.model.equations import (
    FIXED,
    SYMMETRIC,
    arm_column,
    mass_and_forcing,
    total_energy,
)
from siro.simulation.engine.dynamics import accelerations, active_columns
from siro.simulation.engine.records import (
    AWAY,
    BODY,
    BOTH_ARMS,
    COMPRESSION,
    FREE,
    LEAVE_GAP,
    LEAVING,
    LEFT_WALL,
    LOCKED_SHOULDER,
    OUT,
    PEAK_FORCE,
    PHASE,
    RESTITUTION,
    RIGHT_WALL,
    SHOULDER,
    SLIDE,
    SLIDING,
    STICKING,
    UNLOCK,
    WALL_EVENT,
    WALL_FORCES,
    WALL_LEAVE,
    WALL_PHASE,
    WALL_SIDE,
    WALL_SLIP,
    WALL_STICK,
    EventLog,
    Mode,
    System,
    record_approach,
    record_transition,
    record_wall_change,
    record_wall_hit,
)
from siro.simulation.engine.wall import (
    constraint_rows,
    constraint_solution,
    free_gap_acceleration,
    gap,
    inward,
    normal_force,
    on_wall,
)

#: A contact point's normal speed below this (m/s) counts as resting when checked after a transition.
RESTING_SPEED = 1e-12


@numba.njit(cache=True)
def _sign(value: float) -> float:
    return 1.0 if value >= 0.0 else -1.0


@numba.njit(cache=True)
def _forces(y: np.ndarray, system: System, mode: Mode) -> np.ndarray:
    return accelerations(y, system, mode.active, mode)[1]


@numba.njit(cache=True)
def _start_leaving(y: np.ndarray, point: int, system: System, mode: Mode) -> None:
    """``point`` comes off its wall at the state ``y``: LEAVING, from its gap there."""
    mode.ints[WALL_PHASE, point] = LEAVING
    mode.floats[LEAVE_GAP, point] = gap(contact_positions(y[:4], system.p)[point, 0], mode.ints[WALL_SIDE, point], system)


@numba.njit(cache=True)
def _close(log: EventLog, mode: Mode, point: int) -> None:
    """Give the open ``wall_hit`` of ``point`` its peak force; no contact is open after."""
    index = mode.ints[WALL_EVENT, point]
    if 0 <= index < log.time.shape[0]:
        log.peak_force[index] = mode.floats[PEAK_FORCE, point]
    mode.ints[WALL_EVENT, point] = -1
    mode.floats[PEAK_FORCE, point] = 0.0


@numba.njit(cache=True)
def _leave(y: np.ndarray, point: int, system: System, mode: Mode, log: EventLog, count: int, t: float) -> int:
    _close(log, mode, point)
    _start_leaving(y, point, system, mode)
    return record_wall_change(log, count, t, WALL_LEAVE, mode.ints[WALL_SIDE, point], point, y)


@numba.njit(cache=True)
def _consistent(change: np.ndarray, residual: np.ndarray, y: np.ndarray, system: System, phase: np.ndarray,
                released: np.ndarray) -> bool:
    """Whether an impact's solution suits its arms: each held arm pressed on its stop by
    the impulse, each released one leaving its stop."""
    for arm in range(1 if system.arm_mode == SYMMETRIC else 2):
        if phase[arm] == FREE:
            continue
        shoulder = phase[arm] == LOCKED_SHOULDER
        if released[arm]:
            rate = y[6 + arm] + change[2 + arm]
            if (rate > 0.0) if shoulder else (rate < 0.0):
                return False
        else:
            impulse = residual[arm_column(system.arm_mode, arm)]
            if (impulse > 0.0) if shoulder else (impulse < 0.0):
                return False
    return True


@numba.njit(cache=True)
def _impulses(y: np.ndarray, point: int, wall: int, target: float, friction_sign: float, system: System,
              mode: Mode, active: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Solve the impact of ``point`` with every constraint of the instant.

    ``friction_sign`` 0 asks the point to stick; +-1 slides it with the friction
    impulse ``+-mu P_n``. Returns ``(rate change, stop impulses, multipliers, owners)``,
    the hitting point's normal (and tangential) multipliers first.
    """
    q, qd = y[:4], y[4:]
    held_rows, held_directions, _, held_owners = constraint_rows(q, qd, system, mode, False)
    _, jacobians, _ = contact_kinematics(q, qd, system.p)
    n_x = inward(wall)
    normal = n_x * jacobians[point, 0]
    own = 1 if friction_sign != 0.0 else 2
    n = own + held_rows.shape[0]
    rows = np.empty((n, 4))
    directions = np.empty((n, 4))
    targets = np.zeros(n)
    owners = np.empty(n, dtype=np.int64)
    rows[0] = normal
    targets[0] = target
    owners[0] = 2 * point
    if friction_sign != 0.0:
        directions[0] = normal + friction_sign * system.wall.friction * jacobians[point, 1]
    else:
        directions[0] = normal
        rows[1] = jacobians[point, 1]
        directions[1] = jacobians[point, 1]
        owners[1] = 2 * point + 1
    rows[own:] = held_rows
    directions[own:] = held_directions
    owners[own:] = held_owners
    for i in range(n):
        targets[i] -= rows[i] @ qd  # the rate changes, from the rates before
    mass, _ = mass_and_forcing(system.model, q, qd, system.p)
    change, residual, multipliers = constraint_solution(mass, np.zeros(4), rows, directions, targets, system.basis,
                                                        active)
    return change, residual, multipliers, owners


@numba.njit(cache=True)
def _stick_or_slide(y: np.ndarray, point: int, wall: int, target: float, system: System, mode: Mode,
                    active: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """:func:`_impulses` with the point sticking if Coulomb's cone holds the friction
    impulse that needs, else sliding on the cone's edge; the last value is the
    friction's sign (0: sticking)."""
    change, residual, multipliers, owners = _impulses(y, point, wall, target, 0.0, system, mode, active)
    if abs(multipliers[1]) <= system.wall.friction * multipliers[0]:
        return change, residual, multipliers, owners, 0.0
    friction_sign = _sign(multipliers[1])
    change, residual, multipliers, owners = _impulses(y, point, wall, target, friction_sign, system, mode, active)
    return change, residual, multipliers, owners, friction_sign


@numba.njit(cache=True)
def wall_impact(y: np.ndarray, point: int, wall: int, system: System, mode: Mode, log: EventLog, count: int,
                t: float) -> tuple[np.ndarray, int]:
    """Rigid impact of ``point`` on ``wall`` at ``t``; returns ``(state after, event count)``."""
    q, qd = y[:4], y[4:]
    _, jacobians, _ = contact_kinematics(q, qd, system.p)
    approach = inward(wall) * (jacobians[point, 0] @ qd)  # the gap's rate, negative
    if approach > 0.0:
        # a point on the wall already moving off it (an onset within rounding of a
        # transition of the same instant): nothing hits
        return y, count
    target = -system.wall.restitution * approach
    resting = target < system.wall.rest_speed
    if resting:
        target = 0.0
    # the locked arms the impulse lets go: none if it can, then each one, then both
    n_arms = 0 if system.arm_mode == FIXED else (1 if system.arm_mode == SYMMETRIC else 2)
    released = np.zeros(2, dtype=np.bool_)
    for choice in range(4):
        released[0] = choice == 1 or choice == 3
        released[1] = choice == 2 or choice == 3
        if (released[0] and (n_arms < 1 or mode.ints[PHASE, 0] == FREE)) or \
                (released[1] and (n_arms < 2 or mode.ints[PHASE, 1] == FREE)):
            continue
        trial = mode.ints[PHASE, :2].copy()
        for arm in range(n_arms):
            if released[arm]:
                trial[arm] = FREE
        if system.arm_mode == SYMMETRIC:
            trial[1] = trial[0]
        active = active_columns(system.arm_mode, trial)
        change, residual, multipliers, owners, friction_sign = _stick_or_slide(y, point, wall, target, system, mode,
                                                                                active)
        if _consistent(change, residual, y, system, mode.ints[PHASE, :2], released):
            break
    for arm in range(n_arms):
        if released[arm] and mode.ints[PHASE, arm] != FREE:
            stop = SHOULDER if mode.ints[PHASE, arm] == LOCKED_SHOULDER else BODY
            count = record_transition(log, count, t, UNLOCK, BOTH_ARMS if n_arms == 1 else arm, stop, y)
            mode.ints[PHASE, arm] = FREE
    if system.arm_mode == SYMMETRIC:
        mode.ints[PHASE, 1] = mode.ints[PHASE, 0]
    mode.active[:] = active_columns(system.arm_mode, mode.ints[PHASE, :2])
    # another point on the wall that the impulse would have to pull leaves it
    first = 1 if friction_sign != 0.0 else 2
    for j in range(first, owners.shape[0]):
        other = owners[j] // 2
        if owners[j] % 2 == 0 and multipliers[j] < 0.0 and on_wall(mode.ints[WALL_PHASE, other]):
            count = _leave(y, other, system, mode, log, count, t)
    after = y.copy()
    after[4:] = qd + change
    lost = total_energy(system.model, q, qd, system.p) - total_energy(system.model, q, after[4:], system.p)
    count = record_wall_hit(log, count, t, wall, point, y, after, lost)
    record_approach(log, count - 1, -approach, multipliers[0])
    mode.ints[WALL_SIDE, point] = wall
    _start_leaving(after, point, system, mode)  # a bounce
    if resting:
        mode.ints[WALL_EVENT, point] = count - 1
        mode.floats[PEAK_FORCE, point] = 0.0
        if friction_sign == 0.0:
            mode.ints[WALL_PHASE, point] = STICKING
        else:
            mode.ints[WALL_PHASE, point] = SLIDING
            mode.floats[SLIDE, point] = _sign(jacobians[point, 1] @ after[4:])
    return after, count


@numba.njit(cache=True)
def settle(y: np.ndarray, system: System, mode: Mode, log: EventLog, count: int, t: float) -> tuple[np.ndarray, int]:
    """After any rigid transition: make every point on the wall consistent with it.

    A point the transition sets moving off the wall leaves it; one it drives into the
    wall (a stop's impulse does not see the wall) is held by a plastic impulse; then a
    point whose normal force would pull leaves, and a sticking one whose friction
    force leaves the cone slips.
    """
    for _ in range(2 * N_POINTS):
        _, jacobians, _ = contact_kinematics(y[:4], y[4:], system.p)
        into = -1
        for point in range(N_POINTS):
            if not on_wall(mode.ints[WALL_PHASE, point]):
                continue
            rate = inward(mode.ints[WALL_SIDE, point]) * (jacobians[point, 0] @ y[4:])
            if rate > RESTING_SPEED:
                count = _leave(y, point, system, mode, log, count, t)
            elif rate < -RESTING_SPEED:
                into = point
        if into >= 0:
            rows, directions, _, _ = constraint_rows(y[:4], y[4:], system, mode, False)
            mass, _ = mass_and_forcing(system.model, y[:4], y[4:], system.p)
            targets = np.empty(rows.shape[0])
            for i in range(rows.shape[0]):
                targets[i] = -(rows[i] @ y[4:])
            change, _, _ = constraint_solution(mass, np.zeros(4), rows, directions, targets, system.basis,
                                               mode.active)
            held = y.copy()
            held[4:] = y[4:] + change
            # the impulse belongs to the transition that drove the point in: its record
            # ends where the wall leaves the robot, and counts what the wall took
            last = min(count, log.time.shape[0]) - 1
            if last >= 0:
                log.after[last] = held
                log.energy_lost[last] += total_energy(system.model, y[:4], y[4:], system.p) \
                    - total_energy(system.model, held[:4], held[4:], system.p)
            y = held
            continue
        forces = _forces(y, system, mode)
        changed = False
        for point in range(N_POINTS):
            phase = mode.ints[WALL_PHASE, point]
            if not on_wall(phase):
                continue
            normal = forces[WALL_FORCES + 2 * point]
            tangential = forces[WALL_FORCES + 2 * point + 1]
            if free_gap_acceleration(y, point, system, mode) >= 0.0:
                count = _leave(y, point, system, mode, log, count, t)
            elif phase == STICKING and (normal < 0.0 or abs(tangential) > system.wall.friction * normal):
                # it slips the way the friction gives, unless sliding would pull too
                mode.ints[WALL_PHASE, point] = SLIDING
                mode.floats[SLIDE, point] = -_sign(tangential)
                if _forces(y, system, mode)[WALL_FORCES + 2 * point] < 0.0:
                    mode.ints[WALL_PHASE, point] = STICKING
                    continue
                count = record_wall_change(log, count, t, WALL_SLIP, mode.ints[WALL_SIDE, point], point, y)
            elif phase == SLIDING and normal < 0.0:
                # pressed in, yet sliding would have to pull: Painleve's paradox of a
                # sliding contact with friction; the wall holds the point (it sticks)
                mode.ints[WALL_PHASE, point] = STICKING
                count = record_wall_change(log, count, t, WALL_STICK, mode.ints[WALL_SIDE, point], point, y)
            else:
                continue
            changed = True
            break
        if not changed:
            break
    return y, count


@numba.njit(cache=True)
def rigid_wall_transition(y: np.ndarray, point: int, slot: int, system: System, mode: Mode, log: EventLog,
                          count: int, t: float) -> tuple[np.ndarray, int]:
    """The transition at an event of wall slot ``slot`` (0 or 1) of ``point``."""
    phase = mode.ints[WALL_PHASE, point]
    if phase == AWAY:
        return wall_impact(y, point, RIGHT_WALL if slot == 0 else LEFT_WALL, system, mode, log, count, t)
    if phase == LEAVING:
        if slot == 0:  # clear of the wall: a new contact may begin
            mode.ints[WALL_PHASE, point] = AWAY
            return y, count
        return wall_impact(y, point, mode.ints[WALL_SIDE, point], system, mode, log, count, t)
    if slot == 0:
        return y, _leave(y, point, system, mode, log, count, t)
    if phase == SLIDING:
        # the slide stops: stick if the cone holds, else slide back
        mode.ints[WALL_PHASE, point] = STICKING
        forces = _forces(y, system, mode)
        normal, tangential = forces[WALL_FORCES + 2 * point], forces[WALL_FORCES + 2 * point + 1]
        if abs(tangential) <= system.wall.friction * normal:
            return y, record_wall_change(log, count, t, WALL_STICK, mode.ints[WALL_SIDE, point], point, y)
        mode.ints[WALL_PHASE, point] = SLIDING
        mode.floats[SLIDE, point] = -_sign(tangential)
        return y, record_wall_change(log, count, t, WALL_SLIP, mode.ints[WALL_SIDE, point], point, y)
    forces = _forces(y, system, mode)
    mode.ints[WALL_PHASE, point] = SLIDING
    mode.floats[SLIDE, point] = -_sign(forces[WALL_FORCES + 2 * point + 1])
    return y, record_wall_change(log, count, t, WALL_SLIP, mode.ints[WALL_SIDE, point], point, y)


@numba.njit(cache=True)
def compliant_wall_transition(y: np.ndarray, point: int, slot: int, system: System, mode: Mode, log: EventLog,
                              count: int, t: float) -> int:
    """Advance ``point``'s compliant episode at an event of its wall slot ``slot``; returns the event count."""
    phase = mode.ints[WALL_PHASE, point]
    if phase == OUT:
        wall = RIGHT_WALL if slot == 0 else LEFT_WALL
        _, jacobians, _ = contact_kinematics(y[:4], y[4:], system.p)
        approach = -inward(wall) * (jacobians[point, 0] @ y[4:])
        if approach <= 0.0:
            return count  # moving off the wall already: no contact begins
        mode.ints[WALL_SIDE, point] = wall
        mode.ints[WALL_PHASE, point] = COMPRESSION
        mode.ints[WALL_EVENT, point] = count
        mode.floats[PEAK_FORCE, point] = 0.0
        count = record_wall_hit(log, count, t, wall, point, y, y, 0.0)
        record_approach(log, count - 1, approach, np.nan)
        return count
    note_peak(y, point, system, mode, np.zeros(0))
    if phase == COMPRESSION:
        mode.ints[WALL_PHASE, point] = RESTITUTION
        return count
    if slot == 1:
        mode.ints[WALL_PHASE, point] = COMPRESSION
        return count
    _end_episode(log, mode, point, y, system)
    mode.ints[WALL_PHASE, point] = OUT
    return record_wall_change(log, count, t, WALL_LEAVE, mode.ints[WALL_SIDE, point], point, y)


@numba.njit(cache=True)
def _end_episode(log: EventLog, mode: Mode, point: int, y: np.ndarray, system: System) -> None:
    """Compliant: give the episode's ``wall_hit`` its "after" state ``y``, energy loss and peak force."""
    index = mode.ints[WALL_EVENT, point]
    if 0 <= index < log.time.shape[0]:
        log.after[index] = y
        before = log.before[index]
        log.energy_lost[index] = total_energy(system.model, before[:4], before[4:], system.p) \
            - total_energy(system.model, y[:4], y[4:], system.p)
    _close(log, mode, point)


@numba.njit(cache=True)
def note_peak(y: np.ndarray, point: int, system: System, mode: Mode, forces: np.ndarray) -> None:
    """Raise the open contact's peak force of ``point`` to its normal force at ``y``.

    ``forces`` are the engine's forces at ``y`` (rigid contact); compliant contact
    evaluates its force law.
    """
    if system.contact.compliant:
        force = normal_force(y, point, mode.ints[WALL_SIDE, point], system)
    else:
        force = forces[WALL_FORCES + 2 * point]
    mode.floats[PEAK_FORCE, point] = max(mode.floats[PEAK_FORCE, point], force)


@numba.njit(cache=True)
def note_peaks(y: np.ndarray, system: System, mode: Mode, forces: np.ndarray) -> None:
    """:func:`note_peak` for every point in contact (after each accepted step)."""
    for point in range(N_POINTS):
        if on_wall(mode.ints[WALL_PHASE, point]):
            note_peak(y, point, system, mode, forces)


@numba.njit(cache=True)
def close_wall_contacts(log: EventLog, mode: Mode, y: np.ndarray, system: System) -> None:
    """At the end of a run, close the contacts still open with the final state ``y``."""
    for point in range(N_POINTS):
        if mode.ints[WALL_EVENT, point] < 0:
            continue
        if system.contact.compliant:
            _end_episode(log, mode, point, y, system)
        else:
            _close(log, mode, point)
