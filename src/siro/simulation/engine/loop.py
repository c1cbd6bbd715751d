"""The integration loop: DOP853 steps, event location and the transitions at events.

One loop (:func:`run`) serves :func:`integrate`, which stores every output sample, and
:func:`integrate_reduced`, which folds them into the swing metrics
(:mod:`siro.simulation.engine.reduction`) for the batch engine: one code path, so the
motion is the same to the last bit whichever output is asked for.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import SYMMETRIC
from siro.simulation import dop853
from siro.simulation.engine.compliant import close_open_episodes, compliant_transition
from siro.simulation.engine.controller import LOCK_NOW, NEXT_TICK, Controller, no_controller, note_hook_torque, tick
from siro.simulation.engine.hook import hook_locked
from siro.simulation.engine.hook import lock as lock_hook
from siro.simulation.engine.hook import release as release_hook
from siro.simulation.engine.dynamics import (
    active_columns,
)
from siro.simulation.engine.events import (
    NO_EVENT,
    arm_slot_values,
    departing,
    earliest_event,
    event_values,
    quiet,
    slot_values,
)
from siro.simulation.engine.records import (
    CURRENT,
    FREE,
    N_SLOTS,
    OK,
    PHASE,
    REQUEST,
    TOO_MANY_EVENTS,
    TOO_MANY_STEPS,
    WALL_SLOTS,
    EngineSettings,
    EventLog,
    Mode,
    Step,
    System,
    new_event_log,
    new_mode,
)
from siro.simulation.engine.reduction import (
    Reduction,
    new_reduction,
    no_reduction,
    reduce_sample,
    scan_openings,
)
from siro.simulation.engine.rigid import initial_phase, release, rigid_impact
from siro.simulation.engine.stepping import (
    ACCEPTED,
    REJECTED,
    RHS_EVALUATIONS,
    advance_any,
    advance_stops,
    new_scratch,
    only_stops,
    rate,
    step_bound,
    stop_bound,
)
from siro.simulation.engine.wall import in_contact
from siro.simulation.engine.wall_events import (
    close_wall_contacts,
    compliant_wall_transition,
    note_peaks,
    rigid_wall_transition,
    settle,
)


class Outputs(NamedTuple):
    """Where the output samples go: a table, a reduction, or both.

    Attributes
    ----------
    samples : ndarray, shape (n, 8) or (0, 8)
        A row per sample time, or none to keep no table.
    reduction : Reduction
        Its row empty to fold nothing.
    """

    samples: np.ndarray
    reduction: Reduction


@numba.njit(cache=True)
def _wall_event(y: np.ndarray, slot: int, system: System, mode: Mode, log: EventLog, count: int,
                t: float) -> tuple[np.ndarray, int]:
    """The transition of wall slot ``slot`` at ``(t, y)``; returns ``(state after, event count)``."""
    point = (slot - WALL_SLOTS) // 2
    if system.contact.compliant:
        return y, compliant_wall_transition(y, point, slot % 2, system, mode, log, count, t)
    y, count = rigid_wall_transition(y, point, slot % 2, system, mode, log, count, t)
    return settle(y, system, mode, log, count, t)


@numba.njit(cache=True)
def _handle_event(y: np.ndarray, which: int, g_old: np.ndarray, system: System, mode: Mode, log: EventLog,
                  count: int, t: float) -> tuple[np.ndarray, int]:
    """The transition of event slot ``which`` at ``(t, y)``; returns ``(state after, event count)``."""
    side = which % 2
    if which >= WALL_SLOTS:
        y, count = _wall_event(y, which, system, mode, log, count, t)
        # Other points may meet the wall at the same instant (both tips of a
        # symmetric opening): take them now, one after the other, or their slots would
        # start the next step past zero and their contacts be missed.
        values = event_values(y, system, mode)
        for slot in range(WALL_SLOTS, N_SLOTS):
            if slot != which and g_old[slot] < 0.0 and values[slot] >= 0.0:
                y, count = _wall_event(y, slot, system, mode, log, count, t)
        return y, count
    arm = which // 2
    if not system.contact.compliant:
        if mode.ints[PHASE, arm] == FREE:
            y, count = rigid_impact(y, arm, side, system, mode, log, count, t)
        else:
            count = release(y, arm, system, mode.ints[PHASE, :2], log, count, t)
        if system.wall.enabled and in_contact(mode):
            mode.active[:] = active_columns(system.arm_mode, mode.ints[PHASE, :2])
            y, count = settle(y, system, mode, log, count, t)
        return y, count
    count = compliant_transition(y, arm, side, system, mode, log, count, t)
    if system.arm_mode != SYMMETRIC:
        # the other arm may cross at the same instant (a symmetric swing): take it now,
        # or its slot would start the next step already past zero and be missed
        other = 1 - arm
        values = event_values(y, system, mode)
        for sub in range(2):
            if g_old[2 * other + sub] < 0.0 and values[2 * other + sub] >= 0.0:
                count = compliant_transition(y, other, sub, system, mode, log, count, t)
                break
    return y, count


@numba.njit(cache=True)
def _released_at_tick(y: np.ndarray, forces: np.ndarray, system: System, mode: Mode, log: EventLog,
                      count: int, t: float) -> tuple[np.ndarray, int]:
    """Release a locked arm whose stop force the new inputs of a tick turned (the force
    jumps there, so no step sees it cross)."""
    values = slot_values(y, forces, system, mode)
    for arm in range(2):
        if mode.ints[PHASE, arm] != FREE and values[2 * arm] >= 0.0:
            count = release(y, arm, system, mode.ints[PHASE, :2], log, count, t)
    return y, count


@numba.njit(cache=True)
def run(y0: np.ndarray, sample_times: np.ndarray, t_end: float, system: System, settings: EngineSettings,
        outputs: Outputs, control: np.ndarray, controller: Controller) -> tuple[int, EventLog, int, int, np.ndarray]:
    """Integrate from ``t = 0`` to ``t_end``, handing each sample at ``sample_times`` to ``outputs``.

    Before each step the loop reads ``control[REQUEST]`` (see
    :mod:`siro.simulation.engine.records`): a status written there by another thread
    ends the run with that status. A ``controller`` with a finite period ends a step at
    each of its ticks and sets the actuators' inputs there
    (:mod:`siro.simulation.engine.controller`).

    Returns ``(n_samples_written, events, n_events, status, statistics)``; statistics
    are the counts of accepted and rejected steps and right-hand-side evaluations.
    """
    n_samples = sample_times.shape[0]
    # taken apart once: the samples are many, and each read of a record's field costs a
    # reference-count update
    samples, reduction = outputs
    keeping, folding = samples.shape[0] > 0, reduction.row.shape[0] > 0
    log = new_event_log(settings.event_capacity)
    # np.int64, not the literal 0: numba would compile every callee that takes the
    # count once for the type Literal[int](0) and once for int64, its whole call tree twice
    count = np.int64(0)
    y = y0.copy()
    mode = new_mode(active_columns(system.arm_mode, np.zeros(2, dtype=np.int64)), np.zeros(2, dtype=np.int64))
    mode.ints[PHASE, :2] = initial_phase(y, system, mode)
    if system.arm_mode == SYMMETRIC:
        mode.ints[PHASE, 1] = mode.ints[PHASE, 0]
    mode.active[:] = active_columns(system.arm_mode, mode.ints[PHASE, :2])
    system.drive[:] = 0.0
    ticking = controller.period < np.inf
    if ticking:
        if controller.noise[0] > 0.0 or controller.noise[1] > 0.0:
            np.random.seed(controller.seed)  # here: the generator is this thread's
        tick(controller, 0.0, y, system, mode)
    h = min(settings.first_step, step_bound(y, settings.first_step, system, mode, settings))
    t = 0.0
    scratch = new_scratch()
    k, statistics = scratch.k, scratch.statistics
    y_sample, coefficients = np.empty(8), np.empty((7, 8))
    rate(y, system, mode, scratch, 0, scratch.forces)
    statistics[RHS_EVALUATIONS] += 1
    g_old = departing(slot_values(y, scratch.forces, system, mode))
    # the steps' event functions in free space, written in place (g_old and g_new swap)
    free_space, g_new = not system.wall.enabled, g_old.copy()
    next_sample = np.int64(0)  # not Literal[int](0), as count above
    while next_sample < n_samples and sample_times[next_sample] <= 0.0:
        if keeping:
            samples[next_sample] = y
        if folding:
            reduce_sample(reduction, next_sample, sample_times, y, log, count, system)
        next_sample += 1
    status = OK
    while t < t_end:
        # one load per step, against the dozen right-hand sides of a step: free
        if control[REQUEST] != OK:
            status = control[REQUEST]
            break
        if statistics[ACCEPTED] + statistics[REJECTED] >= settings.max_steps:
            status = TOO_MANY_STEPS
            break
        bound = stop_bound(system, mode, settings) if free_space else step_bound(y, h, system, mode, settings)
        h = min(h, bound, t_end - t)
        if ticking:
            h = min(h, controller.memory[NEXT_TICK] - t)
        if only_stops(system, mode):
            norm, h, status = advance_stops(y, t, h, system, mode, settings, scratch)
        else:
            norm, h, status = advance_any(y, t, h, system, mode, settings, scratch)
        if status != OK:
            break
        y_new, forces = scratch.y_new, scratch.forces
        dop853.dense_coefficients(k, h, y, y_new, coefficients)
        if free_space:
            arm_slot_values(y_new, forces, system, mode, g_new)
        else:
            g_new = slot_values(y_new, forces, system, mode)
        if quiet(g_old, g_new, system, mode, scratch.force_range):
            fraction, which, sampled = NO_EVENT, np.int64(-1), False
        else:
            fraction, which, sampled = earliest_event(g_old, g_new, Step(coefficients, y, h, t), system, mode,
                                                      scratch.force_range)
        if sampled and h > settings.max_step:
            # the step came near the wall, whose gaps are sampled, not isolated: again, bounded
            statistics[REJECTED] += 1
            h = settings.max_step
            continue
        statistics[ACCEPTED] += 1
        step_end = t_end if h >= t_end - t else t + h
        t_next = step_end if which < 0 else t + fraction * h
        while next_sample < n_samples and sample_times[next_sample] <= t_next:
            dop853.interpolate_into(coefficients, y, (sample_times[next_sample] - t) / h, y_sample)
            if keeping:
                samples[next_sample] = y_sample
            if folding:
                reduce_sample(reduction, next_sample, sample_times, y_sample, log, count, system)
            next_sample += 1
        if which < 0:
            if system.wall.enabled and in_contact(mode):
                note_peaks(y_new, system, mode, forces)
            t = t_next
            y[:] = y_new
            k[0] = k[dop853.N_STAGES]
            g_old, g_new = g_new, g_old
            h *= dop853.step_factor(norm)
            if ticking and t >= controller.memory[NEXT_TICK] * (1.0 - 1e-15):
                tick(controller, t, y, system, mode)
                if controller.memory[LOCK_NOW] > 0.0:
                    y, count = lock_hook(y, system, mode.active, log, count, t)
                # the rate at y under the new inputs: the next step's first stage
                rate(y, system, mode, scratch, 0, scratch.forces)
                statistics[RHS_EVALUATIONS] += 1
                if mode.ints[PHASE, 0] != FREE or mode.ints[PHASE, 1] != FREE:
                    y, count = _released_at_tick(y, scratch.forces, system, mode, log, count, t)
                    mode.active[:] = active_columns(system.arm_mode, mode.ints[PHASE, :2])
                    rate(y, system, mode, scratch, 0, scratch.forces)
                if hook_locked(system):
                    note_hook_torque(controller, scratch.forces[1])
                g_old = departing(slot_values(y, scratch.forces, system, mode))
            continue
        t = t_next
        y = dop853.interpolate(coefficients, y, fraction)
        if which >= WALL_SLOTS and hook_locked(system):
            count = release_hook(y, system, log, count, t)  # the lock lets go on the wall
        y, count = _handle_event(y, which, g_old, system, mode, log, count, t)
        if hook_locked(system) and y[5] != y[4]:
            # an arm's impulse, taken with the hook free: the lock takes it too
            y, count = lock_hook(y, system, mode.active, log, count, t)
        if count > settings.event_capacity:
            status = TOO_MANY_EVENTS
            break
        mode.active[:] = active_columns(system.arm_mode, mode.ints[PHASE, :2])
        rate(y, system, mode, scratch, 0, scratch.forces)
        statistics[RHS_EVALUATIONS] += 1
        g_old = departing(slot_values(y, scratch.forces, system, mode))
    # episodes still open at the end are closed with the final state
    close_open_episodes(log, mode, y, system)
    close_wall_contacts(log, mode, y, system)
    return next_sample, log, min(count, settings.event_capacity), status, statistics


@numba.njit(cache=True, nogil=True)
def integrate(y0: np.ndarray, sample_times: np.ndarray, t_end: float, system: System,
              settings: EngineSettings, controller: Controller,
              control: np.ndarray) -> tuple[np.ndarray, int, EventLog, int, int, np.ndarray]:
    """Integrate the hybrid system from ``t = 0`` to ``t_end``, storing every sample.

    Parameters
    ----------
    y0 : ndarray, shape (8,)
        Initial ``(theta, psi, alpha1, alpha2, rates)`` in rad and rad/s.
    sample_times : ndarray, shape (n,)
        Increasing output times in [0, t_end], s.
    t_end : float
        s.
    system : System
    settings : EngineSettings
    controller : Controller
        The sampled controller (:func:`~siro.simulation.engine.controller.no_controller`:
        a passive run); its log fills as it ticks.
    control : ndarray of int64, shape (CONTROL_SIZE,)
        Read before each step: a status in ``control[REQUEST]`` stops the run with
        that status (:mod:`siro.simulation.engine.records`). The GIL is released
        during the call, so another thread can write it.

    Returns
    -------
    tuple
        ``(samples (n, 8), n_samples_written, events, n_events, status, statistics
        [accepted, rejected, rhs_evaluations])``.
    """
    control[CURRENT] = 0  # running: from here the waiting thread counts the budget
    samples = np.empty((sample_times.shape[0], 8))
    written, log, n_events, status, statistics = run(y0, sample_times, t_end, system, settings,
                                                     Outputs(samples, no_reduction()), control, controller)
    return samples, written, log, n_events, status, statistics


@numba.njit(cache=True)
def integrate_reduced(y0: np.ndarray, sample_times: np.ndarray, t_end: float, system: System,
                      settings: EngineSettings, final_window: float, samples: np.ndarray,
                      control: np.ndarray) -> tuple[Reduction, int, EventLog, int, int, np.ndarray]:
    """:func:`integrate`, folding the samples into the swing metrics as well as (or instead of) storing them.

    Parameters
    ----------
    y0, sample_times, t_end, system, settings, control
        As in :func:`integrate`.
    final_window : float
        Length of the closing window of ``final_psi_amplitude``, s.
    samples : ndarray, shape (n, 8) or (0, 8)
        Filled with the samples as :func:`integrate` returns them when it has a row per
        sample time; empty to keep none.

    Returns
    -------
    tuple
        ``(reduction, n_samples_written, events, n_events, status, statistics)``; the
        reduction's sample-based metrics and openings are final, its event-based ones
        are filled by :func:`siro.simulation.engine.reduction.finish_metrics`.
    """
    reduction = new_reduction(sample_times, final_window, system.arm_mode)
    written, log, n_events, status, statistics = run(y0, sample_times, t_end, system, settings,
                                                     Outputs(samples, reduction), control, no_controller())
    scan_openings(reduction, log, n_events)
    return reduction, written, log, n_events, status, statistics
