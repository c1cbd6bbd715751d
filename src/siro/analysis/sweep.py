"""Many simulations: a grid of robot changes and initial conditions, run in parallel.

A sweep is a product of axes. An axis is either an initial condition (``theta0`` or
``psi0``, in rad) or a robot key as in the robot file (``"cable.length"`` in m,
``"arms.release_angle"`` in deg, ``"contact.restitution"``...), in that file's units.
Each point runs :func:`siro.simulation.simulate` and a task on its result, by
default :func:`siro.analysis.metrics.swing_metrics`; the results become an
:class:`xarray.Dataset` with the axes as coordinates. A point that fails (invalid
robot, integration error) is recorded with its reason and the sweep goes on.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from siro.analysis.metrics import METRIC_UNITS, swing_metrics
from siro.description import Robot
from siro.simulation import SimulationError, SolverSettings, simulate

INITIAL_CONDITIONS = {"theta0": "rad", "psi0": "rad"}

Progress = Callable[[int, int], None]
"""``progress(done, total)``, called after each finished item."""


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a sweep.

    Attributes
    ----------
    changes : tuple of (key, value)
        Robot keys to change, in the robot file's units.
    theta0, psi0 : float
        Initial cable angle and body tilt, rad.
    arms, model : str
        As in :func:`siro.simulation.simulate`.
    duration, sample_rate : float
        s and Hz.
    solver : SolverSettings
    """

    changes: tuple[tuple[str, float], ...] = ()
    theta0: float = 0.0
    psi0: float = 0.0
    arms: str = "independent"
    model: str = "rigid-body"
    duration: float = 20.0
    sample_rate: float = 200.0
    solver: SolverSettings = field(default_factory=SolverSettings)

    def with_point(self, names: Sequence[str], values: Sequence[float]) -> RunSpec:
        """This spec at one grid point (initial conditions set, robot keys appended)."""
        spec = self
        for name, value in zip(names, values):
            if name in INITIAL_CONDITIONS:
                spec = replace(spec, **{name: float(value)})
            else:
                spec = replace(spec, changes=spec.changes + ((name, float(value)),))
        return spec

    def robot(self, base: Robot) -> Robot:
        return base.replace(**dict(self.changes)) if self.changes else base

    def simulate(self, base: Robot):
        return simulate(self.robot(base), theta0=self.theta0, psi0=self.psi0, arms=self.arms, model=self.model,
                        duration=self.duration, sample_rate=self.sample_rate, solver=self.solver)


def metrics_task(base: Robot, spec: RunSpec) -> dict[str, float]:
    """The default task: the swing metrics of one run."""
    return swing_metrics(spec.simulate(base)).as_dict()


def _guarded(task: Callable[[Robot, RunSpec], dict[str, float]], base: Robot, spec: RunSpec) -> dict[str, Any]:
    """Run a task; an invalid point or a failed integration becomes a recorded reason."""
    try:
        return task(base, spec)
    except (ValueError, SimulationError) as error:
        return {"error": f"{type(error).__name__}: {error}"}


def map_parallel(function: Callable[[Any], Any], items: Sequence[Any], *, workers: int = 1,
                 progress: Progress | None = None) -> list[Any]:
    """``[function(item) for item in items]``, in ``workers`` processes, in order.

    The result does not depend on the number of workers: every item is computed the
    same way, only where it runs changes.
    """
    total = len(items)
    if workers <= 1 or total <= 1:
        results = []
        for done, item in enumerate(items, start=1):
            results.append(function(item))
            if progress is not None:
                progress(done, total)
        return results
    results: list[Any] = [None] * total
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(function, item): index for index, item in enumerate(items)}
        for done, future in enumerate(as_completed(futures), start=1):
            results[futures[future]] = future.result()
            if progress is not None:
                progress(done, total)
    return results


def default_workers() -> int:
    """All the cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def sweep(
    base: Robot,
    axes: Mapping[str, Iterable[float]],
    *,
    spec: RunSpec = RunSpec(),
    task: Callable[[Robot, RunSpec], dict[str, float]] = metrics_task,
    units: Mapping[str, str] = METRIC_UNITS,
    workers: int = 1,
    progress: Progress | None = None,
):
    """Run ``task`` at every point of the product of ``axes``.

    Parameters
    ----------
    base : Robot
        The robot every point starts from.
    axes : mapping of name to values
        ``theta0``/``psi0`` in rad, or robot keys in the robot file's units.
    spec : RunSpec
        Everything that is the same at every point.
    task : callable
        ``task(base, spec) -> dict`` of scalar results; module-level, so it can be
        sent to worker processes.
    units : mapping
        Units of the task's results, for the dataset's attributes.
    workers : int
        Processes; 1 runs in this process.
    progress : callable, optional
        ``progress(done, total)``.

    Returns
    -------
    xarray.Dataset
        One variable per result, dimensions the axes, plus ``error`` (empty string
        where the point succeeded).
    """
    import xarray as xr

    names = list(axes)
    values = [np.asarray(list(axes[name]), dtype=float) for name in names]
    points = list(itertools.product(*values))
    specs = [spec.with_point(names, point) for point in points]
    results = map_parallel(functools.partial(_guarded, task, base), specs, workers=workers, progress=progress)
    keys = sorted({key for result in results for key in result if key != "error"})
    shape = tuple(v.size for v in values)
    data = {}
    for key in keys:
        flat = np.array([result.get(key, math.nan) for result in results], dtype=float)
        data[key] = (names, flat.reshape(shape), {"units": units.get(key, "")})
    errors = np.array([result.get("error", "") for result in results], dtype=object).reshape(shape)
    data["error"] = (names, errors.astype(str))
    coords = {
        name: (name, value, {"units": INITIAL_CONDITIONS.get(name, "robot file units")})
        for name, value in zip(names, values)
    }
    dataset = xr.Dataset(data, coords=coords)
    dataset.attrs.update({"robot_toml": base.to_toml(), "arms": spec.arms, "model": spec.model,
                          "duration_s": spec.duration, "rtol": spec.solver.rtol})
    return dataset
