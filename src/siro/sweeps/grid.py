"""The points of a sweep and the unit of work that runs them on the batch engine.

A sweep is a product of axes. An axis is either an initial condition (``theta0``,
``psi0``, ``alpha0`` in rad, ``theta_rate0``, ``psi_rate0`` in rad/s) or a robot key as
in the robot file (``"cable.length"`` in m, ``"arms.release_angle"`` in deg,
``"contact.restitution"``...), in that file's units. :class:`RunSpec` is one point; it
names the silo whose wall the robot meets (or free space), as
:func:`siro.simulation.simulate` takes it.

:func:`run_chunk` runs a chunk of points through the compiled batch engine
(:mod:`siro.simulation.batch`), metrics only, recording a point that fails (invalid
robot, integration error) with its reason and going on. It is the one unit of work of
both sweeps: :func:`siro.sweeps.in_memory.sweep` (axes in, an :class:`xarray.Dataset`
out: the paper study's sweeps) and :func:`siro.sweeps.runner.run_sweep` (a SPEC in, a
resumable file out: ``siro sweep``). Where the chunks run is
:mod:`siro.sweeps.backends`'s business.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from siro.analysis import lyapunov, swing_lyapunov
from siro.description import Robot
from siro.description.silo import Silo, default_silo
from siro.simulation import SimulationError, SimulationResult, SolverSettings, simulate
from siro.simulation.batch import BatchCase, BatchResult, batch_case, run_batch
from siro.simulation.simulate import sample_times

#: Initial conditions a sweep can vary, and their units.
INITIAL_CONDITIONS = {"theta0": "rad", "psi0": "rad", "theta_rate0": "rad/s", "psi_rate0": "rad/s",
                      "alpha0": "rad"}


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a sweep.

    Attributes
    ----------
    changes : tuple of (key, value)
        Robot keys to change, in the robot file's units (a string for
        ``contact.model``).
    theta0, psi0 : float
        Initial cable angle and body tilt, rad.
    theta_rate0, psi_rate0 : float
        Their initial rates, rad/s.
    alpha0 : float or None
        Initial opening angle of both arms, rad (None: the release angle).
    arms, model : str
        As in :func:`siro.simulation.simulate`.
    duration, sample_rate : float
        s and Hz.
    solver : SolverSettings
    silo : Silo or None
        The silo whose wall the robot meets; None: the built-in default silo.
    wall : bool
        False: free space, no wall (``silo`` is not used), as in ``simulate``.
    """

    changes: tuple[tuple[str, float | str], ...] = ()
    theta0: float = 0.0
    psi0: float = 0.0
    theta_rate0: float = 0.0
    psi_rate0: float = 0.0
    alpha0: float | None = None
    arms: str = "independent"
    model: str = "rigid-body"
    duration: float = 20.0
    sample_rate: float = 200.0
    solver: SolverSettings = field(default_factory=SolverSettings)
    silo: Silo | None = None
    wall: bool = True

    def with_point(self, names: Sequence[str], values: Sequence[float | str]) -> RunSpec:
        """This spec at one grid point (initial conditions set, robot keys appended)."""
        spec = self
        for name, value in zip(names, values):
            if name in INITIAL_CONDITIONS:
                spec = replace(spec, **{name: float(value)})
            else:
                value = value if isinstance(value, str) else float(value)
                spec = replace(spec, changes=spec.changes + ((name, value),))
        return spec

    @property
    def silo_toml(self) -> str:
        """The silo the robot meets, as TOML (``silo`` or the built-in one); ``""`` in free space."""
        return (self.silo or default_silo()).to_toml() if self.wall else ""

    def robot(self, base: Robot) -> Robot:
        return base.replace(**dict(self.changes)) if self.changes else base

    def _arguments(self) -> dict[str, Any]:
        return {"theta0": self.theta0, "psi0": self.psi0, "theta_rate0": self.theta_rate0,
                "psi_rate0": self.psi_rate0, "alpha0": self.alpha0, "arms": self.arms, "model": self.model,
                "duration": self.duration, "sample_rate": self.sample_rate, "solver": self.solver,
                "silo": self.silo, "wall": self.wall}

    def simulate(self, base: Robot) -> SimulationResult:
        """Run this point with :func:`siro.simulation.simulate` (the batch engine's reference)."""
        return simulate(self.robot(base), **self._arguments())

    def batch_case(self, robot: Robot) -> BatchCase:
        """This point for the batch engine, on ``robot`` (already changed by :meth:`robot`)."""
        return batch_case(robot, **self._arguments())


def default_chunk_size(runs: int, workers: int) -> int:
    """Runs per chunk: about 8 chunks per worker, so that the workers finish together, at most 64 runs.

    More chunks than workers keep every worker busy while the slow chunks finish; the cap
    bounds what a lost worker or an interrupt costs and how long between checkpoints.
    """
    return max(1, min(64, math.ceil(runs / (8 * workers))))


def in_chunks(indices: np.ndarray, size: int) -> list[np.ndarray]:
    """``indices`` cut into consecutive pieces of ``size`` (the last may be shorter)."""
    return [indices[start:start + size] for start in range(0, indices.size, size)]


@dataclass(frozen=True)
class LyapunovSettings:
    """How :func:`run_chunk` estimates each run's largest Lyapunov exponent.

    The method of :func:`siro.analysis.swing_lyapunov.swing_lyapunov`, started from the
    run's own initial state.

    Attributes
    ----------
    duration : float
        Measured time, s.
    interval : float
        Time between renormalisations, s.
    perturbation : float
        Separation after each renormalisation, rad (weighted norm).
    """

    duration: float = 60.0
    interval: float = 0.5
    perturbation: float = 1e-8


@dataclass(frozen=True)
class RunOutputs:
    """What :func:`run_chunk` computes for each run besides the swing metrics.

    Attributes
    ----------
    final_window : float
        Closing window of ``final_psi_amplitude``, s.
    impacts : int
        Stop hits reported one by one (time and psi_dot jump).
    lyapunov : LyapunovSettings or None
        Estimate the largest Lyapunov exponent (costly: two runs restarted at every
        interval), or not.
    trajectories : bool
        Keep the sampled states.
    """

    final_window: float = 2.0
    impacts: int = 4
    lyapunov: LyapunovSettings | None = None
    trajectories: bool = False


@dataclass(frozen=True)
class ChunkResult:
    """The results of :func:`run_chunk` for the runs ``indices``, row by row.

    Attributes
    ----------
    indices : ndarray of int, shape (k,)
        The runs' positions in the sweep.
    metrics : ndarray, shape (k, len(METRIC_NAMES))
        Swing metrics (:data:`siro.simulation.batch.METRIC_NAMES`), NaN where failed.
    impact_times, psi_dot_jumps : ndarray, shape (k, impacts)
        s and rad/s, NaN past the last stop hit.
    rhs_evaluations : ndarray of int, shape (k,)
        Right-hand-side evaluations of each run (0 if it did not start).
    lyapunov : ndarray, shape (k, 2)
        Exponent and spread, 1/s (NaN where not estimated).
    errors : tuple of str
        ``""`` or why the run failed.
    trajectories : ndarray, shape (k, samples, 8), or None
    """

    indices: np.ndarray
    metrics: np.ndarray
    impact_times: np.ndarray
    psi_dot_jumps: np.ndarray
    rhs_evaluations: np.ndarray
    lyapunov: np.ndarray
    errors: tuple[str, ...]
    trajectories: np.ndarray | None


def _lyapunov_of(robot: Robot, spec: RunSpec, case: BatchCase, settings: LyapunovSettings) -> tuple[float, float]:
    """``swing_lyapunov``'s estimate, started from the run's full initial state."""
    estimate = lyapunov.largest_lyapunov(
        swing_lyapunov.swing_advance(robot, arms=spec.arms, solver=spec.solver, silo=spec.silo, wall=spec.wall),
        case.y0,
        perturbation=settings.perturbation, interval=settings.interval,
        n_intervals=max(1, round(settings.duration / settings.interval)),
        norm_weights=swing_lyapunov.swing_norm_weights(robot))
    return estimate.exponent, estimate.spread


def _reason(error: BaseException) -> str:
    return f"{type(error).__name__}: {' '.join(str(error).split())}"


def _stacked(results: list[BatchResult]) -> BatchResult:
    """Batches of the same outputs as one, their rows in order."""
    trajectories = None if results[0].trajectories is None else np.concatenate([r.trajectories for r in results])
    return BatchResult(metrics=np.concatenate([r.metrics for r in results]),
                       impact_times=np.concatenate([r.impact_times for r in results]),
                       psi_dot_jumps=np.concatenate([r.psi_dot_jumps for r in results]),
                       statistics=np.concatenate([r.statistics for r in results]),
                       errors=tuple(error for r in results for error in r.errors), trajectories=trajectories)


def _run_batch_or_each(cases: list[BatchCase], outputs: RunOutputs) -> tuple[BatchResult, dict[int, str]]:
    """The batch of ``cases``; where one run raises in the compiled engine, each case alone.

    The compiled loop records the failures it foresees (step size, events, step limit) in
    the batch's errors; one it does not (a mass matrix that is not positive definite)
    raises out of the whole batch. Each case is then run alone, so that the run that
    raised fails with its reason and the others keep the numbers of their own run, which
    are those of any batch they are in (so none is run a third time). Returns the batch
    of the cases that ran and ``{position: reason}`` for those that raised.
    """

    def run(some: list[BatchCase]) -> BatchResult:
        return run_batch(some, final_window=outputs.final_window, impacts=outputs.impacts,
                         keep_samples=outputs.trajectories)

    try:
        return run(cases), {}
    except Exception as error:  # noqa: BLE001 - what the compiled engine raises for one run
        if len(cases) == 1:
            return run([]), {0: _reason(error)}
    failed: dict[int, str] = {}
    alone: list[BatchResult] = []
    for position, case in enumerate(cases):
        try:
            alone.append(run([case]))
        except Exception as error:  # noqa: BLE001 - the run that raised
            failed[position] = _reason(error)
    return (_stacked(alone) if alone else run([])), failed


def run_chunk(base: Robot, outputs: RunOutputs, chunk: tuple[np.ndarray, Sequence[RunSpec]]) -> ChunkResult:
    """Run a chunk of sweep points through the compiled batch engine.

    Parameters
    ----------
    base : Robot
        The robot every point starts from.
    outputs : RunOutputs
        What to compute besides the swing metrics.
    chunk : (indices, specs)
        The points' positions in the sweep and their :class:`RunSpec`.

    Returns
    -------
    ChunkResult
        A point whose robot or initial state is invalid, or whose integration fails,
        gets NaN and its reason; the others are unaffected. Each point's numbers do not
        depend on the chunk it is in.
    """
    indices, specs = chunk
    k = len(specs)
    robots: dict[tuple, Robot] = {}
    errors = [""] * k
    cases: dict[int, tuple[Robot, BatchCase]] = {}
    for row, spec in enumerate(specs):
        try:
            if spec.changes not in robots:
                robots[spec.changes] = spec.robot(base)
            robot = robots[spec.changes]
            cases[row] = robot, spec.batch_case(robot)
        except Exception as error:  # noqa: BLE001 - a value this run cannot use fails this run only
            errors[row] = _reason(error)
    batch, failed = _run_batch_or_each([cases[row][1] for row in sorted(cases)], outputs)
    for position, row in enumerate(sorted(cases)):
        if position in failed:
            errors[row] = failed[position]
            del cases[row]
    valid = sorted(cases)
    rows = np.array(valid, dtype=np.int64)
    metrics = np.full((k, batch.metrics.shape[1]), np.nan)
    impact_times = np.full((k, outputs.impacts), np.nan)
    psi_dot_jumps = np.full((k, outputs.impacts), np.nan)
    rhs_evaluations = np.zeros(k, dtype=np.int64)
    metrics[rows], impact_times[rows], psi_dot_jumps[rows] = batch.metrics, batch.impact_times, batch.psi_dot_jumps
    rhs_evaluations[rows] = batch.statistics[:, 2]
    lyapunov_estimates = np.full((k, 2), np.nan)
    for position, row in enumerate(valid):
        errors[row] = batch.errors[position]
        if outputs.lyapunov is not None and not errors[row]:
            robot, case = cases[row]
            try:
                lyapunov_estimates[row] = _lyapunov_of(robot, specs[row], case, outputs.lyapunov)
            except (ValueError, SimulationError, FloatingPointError) as error:
                errors[row] = f"lyapunov: {type(error).__name__}: {error}"
    trajectories = None
    if outputs.trajectories:
        samples = sample_times(specs[0].duration, specs[0].sample_rate).shape[0] if k else 0
        trajectories = np.full((k, samples, 8), np.nan)
        if valid:
            trajectories[rows] = batch.trajectories
    return ChunkResult(indices=np.asarray(indices, dtype=np.int64), metrics=metrics, impact_times=impact_times,
                       psi_dot_jumps=psi_dot_jumps, rhs_evaluations=rhs_evaluations, lyapunov=lyapunov_estimates,
                       errors=tuple(errors), trajectories=trajectories)
