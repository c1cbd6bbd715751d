"""The batch engine: many runs of the hybrid system in one compiled call, metrics only.

Each run goes through the same compiled loop as :func:`siro.simulation.simulate`
(:func:`siro.simulation.hybrid.integrate_reduced`, the reducing twin of
:func:`~siro.simulation.hybrid.integrate`), so its motion is the same to the last bit;
instead of a table of samples it returns the swing metrics of the run, computed on
the fly from the same samples and events that
:func:`siro.analysis.metrics.swing_metrics` reads from a result. The trajectories can
be kept too (``keep_samples``), for a sweep that stores them.

Units: rad, rad/s, s and J.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
import numba
import numpy as np

from siro.description import Robot
from siro.model.equations import FIXED
from siro.simulation import hybrid
from siro.simulation.simulate import prepare_run

#: The per-run metrics in the order of the columns of :attr:`BatchResult.metrics`; the
#: names and meanings of :class:`siro.analysis.metrics.SwingMetrics`.
METRIC_NAMES: tuple[str, ...] = (
    "opening_time_arm1", "opening_time_arm2", "opening_time", "peak_theta_after_opening",
    "peak_psi_after_opening", "peak_psi_during_opening", "psi_dot_before_impact", "psi_dot_after_impact",
    "largest_psi_dot_jump", "energy_lost", "final_psi_amplitude", "impacts",
)
(OPENING_ARM1, OPENING_ARM2, OPENING, PEAK_THETA_AFTER, PEAK_PSI_AFTER, PEAK_PSI_BEFORE, PSI_DOT_BEFORE,
 PSI_DOT_AFTER, LARGEST_JUMP, ENERGY_LOST, FINAL_PSI, IMPACTS) = range(len(METRIC_NAMES))

#: Statistics per run, the columns of :attr:`BatchResult.statistics`.
STATISTICS_NAMES: tuple[str, ...] = ("accepted_steps", "rejected_steps", "rhs_evaluations")


@dataclass(frozen=True)
class BatchCase:
    """One run for :func:`run_batch`: what :func:`siro.simulation.simulate` would integrate.

    Build it with :func:`batch_case`.

    Attributes
    ----------
    y0 : ndarray, shape (8,)
        Initial state, rad and rad/s.
    times : ndarray, shape (n,)
        Sample times, s; the metrics are taken on these samples.
    duration : float
        s.
    inputs : dict
        :func:`siro.simulation.simulate.engine_inputs` of the run.
    """

    y0: np.ndarray
    times: np.ndarray
    duration: float
    inputs: dict[str, Any]


def batch_case(robot: Robot, *, duration: float = 10.0, **arguments: Any) -> BatchCase:
    """A validated :class:`BatchCase`.

    Parameters
    ----------
    robot : Robot
    duration : float
        Simulated time, s.
    **arguments
        The other keyword arguments of :func:`siro.simulation.simulate` (``theta0``,
        ``psi0``, ``theta_rate0``, ``psi_rate0``, ``alpha0``, ``state0``, ``arms``,
        ``model``, ``sample_rate``, ``solver``), with the same meaning and defaults.

    Raises
    ------
    ValueError
        On an invalid argument, with the message ``simulate`` gives.
    """
    y0, times, inputs = prepare_run(robot, duration=duration, **arguments)
    return BatchCase(y0=y0, times=times, duration=float(duration), inputs=inputs)


@dataclass(frozen=True)
class BatchResult:
    """What :func:`run_batch` computed, one row per case.

    Attributes
    ----------
    metrics : ndarray, shape (n, len(METRIC_NAMES))
        The swing metrics (see :data:`METRIC_NAMES`); NaN where the run failed.
    impact_times : ndarray, shape (n, impacts)
        Times of the first ``impacts`` stop hits, s (NaN past the last).
    psi_dot_jumps : ndarray, shape (n, impacts)
        ``psi_dot`` after minus before each of those hits, rad/s (NaN past the last).
    statistics : ndarray of int, shape (n, 3)
        Accepted and rejected steps and right-hand-side evaluations
        (:data:`STATISTICS_NAMES`).
    errors : tuple of str
        Why each run failed, ``""`` where it succeeded.
    trajectories : ndarray, shape (n, samples, 8), or None
        The sampled states, when asked for (NaN past a failure).
    """

    metrics: np.ndarray
    impact_times: np.ndarray
    psi_dot_jumps: np.ndarray
    statistics: np.ndarray
    errors: tuple[str, ...]
    trajectories: np.ndarray | None


@numba.njit(cache=True)
def _metric_row(reduction, records, n_events, arm_mode, row, impact_times, jumps):
    """Fill ``row``, ``impact_times`` and ``jumps`` from a run's reduction and events."""
    times, kinds, stops, befores, afters = records[0], records[1], records[3], records[4], records[5]
    row[OPENING_ARM1] = reduction[hybrid.R_OPENING_ARM1]
    row[OPENING_ARM2] = reduction[hybrid.R_OPENING_ARM2]
    if arm_mode == FIXED:
        row[OPENING] = 0.0
    elif np.isnan(row[OPENING_ARM1]) or np.isnan(row[OPENING_ARM2]):
        row[OPENING] = np.nan
    else:
        row[OPENING] = max(row[OPENING_ARM1], row[OPENING_ARM2])
    row[PEAK_THETA_AFTER] = reduction[hybrid.R_PEAK_THETA_AFTER]
    row[PEAK_PSI_AFTER] = reduction[hybrid.R_PEAK_PSI_AFTER]
    row[PEAK_PSI_BEFORE] = reduction[hybrid.R_PEAK_PSI_BEFORE]
    row[PSI_DOT_BEFORE] = np.nan
    row[PSI_DOT_AFTER] = np.nan
    largest = 0.0
    hits = 0
    for i in range(n_events):
        if kinds[i] != hybrid.STOP_HIT:
            continue
        change = afters[i, 5] - befores[i, 5]
        largest = max(largest, abs(change))
        if stops[i] == hybrid.SHOULDER and np.isnan(row[PSI_DOT_BEFORE]):
            row[PSI_DOT_BEFORE] = befores[i, 5]
            row[PSI_DOT_AFTER] = afters[i, 5]
        if hits < impact_times.shape[0]:
            impact_times[hits] = times[i]
            jumps[hits] = change
        hits += 1
    row[LARGEST_JUMP] = largest
    row[ENERGY_LOST] = reduction[hybrid.R_ENERGY_FIRST] - reduction[hybrid.R_ENERGY_LAST]
    row[FINAL_PSI] = reduction[hybrid.R_FINAL_PSI]
    row[IMPACTS] = hits


@numba.njit(cache=True)
def _run_cases(y0s, t_ends, times, offsets, models, arm_modes, ps, stops, contacts, solvers, capacities,
               final_window, metrics, impact_times, jumps, statistics, statuses, last_times, trajectories):
    """The compiled loop over cases; fills the output arrays in place, row by row."""
    keep = trajectories.shape[0] > 0
    for case in range(y0s.shape[0]):
        sample_times = times[offsets[case]:offsets[case + 1]]
        samples = trajectories[case] if keep else np.empty((0, 8))
        reduction, written, records, n_events, status, stats = hybrid.integrate_reduced(
            y0s[case], sample_times, t_ends[case], models[case], arm_modes[case], ps[case], stops[case],
            contacts[case], solvers[case], capacities[case], final_window, samples)
        statistics[case] = stats
        statuses[case] = status
        last_times[case] = sample_times[written - 1] if written > 0 else 0.0
        if keep:
            samples[written:] = np.nan
        if status == hybrid.OK:
            _metric_row(reduction, records, n_events, arm_modes[case], metrics[case], impact_times[case],
                        jumps[case])


def run_batch(cases: Sequence[BatchCase], *, final_window: float = 2.0, impacts: int = 4,
              keep_samples: bool = False) -> BatchResult:
    """Integrate every case in one compiled call and return the metrics of each.

    Parameters
    ----------
    cases : sequence of BatchCase
    final_window : float
        Closing window of ``final_psi_amplitude``, s (as in ``swing_metrics``).
    impacts : int
        How many stop hits to report one by one (times and psi_dot jumps).
    keep_samples : bool
        Also return the sampled states; all cases must then have the same sample
        times.

    Returns
    -------
    BatchResult
        A run that the integrator cannot finish gets NaN metrics and its reason, as
        :class:`siro.simulation.SimulationError` would state it.
    """
    n = len(cases)
    if impacts < 0:
        raise ValueError(f"impacts = {impacts!r}: must be a non-negative integer")
    offsets = np.zeros(n + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([case.times.shape[0] for case in cases])
    if keep_samples and any(not np.array_equal(case.times, cases[0].times) for case in cases):
        raise ValueError("keep_samples: all cases must have the same sample times")
    samples = cases[0].times.shape[0] if keep_samples and n else 0
    metrics = np.full((n, len(METRIC_NAMES)), np.nan)
    impact_times = np.full((n, impacts), np.nan)
    jumps = np.full((n, impacts), np.nan)
    statistics = np.zeros((n, 3), dtype=np.int64)
    statuses = np.zeros(n, dtype=np.int64)
    last_times = np.zeros(n)
    trajectories = np.empty((n if keep_samples else 0, samples, 8))
    if n:
        inputs = [case.inputs for case in cases]
        _run_cases(
            np.array([case.y0 for case in cases], dtype=np.float64),
            np.array([case.duration for case in cases]),
            np.concatenate([case.times for case in cases]), offsets,
            np.array([i["model"] for i in inputs], dtype=np.int64),
            np.array([i["arm_mode"] for i in inputs], dtype=np.int64),
            np.array([i["p"] for i in inputs]), np.array([i["stops"] for i in inputs]),
            np.array([i["contact"] for i in inputs]), np.array([i["solver"] for i in inputs]),
            np.array([i["event_capacity"] for i in inputs], dtype=np.int64),
            float(final_window), metrics, impact_times, jumps, statistics, statuses, last_times, trajectories)
    errors = tuple(
        "" if status == hybrid.OK else
        f"SimulationError: integration stopped at t = {last:.6g} s: {hybrid.STATUS_MESSAGES[int(status)]}"
        for status, last in zip(statuses, last_times))
    return BatchResult(metrics=metrics, impact_times=impact_times, psi_dot_jumps=jumps, statistics=statistics,
                       errors=errors, trajectories=trajectories if keep_samples else None)
