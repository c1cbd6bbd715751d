"""The compiled hybrid integrator: DOP853 with exact event location and stop contacts.

Each arm has two stops, the shoulder (``alpha = stop_angle``, it can only push the arm
back) and the body (``alpha = fold_angle``, it can only push the arm open). With
**rigid** contact an arm is ``FREE``, ``LOCKED_SHOULDER`` or ``LOCKED_BODY``:

* free -> a stop is reached (event ``alpha - stop`` crossing zero): a generalised
  impulse along that arm's coordinate reverses its rate with restitution ``e``
  (Newton's law); other locked arms take an impulsive reaction, and are released if
  it would have to pull (a two-contact complementarity solved exactly). If the
  rebound is below ``lock_velocity`` the impact is plastic and the arm locks, provided
  the stop force it then needs presses (otherwise it leaves the stop at rest): this
  is what ends a Zeno sequence of shrinking bounces after finitely many events.
* locked -> the stop force (the generalised constraint torque, from
  :func:`siro.model.equations.constrained_accelerations`) crosses zero, i.e. would
  turn tensile: the arm is released with zero rate.

With **compliant** contact the arms are always free and a Hunt-Crossley torque
``k d^n (1 + c/k d')`` acts on a penetration ``d`` past a stop; the engine tracks each
contact episode (onset, maximum compression, separation or coming to rest) so that
the same events are reported: ``stop_hit`` at onset (its "after" state and energy
loss at the end of the rebound), ``lock`` when the arm comes to rest pressed on the
stop, ``unlock`` when it separates from that rest.

All event functions are written to trigger when they rise through zero; a root is
located on the step's 7th-order interpolant by the Illinois method to about 1e-13 s.
The right-hand side and event logic are plain numba functions of arrays so that the
batch engine can reuse them. One loop (``_run``) serves :func:`integrate`, which stores
every output sample, and :func:`integrate_reduced`, which folds them into the quantities
the swing metrics need (the batch engine, :mod:`siro.simulation.batch`).
"""

from __future__ import annotations

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
import numba
import numpy as np

from siro.model.equations import (
    FIXED,
    SYMMETRIC,
    arm_column,
    constrained_accelerations,
    mass_and_forcing,
    solve_spd,
    structural_basis,
    total_energy,
)
from siro.simulation import dop853

FREE = 0
LOCKED_SHOULDER = 1
LOCKED_BODY = 2

OUT = 0
COMPRESSION = 1
RESTITUTION = 2
RESTING = 3

SHOULDER = 0
BODY = 1

STOP_HIT = 0
LOCK = 1
UNLOCK = 2

BOTH_ARMS = 2

OK = 0
TOO_MANY_EVENTS = 1
STEP_TOO_SMALL = 2
TOO_MANY_STEPS = 3
STATUS_MESSAGES: dict[int, str] = {
    OK: "ok",
    TOO_MANY_EVENTS: "more events than the event capacity (chattering?)",
    STEP_TOO_SMALL: "step size fell below 1e-14 s (stiff or singular dynamics)",
    TOO_MANY_STEPS: "step limit reached",
}

# reduction vector layout (see integrate_reduced)
(R_OPENING_ARM1, R_OPENING_ARM2, R_OPENED_AT, R_SCANNED, R_PEAK_THETA_AFTER, R_PEAK_PSI_AFTER, R_PEAK_PSI_BEFORE,
 R_CLOSING_FROM, R_FINAL_PSI, R_ENERGY_FIRST, R_ENERGY_LAST) = range(11)
N_REDUCTION = 11
# contact vector layout
COMPLIANT, RESTITUTION_COEF, STIFFNESS, EXPONENT, DAMPING, LOCK_VELOCITY = range(6)
# solver vector layout
RTOL, ATOL, FIRST_STEP, MAX_STEP, MAX_STEPS = range(5)

SIMULTANEOUS_ANGLE = 1e-9  # rad: another arm this close to its stop hits with the first
NEVER = -1.0  # value of an unused event slot: never rises through zero
SCAN_POINTS = 8  # interior samples of a step's interpolant for state-only event slots
DEPARTING = 1e-300  # a slot on zero at a restart counts as just below it


@numba.njit(cache=True)
def contact_torque(alpha: float, alpha_dot: float, stops: np.ndarray, contact: np.ndarray) -> float:
    """Hunt-Crossley stop torque on one arm's coordinate, N m (zero out of contact)."""
    torque = 0.0
    for side, sign in ((SHOULDER, 1.0), (BODY, -1.0)):
        depth = sign * (alpha - stops[side])
        if depth > 0.0:
            rate = sign * alpha_dot
            power = depth ** contact[EXPONENT]
            force = contact[STIFFNESS] * power + contact[DAMPING] * power * rate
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
def accelerations(y, model, arm_mode, p, basis, active, stops, contact):
    """``(qdd, residual)`` at state ``y = (q, qd)``; see ``constrained_accelerations``."""
    q = y[:4]
    qd = y[4:]
    mass, forcing = mass_and_forcing(model, q, qd, p)
    if contact[COMPLIANT] != 0.0 and arm_mode != FIXED:
        for arm in range(2):
            forcing[2 + arm] += contact_torque(q[2 + arm], qd[2 + arm], stops, contact)
    return constrained_accelerations(mass, forcing, basis, active, np.zeros(basis.shape[1]))


@numba.njit(cache=True)
def derivative(y, model, arm_mode, p, basis, active, stops, contact):
    """Time derivative of the state ``y = (q, qd)``, shape (8,)."""
    return derivative_and_forces(y, model, arm_mode, p, basis, active, stops, contact)[0]


@numba.njit(cache=True)
def derivative_and_forces(y, model, arm_mode, p, basis, active, stops, contact):
    """``(derivative, residual)``: the state's rate and the stop forces of locked arms.

    One solve gives both; the engine uses the forces for the event functions at the
    points where it needs the derivative anyway.
    """
    qdd, residual = accelerations(y, model, arm_mode, p, basis, active, stops, contact)
    out = np.empty(8)
    out[:4] = y[4:]
    out[4:] = qdd
    return out, residual


@numba.njit(cache=True)
def event_values(y, model, arm_mode, p, basis, active, stops, contact, phase, contact_phase, contact_stop):
    """The four event functions (two slots per arm), each triggering on a rise through 0."""
    return _event_values(y, model, arm_mode, p, basis, active, stops, contact, phase, contact_phase,
                         contact_stop, True)


@numba.njit(cache=True)
def _event_values(y, model, arm_mode, p, basis, active, stops, contact, phase, contact_phase, contact_stop,
                  with_forces):
    """:func:`event_values`; without ``with_forces`` the stop-force slots of locked arms are
    left unused, which spares the solve for the accelerations."""
    residual = np.zeros(4)
    if with_forces and contact[COMPLIANT] == 0.0 and (phase[0] != FREE or phase[1] != FREE):
        _, residual = accelerations(y, model, arm_mode, p, basis, active, stops, contact)
    return _slot_values(y, residual, arm_mode, stops, contact, phase, contact_phase, contact_stop)


@numba.njit(cache=True)
def _slot_values(y, residual, arm_mode, stops, contact, phase, contact_phase, contact_stop):
    """The event functions at ``y`` given the stop forces ``residual`` (see :func:`event_values`)."""
    values = np.full(4, NEVER)
    if arm_mode == FIXED:
        return values
    n_arms = 1 if arm_mode == SYMMETRIC else 2
    for arm in range(n_arms):
        alpha = y[2 + arm]
        alpha_dot = y[6 + arm]
        slot = 2 * arm
        if contact[COMPLIANT] == 0.0:
            if phase[arm] == FREE:
                values[slot] = alpha - stops[SHOULDER]
                values[slot + 1] = stops[BODY] - alpha
            elif phase[arm] == LOCKED_SHOULDER:
                values[slot] = residual[arm_column(arm_mode, arm)]
            else:
                values[slot] = -residual[arm_column(arm_mode, arm)]
        else:
            sign = 1.0 if contact_stop[arm] == SHOULDER else -1.0
            depth = sign * (alpha - stops[contact_stop[arm]])
            rate = sign * alpha_dot
            if contact_phase[arm] == OUT:
                values[slot] = alpha - stops[SHOULDER]
                values[slot + 1] = stops[BODY] - alpha
            elif contact_phase[arm] == COMPRESSION:
                values[slot] = -rate
            elif contact_phase[arm] == RESTITUTION:
                values[slot] = -depth
                values[slot + 1] = rate
            else:
                values[slot] = -depth
    return values


@numba.njit(cache=True)
def _locate(slot, low, f_low, high, f_high, coefficients, y_old, h, t, model, arm_mode, p, basis, active,
            stops, contact, phase, contact_phase, contact_stop):
    """Fraction of the step where event ``slot`` rises through zero in [low, high] (Illinois).

    Returns the upper end of the final bracket, so the located state has crossed.
    """
    tolerance = 1e-13 * max(1.0, abs(t)) / h
    side = 0
    for _ in range(200):
        if high - low <= tolerance:
            break
        x = (low * f_high - high * f_low) / (f_high - f_low)
        if not (low < x < high):
            x = 0.5 * (low + high)
        value = event_values(interpolate_state(coefficients, y_old, x), model, arm_mode, p, basis,
                             active, stops, contact, phase, contact_phase, contact_stop)[slot]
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
def _earliest_event(g_old, g_new, coefficients, y_old, h, t, model, arm_mode, p, basis, active, stops,
                    contact, phase, contact_phase, contact_stop):
    """``(fraction, slot)`` of the first event in the step, or ``(2.0, -1)`` if none.

    Slots that depend on the state alone (an arm's angle or rate) are also sampled at
    ``SCAN_POINTS`` interior points of the interpolant, so that an excursion away from
    a stop and back (a rebound) shorter than the step is not missed; stop-force slots
    of locked arms vary slowly and are checked at the step's ends only.
    """
    fraction, which = 2.0, -1
    scanned = np.zeros(4, dtype=np.bool_)
    for slot in range(4):
        if g_old[slot] == NEVER and g_new[slot] == NEVER:
            continue
        if contact[COMPLIANT] != 0.0 or phase[slot // 2] == FREE:
            scanned[slot] = True
        elif g_old[slot] < 0.0 and g_new[slot] >= 0.0:
            x = _locate(slot, 0.0, g_old[slot], 1.0, g_new[slot], coefficients, y_old, h, t, model, arm_mode, p,
                        basis, active, stops, contact, phase, contact_phase, contact_stop)
            if x < fraction:
                fraction, which = x, slot
    if not scanned.any():
        return fraction, which
    # one evaluation per interior point serves every scanned slot
    x_low, f_low = 0.0, g_old
    for j in range(1, SCAN_POINTS + 1):
        if x_low >= fraction:
            break
        x_high = j / SCAN_POINTS
        if j == SCAN_POINTS:
            f_high = g_new
        else:
            f_high = _event_values(interpolate_state(coefficients, y_old, x_high), model, arm_mode, p, basis,
                                   active, stops, contact, phase, contact_phase, contact_stop, False)
        crossed = False
        for slot in range(4):
            if scanned[slot] and f_low[slot] < 0.0 and f_high[slot] >= 0.0:
                x = _locate(slot, x_low, f_low[slot], x_high, f_high[slot], coefficients, y_old, h, t, model,
                            arm_mode, p, basis, active, stops, contact, phase, contact_phase, contact_stop)
                crossed = True
                if x < fraction:
                    fraction, which = x, slot
        if crossed:
            break
        x_low, f_low = x_high, f_high
    return fraction, which


@numba.njit(cache=True)
def _departing(values):
    """Event values at a restart: a slot sitting exactly on zero is leaving it.

    Marking it just negative lets an immediate return (a rebound within the first
    step) register as a crossing.
    """
    for slot in range(values.shape[0]):
        if values[slot] == 0.0:
            values[slot] = -DEPARTING
    return values


@numba.njit(cache=True)
def interpolate_state(coefficients, y_old, x):
    """Dense-output state at fraction ``x`` of the current step."""
    return dop853.interpolate(coefficients, y_old, x)


@numba.njit(cache=True)
def _impulse(y, model, p, basis, columns, targets, n_targets):
    """Apply the generalised impulse that sets the rates of ``columns`` to ``targets``.

    Returns ``(new_y, impulses)``; impulses are generalised (N m s) along each column.
    """
    q = y[:4]
    mass, _ = mass_and_forcing(model, q, y[4:], p)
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
def _holds(y, model, arm_mode, p, basis, stops, contact, phase, arm):
    """Whether a locked ``arm`` (phase already set) is pressed on its stop."""
    active = active_columns(arm_mode, phase)
    _, residual = accelerations(y, model, arm_mode, p, basis, active, stops, contact)
    force = residual[arm_column(arm_mode, arm)]
    return force <= 0.0 if phase[arm] == LOCKED_SHOULDER else force >= 0.0


@numba.njit(cache=True)
def _record(records, count, t, kind, arm, stop, before, after, lost):
    times, kinds, arms, stops_, befores, afters, losses = records
    if count >= times.shape[0]:
        return count + 1
    times[count] = t
    kinds[count] = kind
    arms[count] = arm
    stops_[count] = stop
    befores[count] = before
    afters[count] = after
    losses[count] = lost
    return count + 1


@numba.njit(cache=True)
def _rigid_impact(y, arm, stop_side, model, arm_mode, p, basis, stops, contact, phase, records, count, t):
    """Impact of ``arm`` on ``stop_side``; updates ``phase`` in place, returns ``(y, count)``."""
    symmetric = arm_mode == SYMMETRIC
    hitting = np.zeros(2, dtype=np.bool_)
    hitting[arm] = True
    sides = np.array([stop_side, stop_side])
    if not symmetric:
        other = 1 - arm
        for side, sign in ((SHOULDER, 1.0), (BODY, -1.0)):
            if phase[other] == FREE and abs(y[2 + other] - stops[side]) <= SIMULTANEOUS_ANGLE \
                    and sign * y[6 + other] > 0.0:
                hitting[other] = True
                sides[other] = side
    n_arms = 1 if symmetric else 2
    y = y.copy()
    for a in range(2):
        if hitting[a] or (symmetric and a == 1):
            y[2 + a] = stops[sides[a]]
    before = y.copy()
    energy_before = total_energy(model, y[:4], y[4:], p)
    e = contact[RESTITUTION_COEF]
    locked_now = phase.copy()
    held = phase.copy()
    held_after = y
    for attempt in range(2):
        columns = np.empty(2, dtype=np.int64)
        targets = np.empty(2)
        n = 0
        for a in range(n_arms):
            column = arm_column(arm_mode, a)
            if hitting[a]:
                rebound = -e * y[6 + a]
                if abs(rebound) < contact[LOCK_VELOCITY]:
                    rebound = 0.0
                columns[n], targets[n] = column, rebound
                n += 1
            elif locked_now[a] != FREE:
                columns[n], targets[n] = column, 0.0
                n += 1
        after, impulses = _impulse(y, model, p, basis, columns, targets, n)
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
                if held[a] != FREE and locked_now[a] == FREE and abs(after[6 + a]) < contact[LOCK_VELOCITY]:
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
    hit_arm = BOTH_ARMS if symmetric or (hitting[0] and hitting[1]) else arm
    lost = energy_before - total_energy(model, after[:4], after[4:], p)
    count = _record(records, count, t, STOP_HIT, hit_arm, stop_side, before, after, lost)
    for a in range(n_arms):
        if phase[a] != FREE and locked_now[a] == FREE:
            count = _record(records, count, t, UNLOCK, a, SHOULDER if phase[a] == LOCKED_SHOULDER else BODY,
                            after, after, 0.0)
            phase[a] = FREE
    for a in range(n_arms):
        if hitting[a] and after[6 + a] == 0.0 and phase[a] == FREE:
            trial = phase.copy()
            trial[a] = LOCKED_SHOULDER if sides[a] == SHOULDER else LOCKED_BODY
            if symmetric:
                trial[1] = trial[0]
            if _holds(after, model, arm_mode, p, basis, stops, contact, trial, a):
                phase[:] = trial
                count = _record(records, count, t, LOCK, BOTH_ARMS if symmetric else a, sides[a],
                                after, after, 0.0)
    return after, count


@numba.njit(cache=True)
def initial_phase(y, model, arm_mode, p, stops, contact):
    """Arms that start on a stop are locked there if the stop presses on them."""
    phase = np.zeros(2, dtype=np.int64)
    if arm_mode == FIXED or contact[COMPLIANT] != 0.0:
        return phase
    basis = structural_basis(arm_mode)
    for arm in range(1 if arm_mode == SYMMETRIC else 2):
        for side, locked in ((SHOULDER, LOCKED_SHOULDER), (BODY, LOCKED_BODY)):
            if y[2 + arm] == stops[side] and y[6 + arm] == 0.0:
                trial = phase.copy()
                trial[arm] = locked
                if arm_mode == SYMMETRIC:
                    trial[1] = locked
                if _holds(y, model, arm_mode, p, basis, stops, contact, trial, arm):
                    phase[:] = trial
    return phase


@numba.njit(cache=True)
def _scan_openings(reduction, records, count):
    """Note each arm's first shoulder hit among the records not yet scanned."""
    times, kinds, arms, stops_ = records[0], records[1], records[2], records[3]
    for i in range(int(reduction[R_SCANNED]), min(count, times.shape[0])):
        if kinds[i] == STOP_HIT and stops_[i] == SHOULDER:
            for arm in range(2):
                if (arms[i] == arm or arms[i] == BOTH_ARMS) and np.isnan(reduction[R_OPENING_ARM1 + arm]):
                    reduction[R_OPENING_ARM1 + arm] = times[i]
    reduction[R_SCANNED] = min(count, times.shape[0])
    if np.isnan(reduction[R_OPENED_AT]) and not np.isnan(reduction[R_OPENING_ARM1]) \
            and not np.isnan(reduction[R_OPENING_ARM2]):
        reduction[R_OPENED_AT] = max(reduction[R_OPENING_ARM1], reduction[R_OPENING_ARM2])


@numba.njit(cache=True)
def _reduce_sample(reduction, index, sample_times, y, records, count, model, p):
    """Fold one output sample into the running reduction (see :func:`integrate_reduced`)."""
    _scan_openings(reduction, records, count)
    theta, psi = abs(y[0]), abs(y[1])
    if sample_times[index] >= reduction[R_OPENED_AT]:
        if np.isnan(reduction[R_PEAK_THETA_AFTER]) or theta > reduction[R_PEAK_THETA_AFTER]:
            reduction[R_PEAK_THETA_AFTER] = theta
        if np.isnan(reduction[R_PEAK_PSI_AFTER]) or psi > reduction[R_PEAK_PSI_AFTER]:
            reduction[R_PEAK_PSI_AFTER] = psi
    elif psi > reduction[R_PEAK_PSI_BEFORE]:
        reduction[R_PEAK_PSI_BEFORE] = psi
    if sample_times[index] >= reduction[R_CLOSING_FROM] and psi > reduction[R_FINAL_PSI]:
        reduction[R_FINAL_PSI] = psi
    if index == 0:
        reduction[R_ENERGY_FIRST] = total_energy(model, y[:4], y[4:], p)
    if index == sample_times.shape[0] - 1:
        reduction[R_ENERGY_LAST] = total_energy(model, y[:4], y[4:], p)


@numba.njit(cache=True)
def _emit(samples, reduction, index, sample_times, y, records, count, model, p):
    """Hand one output sample to the outputs in use: the table, the reduction or both."""
    if samples.shape[0] > 0:
        samples[index] = y
    if reduction.shape[0] > 0:
        _reduce_sample(reduction, index, sample_times, y, records, count, model, p)


@numba.njit(cache=True)
def integrate(y0, sample_times, t_end, model, arm_mode, p, stops, contact, solver, event_capacity):
    """Integrate the hybrid system from ``t = 0`` to ``t_end``.

    Parameters
    ----------
    y0 : ndarray, shape (8,)
        Initial ``(theta, psi, alpha1, alpha2, rates)`` in rad and rad/s.
    sample_times : ndarray, shape (n,)
        Increasing output times in [0, t_end], s.
    model, arm_mode : int
        See :mod:`siro.model.equations`.
    p : ndarray, shape (14,)
        Parameter vector.
    stops : ndarray, shape (2,)
        ``(stop_angle, fold_angle)`` in rad (indexed by SHOULDER, BODY).
    contact : ndarray, shape (6,)
        ``(compliant, restitution, stiffness, exponent, damping, lock_velocity)``.
    solver : ndarray, shape (5,)
        ``(rtol, atol, first_step, max_step, max_steps)``.
    event_capacity : int
        Maximum number of events recorded.

    Returns
    -------
    tuple
        ``(samples (n, 8), n_samples_written, event arrays, n_events, status,
        statistics [accepted, rejected, rhs_evaluations])``.
    """
    samples = np.empty((sample_times.shape[0], 8))
    written, records, n_events, status, statistics = _run(
        y0, sample_times, t_end, model, arm_mode, p, stops, contact, solver, event_capacity, samples,
        np.empty(0))
    return samples, written, records, n_events, status, statistics


@numba.njit(cache=True)
def _new_reduction(sample_times, final_window, arm_mode):
    """A fresh reduction vector for :func:`integrate_reduced`, shape (N_REDUCTION,)."""
    reduction = np.full(N_REDUCTION, np.nan)
    reduction[R_SCANNED] = 0.0
    reduction[R_PEAK_PSI_BEFORE] = 0.0
    reduction[R_FINAL_PSI] = 0.0
    reduction[R_CLOSING_FROM] = sample_times[-1] - final_window
    if arm_mode == FIXED:
        # fixed arms are open from the start
        reduction[R_OPENED_AT] = 0.0
    return reduction


@numba.njit(cache=True)
def integrate_reduced(y0, sample_times, t_end, model, arm_mode, p, stops, contact, solver, event_capacity,
                      final_window, samples):
    """:func:`integrate`, reducing the samples on the fly instead of (or as well as) storing them.

    The same loop as :func:`integrate` (one code path: the outputs differ, the motion
    does not). Each output sample at ``sample_times`` is folded into a reduction
    vector, indexed by the ``R_*`` constants: each arm's first shoulder hit
    (``R_OPENING_ARM1``, ``R_OPENING_ARM2``, NaN if none) and the later of the two
    (``R_OPENED_AT``; 0 with fixed arms), the largest ``|theta|`` and ``|psi|`` over the
    samples at or after it (``R_PEAK_THETA_AFTER``, ``R_PEAK_PSI_AFTER``, NaN if none),
    the largest ``|psi|`` before it (``R_PEAK_PSI_BEFORE``), the largest ``|psi|`` over
    the samples in the last ``final_window`` seconds (``R_FINAL_PSI``), and the energy
    of the first and last samples (``R_ENERGY_FIRST``, ``R_ENERGY_LAST``), J. These are
    the sample-based quantities of :func:`siro.analysis.metrics.swing_metrics`, computed
    on the same samples, so they are the same numbers. A sample that falls exactly on
    the opening instant counts as before it.

    Parameters
    ----------
    y0, sample_times, t_end, model, arm_mode, p, stops, contact, solver, event_capacity
        As in :func:`integrate`.
    final_window : float
        Length of the closing window, s.
    samples : ndarray, shape (n, 8) or (0, 8)
        Filled with the samples as :func:`integrate` returns them when it has a row per
        sample time; empty to keep none.

    Returns
    -------
    tuple
        ``(reduction (N_REDUCTION,), n_samples_written, event arrays, n_events, status,
        statistics)``.
    """
    reduction = _new_reduction(sample_times, final_window, arm_mode)
    written, records, n_events, status, statistics = _run(
        y0, sample_times, t_end, model, arm_mode, p, stops, contact, solver, event_capacity, samples, reduction)
    _scan_openings(reduction, records, n_events)
    return reduction, written, records, n_events, status, statistics


@numba.njit(cache=True)
def _run(y0, sample_times, t_end, model, arm_mode, p, stops, contact, solver, event_capacity, samples, reduction):
    """The integration loop behind :func:`integrate` and :func:`integrate_reduced`.

    Each output sample goes to ``samples`` if it has rows and into ``reduction`` if it
    has entries; returns ``(n_samples_written, event arrays, n_events, status,
    statistics)``.
    """
    n_samples = sample_times.shape[0]
    records = (
        np.empty(event_capacity), np.empty(event_capacity, dtype=np.int64),
        np.empty(event_capacity, dtype=np.int64), np.empty(event_capacity, dtype=np.int64),
        np.empty((event_capacity, 8)), np.empty((event_capacity, 8)), np.empty(event_capacity),
    )
    count = 0
    statistics = np.zeros(3, dtype=np.int64)
    basis = structural_basis(arm_mode)
    y = y0.copy()
    phase = initial_phase(y, model, arm_mode, p, stops, contact)
    if arm_mode == SYMMETRIC:
        phase[1] = phase[0]
    contact_phase = np.zeros(2, dtype=np.int64)
    contact_stop = np.zeros(2, dtype=np.int64)
    open_event = np.full(2, -1, dtype=np.int64)
    active = active_columns(arm_mode, phase)
    rtol, atol = solver[RTOL], solver[ATOL]
    max_step = solver[MAX_STEP]
    h = min(solver[FIRST_STEP], max_step)
    t = 0.0
    k = np.empty((dop853.N_STAGES_EXTENDED, 8))
    k[0], forces = derivative_and_forces(y, model, arm_mode, p, basis, active, stops, contact)
    statistics[2] += 1
    g_old = _departing(_slot_values(y, forces, arm_mode, stops, contact, phase, contact_phase, contact_stop))
    next_sample = 0
    while next_sample < n_samples and sample_times[next_sample] <= 0.0:
        _emit(samples, reduction, next_sample, sample_times, y, records, count, model, p)
        next_sample += 1
    status = OK
    while t < t_end:
        if statistics[0] + statistics[1] >= solver[MAX_STEPS]:
            status = TOO_MANY_STEPS
            break
        h = min(h, max_step, t_end - t)
        while True:
            for s in range(1, dop853.N_STAGES):
                k[s] = derivative(y + dop853.stage_increment(k, s, h), model, arm_mode, p, basis, active,
                                  stops, contact)
            y_new = y + dop853.solution_increment(k, h)
            k[dop853.N_STAGES], forces = derivative_and_forces(y_new, model, arm_mode, p, basis, active, stops,
                                                               contact)
            statistics[2] += dop853.N_STAGES
            norm = dop853.error_norm(k, h, y, y_new, rtol, atol)
            if np.isfinite(norm) and norm <= 1.0:
                break
            statistics[1] += 1
            h *= dop853.MIN_FACTOR if not np.isfinite(norm) else dop853.step_factor(norm)
            if h < 1e-14 * max(1.0, t):
                status = STEP_TOO_SMALL
                break
        if status != OK:
            break
        statistics[0] += 1
        for s in range(dop853.N_STAGES + 1, dop853.N_STAGES_EXTENDED):
            k[s] = derivative(y + dop853.stage_increment(k, s, h), model, arm_mode, p, basis, active,
                              stops, contact)
        statistics[2] += dop853.N_STAGES_EXTENDED - dop853.N_STAGES - 1
        coefficients = dop853.dense_coefficients(k, h, y, y_new)
        g_new = _slot_values(y_new, forces, arm_mode, stops, contact, phase, contact_phase, contact_stop)
        fraction, which = _earliest_event(g_old, g_new, coefficients, y, h, t, model, arm_mode, p, basis, active,
                                          stops, contact, phase, contact_phase, contact_stop)
        step_end = t_end if h >= t_end - t else t + h
        t_next = step_end if which < 0 else t + fraction * h
        while next_sample < n_samples and sample_times[next_sample] <= t_next:
            _emit(samples, reduction, next_sample, sample_times,
                  interpolate_state(coefficients, y, (sample_times[next_sample] - t) / h), records, count, model, p)
            next_sample += 1
        if which < 0:
            t = t_next
            y = y_new
            k[0] = k[dop853.N_STAGES]
            g_old = g_new
            h *= dop853.step_factor(norm)
            continue
        t = t_next
        y = interpolate_state(coefficients, y, fraction)
        arm = which // 2
        side = which % 2
        if contact[COMPLIANT] == 0.0:
            if phase[arm] == FREE:
                y, count = _rigid_impact(y, arm, side, model, arm_mode, p, basis, stops, contact, phase,
                                         records, count, t)
            else:
                stop_side = SHOULDER if phase[arm] == LOCKED_SHOULDER else BODY
                count = _record(records, count, t, UNLOCK, BOTH_ARMS if arm_mode == SYMMETRIC else arm,
                                stop_side, y, y, 0.0)
                phase[arm] = FREE
                if arm_mode == SYMMETRIC:
                    phase[1] = FREE
        else:
            count = _compliant_transition(y, arm, side, model, arm_mode, p, contact_phase, contact_stop,
                                          open_event, records, count, t)
            if arm_mode != SYMMETRIC:
                # the other arm may cross at the same instant (a symmetric swing): take it now,
                # or its slot would start the next step already past zero and be missed
                other = 1 - arm
                values = event_values(y, model, arm_mode, p, basis, active, stops, contact, phase, contact_phase,
                                      contact_stop)
                for sub in range(2):
                    if g_old[2 * other + sub] < 0.0 and values[2 * other + sub] >= 0.0:
                        count = _compliant_transition(y, other, sub, model, arm_mode, p, contact_phase,
                                                      contact_stop, open_event, records, count, t)
                        break
        if count > event_capacity:
            status = TOO_MANY_EVENTS
            break
        active = active_columns(arm_mode, phase)
        k[0], forces = derivative_and_forces(y, model, arm_mode, p, basis, active, stops, contact)
        statistics[2] += 1
        g_old = _departing(_slot_values(y, forces, arm_mode, stops, contact, phase, contact_phase, contact_stop))
    # episodes still open at the end are closed with the final state
    for arm in range(2):
        if open_event[arm] >= 0 and open_event[arm] < event_capacity:
            records[5][open_event[arm]] = y
            records[6][open_event[arm]] = total_energy(model, records[4][open_event[arm]][:4],
                                                       records[4][open_event[arm]][4:], p) \
                - total_energy(model, y[:4], y[4:], p)
    return next_sample, records, min(count, event_capacity), status, statistics


@numba.njit(cache=True)
def _compliant_transition(y, arm, side, model, arm_mode, p, contact_phase, contact_stop, open_event,
                          records, count, t):
    """Advance one arm's compliant contact episode at an event; returns the event count."""
    who = BOTH_ARMS if arm_mode == SYMMETRIC else arm
    phase_now = contact_phase[arm]
    if phase_now == OUT:
        contact_stop[arm] = side
        contact_phase[arm] = COMPRESSION
        open_event[arm] = count
        count = _record(records, count, t, STOP_HIT, who, side, y, y, 0.0)
    elif phase_now == COMPRESSION:
        contact_phase[arm] = RESTITUTION
    elif phase_now == RESTITUTION:
        index = open_event[arm]
        if index < records[0].shape[0]:
            records[5][index] = y
            records[6][index] = total_energy(model, records[4][index][:4], records[4][index][4:], p) \
                - total_energy(model, y[:4], y[4:], p)
        open_event[arm] = -1
        if side == 0:
            contact_phase[arm] = OUT
        else:
            contact_phase[arm] = RESTING
            count = _record(records, count, t, LOCK, who, contact_stop[arm], y, y, 0.0)
    else:
        contact_phase[arm] = OUT
        count = _record(records, count, t, UNLOCK, who, contact_stop[arm], y, y, 0.0)
    return count
