"""The batch engine: many runs of the hybrid system in one compiled call, metrics only.

Each run goes through the same compiled loop as :func:`siro.simulation.simulate`
(:func:`siro.simulation.engine.loop.integrate_reduced`, the reducing twin of
:func:`~siro.simulation.engine.loop.integrate`), so its motion is the same to the
last bit; instead of a table of samples it returns the swing metrics of the run,
computed on the fly from the same samples and events that
:func:`siro.analysis.metrics.swing_metrics` reads from a result. The metric columns
are those declared in :mod:`siro.simulation.metric_layout` (:data:`METRIC_NAMES`).
The trajectories can be kept too (``keep_samples``), for a sweep that stores them.

Units: rad, rad/s, s and J.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.description import Robot
from siro.simulation import hybrid
from siro.simulation.diagnosis import stop_message
from siro.simulation.engine import loop
from siro.simulation.engine.records import (
    CURRENT,
    INTERRUPTED,
    OK,
    REQUEST,
    TARGET,
    TIME_BUDGET,
    ContactLaw,
    EngineSettings,
    System,
    WallLaw,
    new_system,
)
from siro.simulation.engine.reduction import finish_metrics
from siro.simulation.metric_layout import FINAL_WINDOW, METRIC_NAMES, N_METRICS
from siro.simulation.simulate import WALL_TIME, EngineInputs, prepare_run

__all__ = ["METRIC_NAMES", "STATISTICS_NAMES", "BatchCase", "BatchResult", "batch_case", "run_batch"]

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
    inputs : EngineInputs
        :func:`siro.simulation.simulate.engine_inputs` of the run.
    """

    y0: np.ndarray
    times: np.ndarray
    duration: float
    inputs: EngineInputs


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
        ``model``, ``sample_rate``, ``solver``), with the same meaning and defaults;
        the wall-time budget is :func:`run_batch`'s.

    Raises
    ------
    ValueError
        On an invalid argument, with the message ``simulate`` gives.
    """
    for name in ("wall_time", "controller"):
        if name in arguments:
            whose = "run_batch's" if name == "wall_time" else "simulate's: the batch engine runs passive robots"
            raise TypeError(f"batch_case() got an unexpected keyword argument {name!r} (it is {whose})")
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


class _Cases(NamedTuple):
    """Every case of a batch, field by field (the compiled loop reads case ``i`` as row ``i``).

    ``contact``, ``wall`` and ``settings`` are a :class:`ContactLaw`, a
    :class:`WallLaw` and an :class:`EngineSettings` whose fields are arrays with a
    row per case; the sample
    times of case ``i`` are ``times[offsets[i]:offsets[i + 1]]``.
    """

    y0: np.ndarray
    t_end: np.ndarray
    times: np.ndarray
    offsets: np.ndarray
    model: np.ndarray
    arm_mode: np.ndarray
    p: np.ndarray
    stops: np.ndarray
    contact: ContactLaw
    wall: WallLaw
    settings: EngineSettings


class _Outputs(NamedTuple):
    """The output arrays of :func:`_run_cases`, a row per case (see :class:`BatchResult`)."""

    metrics: np.ndarray
    impact_times: np.ndarray
    jumps: np.ndarray
    statistics: np.ndarray
    statuses: np.ndarray
    last_times: np.ndarray
    trajectories: np.ndarray


def _stack(records: Sequence[tuple], kind: type) -> Any:
    """One record of ``kind`` whose fields are those of ``records`` stacked into arrays."""
    return kind(*(np.array(values) for values in zip(*records)))


@numba.njit(cache=True)
def _case(cases: _Cases, i: int) -> tuple[System, EngineSettings]:
    """The system and settings of case ``i``."""
    c, s = cases.contact, cases.settings
    contact = ContactLaw(c.compliant[i], c.restitution[i], c.stiffness[i], c.exponent[i], c.damping[i],
                         c.lock_velocity[i])
    w = cases.wall
    wall = WallLaw(w.enabled[i], w.right[i], w.left[i], w.friction[i], w.restitution[i], w.stiffness[i],
                   w.exponent[i], w.damping[i], w.rest_speed[i], w.slip_speed[i])
    system = new_system(cases.model[i], cases.arm_mode[i], cases.p[i], cases.stops[i], contact, wall)
    settings = EngineSettings(s.rtol[i], s.atol[i], s.first_step[i], s.max_step[i], s.max_steps[i],
                              s.event_capacity[i])
    return system, settings


@numba.njit(cache=True, nogil=True)
def _run_cases(cases: _Cases, final_window: float, out: _Outputs, control: np.ndarray) -> None:
    """The compiled loop over cases; fills the output arrays in place, row by row.

    ``control`` is the loop's control array (:mod:`siro.simulation.engine.records`):
    the case running is written into ``control[CURRENT]``; a time budget stops the
    case it names in ``control[TARGET]`` and the batch goes on; an interruption stops
    the batch.
    """
    keep = out.trajectories.shape[0] > 0
    case = np.int64(0)  # not Literal[int](0): see loop.run's count
    while case < cases.y0.shape[0]:
        control[CURRENT] = case
        if control[REQUEST] == TIME_BUDGET and control[TARGET] != case:
            control[REQUEST] = OK  # the budget of the case before, already spent
        sample_times = cases.times[cases.offsets[case]:cases.offsets[case + 1]]
        samples = out.trajectories[case] if keep else np.empty((0, 8))
        system, settings = _case(cases, case)
        reduction, written, log, n_events, status, stats = loop.integrate_reduced(
            cases.y0[case], sample_times, cases.t_end[case], system, settings, final_window, samples, control)
        if status == TIME_BUDGET and control[TARGET] != case:
            # the waiting thread saw the case before at the moment this one began:
            # not this case's budget, so run it again (the same motion to the bit)
            control[REQUEST] = OK
            continue
        if status == INTERRUPTED:
            return
        out.statistics[case] = stats
        out.statuses[case] = status
        out.last_times[case] = sample_times[written - 1] if written > 0 else 0.0
        if keep:
            samples[written:] = np.nan
        if status == OK:
            finish_metrics(reduction, log, n_events, out.impact_times[case], out.jumps[case], system)
            out.metrics[case] = reduction.row
        case += 1


def run_batch(cases: Sequence[BatchCase], *, final_window: float = FINAL_WINDOW, impacts: int = 4,
              keep_samples: bool = False, wall_time: float | None = WALL_TIME) -> BatchResult:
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
    wall_time : float or None
        Wall-clock seconds each case may take (as in ``simulate``); a case past it
        fails with its reason and the batch goes on. ``None``: no limit.

    Returns
    -------
    BatchResult
        A run that the integrator cannot finish gets NaN metrics and its reason, as
        :class:`siro.simulation.SimulationError` would state it.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C, within a step of the case running.
    """
    n = len(cases)
    if impacts < 0:
        raise ValueError(f"impacts = {impacts!r}: must be a non-negative integer")
    offsets = np.zeros(n + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([case.times.shape[0] for case in cases])
    if keep_samples and any(not np.array_equal(case.times, cases[0].times) for case in cases):
        raise ValueError("keep_samples: all cases must have the same sample times")
    samples = cases[0].times.shape[0] if keep_samples and n else 0
    out = _Outputs(
        metrics=np.full((n, N_METRICS), np.nan), impact_times=np.full((n, impacts), np.nan),
        jumps=np.full((n, impacts), np.nan), statistics=np.zeros((n, 3), dtype=np.int64),
        statuses=np.zeros(n, dtype=np.int64), last_times=np.zeros(n),
        trajectories=np.empty((n if keep_samples else 0, samples, 8)))
    if n:
        systems = [case.inputs.system for case in cases]
        table = _Cases(
            y0=np.array([case.y0 for case in cases], dtype=np.float64),
            t_end=np.array([case.duration for case in cases]),
            times=np.concatenate([case.times for case in cases]), offsets=offsets,
            model=np.array([system.model for system in systems], dtype=np.int64),
            arm_mode=np.array([system.arm_mode for system in systems], dtype=np.int64),
            p=np.array([system.p for system in systems]), stops=np.array([system.stops for system in systems]),
            contact=_stack([system.contact for system in systems], ContactLaw),
            wall=_stack([system.wall for system in systems], WallLaw),
            settings=_stack([case.inputs.settings for case in cases], EngineSettings))
        hybrid.watched(_run_cases, (table, float(final_window), out), wall_time)
    errors = tuple(
        "" if status == OK else
        "SimulationError: " + stop_message(int(status), float(last), case.inputs.system, case.y0, wall_time)
        for status, last, case in zip(out.statuses, out.last_times, cases))
    return BatchResult(metrics=out.metrics, impact_times=out.impact_times, psi_dot_jumps=out.jumps,
                       statistics=out.statistics, errors=errors,
                       trajectories=out.trajectories if keep_samples else None)
