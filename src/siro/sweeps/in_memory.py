"""A sweep in memory: the swing metrics over a product of axes, as an :class:`xarray.Dataset`.

:func:`sweep` is the Python call for a grid that fits in memory and needs no file (the
paper study's sweeps). It cuts the points into chunks and runs each through
:func:`siro.sweeps.grid.run_chunk`, the compiled batch engine, on local worker
processes: the one sweep engine that ``siro sweep`` (:mod:`siro.sweeps.runner`) also
runs, so both give the same numbers for the same point, and these equal
``swing_metrics(simulate(...))`` of that point to the last bit (the batch engine's
parity, tested). Angles are in rad here, as in :func:`siro.simulation.simulate`; a
SPEC file speaks degrees.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from siro.analysis.metrics import METRIC_UNITS
from siro.description import Robot
from siro.simulation.batch import METRIC_NAMES
from siro.sweeps.backends import LocalProcesses, Progress
from siro.sweeps.grid import (
    INITIAL_CONDITIONS,
    RunOutputs,
    RunSpec,
    default_chunk_size,
    in_chunks,
    run_chunk,
)

if TYPE_CHECKING:
    import xarray

__all__ = ["sweep"]


def sweep(
    base: Robot,
    axes: Mapping[str, Iterable[float]],
    *,
    spec: RunSpec = RunSpec(),
    workers: int = 1,
    progress: Progress | None = None,
) -> xarray.Dataset:
    """The swing metrics at every point of the product of ``axes``.

    Parameters
    ----------
    base : Robot
        The robot every point starts from.
    axes : mapping of name to values
        Initial conditions (``theta0``, ``psi0``, ``alpha0`` in rad, ``theta_rate0``,
        ``psi_rate0`` in rad/s) or robot keys in the robot file's units.
    spec : RunSpec
        Everything that is the same at every point.
    workers : int
        Processes; 1 runs in this process. The numbers do not depend on it.
    progress : callable, optional
        ``progress(done, total)`` in points, after each chunk.

    Returns
    -------
    xarray.Dataset
        One variable per swing metric (:class:`siro.analysis.metrics.SwingMetrics`,
        with its units), dimensions the axes in the given order, NaN where a point
        failed; ``error`` is ``""`` or why the point failed (an invalid robot or
        initial state, or the integrator's reason). Attributes: the robot and the
        silo as TOML (``silo_toml`` empty in free space), ``arms``, ``model``,
        ``duration_s`` and ``rtol``.
    """
    import xarray as xr

    names = list(axes)
    values = [np.asarray(list(axes[name]), dtype=float) for name in names]
    specs = [spec.with_point(names, point) for point in itertools.product(*values)]
    total = len(specs)
    chunks = [(indices, [specs[i] for i in indices])
              for indices in in_chunks(np.arange(total), default_chunk_size(total, workers))]
    metrics = np.full((total, len(METRIC_NAMES)), np.nan)
    errors = np.full(total, "", dtype=object)
    done = 0
    task = functools.partial(run_chunk, base, RunOutputs())
    for _, chunk in LocalProcesses(max(1, workers)).imap_unordered(task, chunks):
        metrics[chunk.indices], errors[chunk.indices] = chunk.metrics, chunk.errors
        done += chunk.indices.size
        if progress is not None:
            progress(done, total)

    shape = tuple(v.size for v in values)
    data = {name: (names, metrics[:, METRIC_NAMES.index(name)].reshape(shape), {"units": METRIC_UNITS[name]})
            for name in sorted(METRIC_NAMES)}
    data["error"] = (names, errors.reshape(shape).astype(str))
    coords = {name: (name, value, {"units": INITIAL_CONDITIONS.get(name, "robot file units")})
              for name, value in zip(names, values)}
    dataset = xr.Dataset(data, coords=coords)
    dataset.attrs.update({"robot_toml": base.to_toml(), "silo_toml": spec.silo_toml, "arms": spec.arms,
                          "model": spec.model, "duration_s": spec.duration, "rtol": spec.solver.rtol})
    return dataset
