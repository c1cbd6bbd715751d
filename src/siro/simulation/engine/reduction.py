"""The swing metrics folded on the fly, sample by sample, inside the compiled loop.

The reduction fills a row laid out as :mod:`siro.simulation.metric_layout` declares,
from the same samples and events that :func:`siro.simulation.metric_layout.metric_values`
reads from a result, in the same order of operations, so the numbers are the same to
the last bit. The sample-based metrics are folded as the samples come
(:func:`reduce_sample`); the event-based ones at the end (:func:`finish_metrics`).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import FIXED, total_energy
from siro.simulation.engine.records import (
    BOTH_ARMS,
    SHOULDER,
    STOP_HIT,
    WALL_HIT,
    EventLog,
    System,
)
from siro.simulation.engine.wall import left_wall, right_wall, smallest_gap
from siro.simulation.metric_layout import (
    ENERGY_LOST,
    FINAL_PSI_AMPLITUDE,
    FIRST_WALL_CONTACT,
    IMPACTS,
    LARGEST_PSI_DOT_JUMP,
    MIN_WALL_CLEARANCE,
    N_METRICS,
    OPENING_TIME,
    OPENING_TIME_ARM1,
    OPENING_TIME_ARM2,
    PEAK_PSI_AFTER_OPENING,
    PEAK_PSI_DURING_OPENING,
    PEAK_THETA_AFTER_OPENING,
    PEAK_WALL_FORCE,
    PEAK_WALL_IMPACT_SPEED,
    PSI_DOT_AFTER_IMPACT,
    PSI_DOT_BEFORE_IMPACT,
    WALL_CONTACTS,
)


class Reduction(NamedTuple):
    """A metric row being filled.

    Attributes
    ----------
    row : ndarray, shape (N_METRICS,) or (0,)
        The metrics (empty: no reduction wanted). While the run goes on,
        ``row[OPENING_TIME]`` is the opening instant if already known (NaN before) and
        ``row[ENERGY_LOST]`` the first sample's energy; both are final once the last
        sample is in, the event-based metrics after :func:`finish_metrics`.
    scanned : ndarray of int, shape (1,)
        How many event records have been scanned for the opening.
    closing_from : float
        Start of the closing window of ``final_psi_amplitude``, s.
    """

    row: np.ndarray
    scanned: np.ndarray
    closing_from: float


@numba.njit(cache=True)
def new_reduction(sample_times: np.ndarray, final_window: float, arm_mode: int) -> Reduction:
    """A fresh :class:`Reduction` for a run sampled at ``sample_times``."""
    row = np.full(N_METRICS, np.nan)
    row[PEAK_PSI_DURING_OPENING] = 0.0
    row[FINAL_PSI_AMPLITUDE] = 0.0
    row[MIN_WALL_CLEARANCE] = np.inf  # NaN at the end in free space
    if arm_mode == FIXED:
        # fixed arms are open from the start
        row[OPENING_TIME] = 0.0
    return Reduction(row, np.zeros(1, dtype=np.int64), sample_times[-1] - final_window)


@numba.njit(cache=True)
def no_reduction() -> Reduction:
    """The :class:`Reduction` of a run that only stores its samples."""
    return Reduction(np.empty(0), np.zeros(1, dtype=np.int64), 0.0)


@numba.njit(cache=True)
def scan_openings(reduction: Reduction, log: EventLog, count: int) -> None:
    """Note each arm's first shoulder hit among the records not yet scanned."""
    row = reduction.row
    end = min(count, log.time.shape[0])
    for i in range(reduction.scanned[0], end):
        if log.kind[i] == STOP_HIT and log.stop[i] == SHOULDER:
            for arm, column in ((0, OPENING_TIME_ARM1), (1, OPENING_TIME_ARM2)):
                if (log.arm[i] == arm or log.arm[i] == BOTH_ARMS) and np.isnan(row[column]):
                    row[column] = log.time[i]
    reduction.scanned[0] = end
    if np.isnan(row[OPENING_TIME]) and not np.isnan(row[OPENING_TIME_ARM1]) \
            and not np.isnan(row[OPENING_TIME_ARM2]):
        row[OPENING_TIME] = max(row[OPENING_TIME_ARM1], row[OPENING_TIME_ARM2])


@numba.njit(cache=True)
def reduce_sample(reduction: Reduction, index: int, sample_times: np.ndarray, y: np.ndarray, log: EventLog,
                  count: int, system: System) -> None:
    """Fold output sample ``index`` (state ``y``) into the row.

    A sample that falls exactly on the opening instant counts as before it.
    """
    scan_openings(reduction, log, count)
    row = reduction.row
    theta, psi = abs(y[0]), abs(y[1])
    if sample_times[index] >= row[OPENING_TIME]:
        if np.isnan(row[PEAK_THETA_AFTER_OPENING]) or theta > row[PEAK_THETA_AFTER_OPENING]:
            row[PEAK_THETA_AFTER_OPENING] = theta
        if np.isnan(row[PEAK_PSI_AFTER_OPENING]) or psi > row[PEAK_PSI_AFTER_OPENING]:
            row[PEAK_PSI_AFTER_OPENING] = psi
    elif psi > row[PEAK_PSI_DURING_OPENING]:
        row[PEAK_PSI_DURING_OPENING] = psi
    if sample_times[index] >= reduction.closing_from and psi > row[FINAL_PSI_AMPLITUDE]:
        row[FINAL_PSI_AMPLITUDE] = psi
    if system.wall.enabled:
        row[MIN_WALL_CLEARANCE] = min(row[MIN_WALL_CLEARANCE],
                                      smallest_gap(y[:4], system.p, right_wall(system), left_wall(system)))
    if index == 0:
        row[ENERGY_LOST] = total_energy(system.model, y[:4], y[4:], system.p)
    if index == sample_times.shape[0] - 1:
        row[ENERGY_LOST] = row[ENERGY_LOST] - total_energy(system.model, y[:4], y[4:], system.p)


@numba.njit(cache=True)
def finish_metrics(reduction: Reduction, log: EventLog, count: int, impact_times: np.ndarray,
                   jumps: np.ndarray, system: System) -> None:
    """Complete the row with the event-based metrics once the run is over.

    Also fills ``impact_times`` and ``jumps`` (``psi_dot`` after minus before) with the
    first stop hits, as many as they hold.
    """
    _finish_wall_metrics(reduction.row, log, count, system)
    row = reduction.row
    row[PSI_DOT_BEFORE_IMPACT] = np.nan
    row[PSI_DOT_AFTER_IMPACT] = np.nan
    largest = 0.0
    hits = 0
    for i in range(count):
        if log.kind[i] != STOP_HIT:
            continue
        change = log.after[i, 5] - log.before[i, 5]
        largest = max(largest, abs(change))
        if log.stop[i] == SHOULDER and np.isnan(row[PSI_DOT_BEFORE_IMPACT]):
            row[PSI_DOT_BEFORE_IMPACT] = log.before[i, 5]
            row[PSI_DOT_AFTER_IMPACT] = log.after[i, 5]
        if hits < impact_times.shape[0]:
            impact_times[hits] = log.time[i]
            jumps[hits] = change
        hits += 1
    row[LARGEST_PSI_DOT_JUMP] = largest
    row[IMPACTS] = hits


@numba.njit(cache=True)
def _finish_wall_metrics(row: np.ndarray, log: EventLog, count: int, system: System) -> None:
    """The wall's metrics from its events (the clearance's samples are folded already)."""
    row[FIRST_WALL_CONTACT] = np.nan
    row[PEAK_WALL_IMPACT_SPEED] = 0.0
    row[PEAK_WALL_FORCE] = 0.0
    contacts = 0
    for i in range(count):
        if log.point[i] < 0:
            continue
        row[MIN_WALL_CLEARANCE] = min(row[MIN_WALL_CLEARANCE], smallest_gap(log.before[i, :4], system.p,
                                                                            right_wall(system), left_wall(system)))
        if log.kind[i] != WALL_HIT:
            continue
        if contacts == 0:
            row[FIRST_WALL_CONTACT] = log.time[i]
        row[PEAK_WALL_IMPACT_SPEED] = max(row[PEAK_WALL_IMPACT_SPEED], log.normal_speed[i])
        row[PEAK_WALL_FORCE] = max(row[PEAK_WALL_FORCE], log.peak_force[i])
        contacts += 1
    row[WALL_CONTACTS] = contacts
    if not system.wall.enabled:
        row[MIN_WALL_CLEARANCE] = np.nan
