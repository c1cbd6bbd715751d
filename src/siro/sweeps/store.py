"""The result of ``siro sweep``: an xarray Dataset in netCDF (``.nc``) or Zarr (``.zarr``).

Layout: one dimension per grid or list axis (its values as the coordinate), then
``sample`` for the random axes (each random axis a coordinate along it); one variable
per selected metric, ``impact_time`` and ``psi_dot_jump`` along a further ``impact``
dimension, ``completed`` (bool) and ``error`` (``""`` or why the run failed). The
attributes carry the SPEC, its digest, the robot, the silo (empty in free space) and the
progress (``runs_done``, ``complete``). Initial conditions are in rad and rad/s, robot
keys in the robot file's units; every variable has ``units``.

Partial results: while a sweep runs, the file is rewritten every few seconds with the
runs finished so far (``complete = 0``), always atomically (a temporary beside the
target, then a rename), so an interrupted or killed sweep leaves a valid partial file
that :func:`SweepStore.read` takes up again. Trajectories, when asked for, go to one
atomic part file per chunk in ``RESULT.parts/`` as the chunks finish; the complete
result streams them, one part at a time, into a ``trajectory`` variable chunked one run
per chunk, so they are never all in memory. Each part carries the SPEC's digest; a part of
another SPEC (or one that cannot be read) is never taken in, and the first checkpoint of
the new result removes it.

Before a resume, :meth:`SweepStore.read` checks every variable of the file against the
SPEC. What may be replaced, and the lock, are :mod:`siro.sweeps.output`'s.
"""

from __future__ import annotations

import importlib.util
import json
import os
import pathlib
import shutil
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from siro._files import atomic_folder, atomic_path
from siro.analysis.metrics import METRIC_UNITS
from siro.simulation.batch import METRIC_NAMES
from siro.simulation.result import STATE_NAMES, UNITS
from siro.simulation.simulate import sample_times
from siro.sweeps.grid import ChunkResult
from siro.sweeps.output import TITLE, check_output, trajectory_shape
from siro.sweeps.spec import SweepSpec

__all__ = ["FORMATS", "ResumeError", "SweepStore", "SweepTable"]

#: Result formats by extension.
FORMATS = (".nc", ".zarr")

class ResumeError(ValueError):
    """A file that ``--resume`` cannot take up (unreadable, from another SPEC, or lacking a variable)."""


@dataclass
class SweepTable:
    """Every run's results so far, flat in run order (C order over the dimensions).

    Attributes
    ----------
    metrics : ndarray, shape (n, len(METRIC_NAMES))
    impact_times, psi_dot_jumps : ndarray, shape (n, impacts)
    rhs_evaluations : ndarray of int, shape (n,)
    lyapunov : ndarray, shape (n, 2)
    errors : ndarray of object, shape (n,)
    completed : ndarray of bool, shape (n,)
    """

    metrics: np.ndarray
    impact_times: np.ndarray
    psi_dot_jumps: np.ndarray
    rhs_evaluations: np.ndarray
    lyapunov: np.ndarray
    errors: np.ndarray
    completed: np.ndarray

    @classmethod
    def empty(cls, spec: SweepSpec) -> SweepTable:
        """No run done yet."""
        n, impacts = spec.n_runs, spec.outputs.impacts
        return cls(metrics=np.full((n, len(METRIC_NAMES)), np.nan), impact_times=np.full((n, impacts), np.nan),
                   psi_dot_jumps=np.full((n, impacts), np.nan), rhs_evaluations=np.zeros(n, dtype=np.int64),
                   lyapunov=np.full((n, 2), np.nan), errors=np.full(n, "", dtype=object),
                   completed=np.zeros(n, dtype=bool))

    def record(self, chunk: ChunkResult) -> None:
        """Store a finished chunk."""
        rows = chunk.indices
        self.metrics[rows] = chunk.metrics
        self.impact_times[rows] = chunk.impact_times
        self.psi_dot_jumps[rows] = chunk.psi_dot_jumps
        self.rhs_evaluations[rows] = chunk.rhs_evaluations
        self.lyapunov[rows] = chunk.lyapunov
        self.errors[rows] = chunk.errors
        self.completed[rows] = True

    @property
    def done(self) -> int:
        return int(self.completed.sum())

    @property
    def failed(self) -> int:
        return int(sum(1 for error in self.errors[self.completed] if error))


def _variables(spec: SweepSpec, table: SweepTable) -> dict[str, tuple]:
    """The data variables of the result, shaped to the sweep's dimensions."""
    dims, shape = spec.dims, spec.shape
    impact_dims = (*dims, "impact")
    variables: dict[str, tuple] = {}
    for column, name in enumerate(METRIC_NAMES):
        if name in spec.metrics:
            variables[name] = (dims, table.metrics[:, column].reshape(shape), {"units": METRIC_UNITS[name]})
    impacts = spec.outputs.impacts
    if "psi_dot_jumps" in spec.metrics:
        variables["impact_time"] = (impact_dims, table.impact_times.reshape(*shape, impacts),
                                    {"units": "s", "description": "time of each stop hit, in order"})
        variables["psi_dot_jump"] = (impact_dims, table.psi_dot_jumps.reshape(*shape, impacts),
                                     {"units": "rad/s", "description": "psi_dot after minus before each stop hit"})
    if "rhs_evaluations" in spec.metrics:
        variables["rhs_evaluations"] = (dims, table.rhs_evaluations.reshape(shape), {"units": "1"})
    if "lyapunov" in spec.metrics:
        variables["lyapunov_exponent"] = (dims, table.lyapunov[:, 0].reshape(shape), {"units": "1/s"})
        variables["lyapunov_spread"] = (dims, table.lyapunov[:, 1].reshape(shape), {"units": "1/s"})
    variables["completed"] = (dims, table.completed.reshape(shape), {"description": "the run has finished"})
    variables["error"] = (dims, table.errors.astype(str).reshape(shape),
                          {"description": "why the run failed; empty where it succeeded"})
    return variables


def _coordinates(spec: SweepSpec) -> dict[str, tuple]:
    coords: dict[str, tuple] = {}
    for axis in spec.grid_axes:
        coords[axis.name] = (axis.name, axis.values, {"units": axis.unit, "axis_kind": axis.kind})
    if spec.random_axes:
        coords["sample"] = ("sample", np.arange(spec.samples), {"units": "1"})
        for axis in spec.random_axes:
            coords[axis.name] = ("sample", axis.values, {"units": axis.unit, "axis_kind": axis.kind})
    if "psi_dot_jumps" in spec.metrics:
        coords["impact"] = ("impact", np.arange(1, spec.outputs.impacts + 1), {"units": "1"})
    if spec.outputs.trajectories:
        coords["time"] = ("time", _trajectory_times(spec), {"units": "s"})
        coords["state"] = ("state", np.array(STATE_NAMES, dtype=object), {})
    return coords


def _trajectory_times(spec: SweepSpec) -> np.ndarray:
    return sample_times(spec.template.duration, spec.template.sample_rate)


def to_dataset(spec: SweepSpec, table: SweepTable, *, complete: bool):
    """The result as an :class:`xarray.Dataset` (without trajectories)."""
    import xarray as xr

    dataset = xr.Dataset(_variables(spec, table), coords=_coordinates(spec))
    template = spec.template
    dataset.attrs.update({
        "title": TITLE,
        "spec_toml": spec.text,
        "spec_source": spec.source,
        "spec_digest": spec.digest,
        "robot_toml": spec.robot.to_toml(),
        "silo_toml": template.silo_toml,
        "arms": template.arms,
        "model": template.model,
        "duration_s": template.duration,
        "sample_rate_hz": template.sample_rate,
        "solver_json": json.dumps(asdict(template.solver)),
        "runs_total": spec.n_runs,
        "runs_done": table.done,
        "runs_failed": table.failed,
        "complete": int(complete),
        "units_note": "initial conditions in rad and rad/s; robot keys in the robot file's units (deg for angles)",
    })
    return dataset


class SweepStore:
    """The result file of one sweep and its trajectory parts.

    Parameters
    ----------
    path : path
        ``RESULT.nc`` or ``RESULT.zarr``.
    spec : SweepSpec

    Raises
    ------
    ValueError
        For another extension, or ``.zarr`` without zarr installed (one line).
    """

    def __init__(self, path: str | os.PathLike, spec: SweepSpec) -> None:
        self.path = pathlib.Path(path)
        if self.path.suffix.lower() not in FORMATS:
            raise ValueError(f"out = {str(self.path)!r}: the extension must be one of {', '.join(FORMATS)}")
        self.zarr = self.path.suffix.lower() == ".zarr"
        if self.zarr and importlib.util.find_spec("zarr") is None:
            raise ValueError(f"out = {str(self.path)!r}: Zarr output needs zarr: pip install zarr")
        self.spec = spec
        self.parts = self.path.with_name(self.path.name + ".parts")
        self._discarded = False

    # ------------------------------------------------------------------ writing

    def write(self, table: SweepTable, *, complete: bool) -> None:
        """Write the result atomically; a complete one takes in the trajectory parts."""
        if self.spec.outputs.trajectories and not self._discarded:
            self.discard_stale_parts()  # this result replaces the one they belonged to
            self._discarded = True
        dataset = to_dataset(self.spec, table, complete=complete)
        with_trajectories = complete and self.spec.outputs.trajectories
        if self.zarr:
            self._write_zarr(dataset, table, with_trajectories)
        else:
            with atomic_path(self.path) as temporary:
                dataset.to_netcdf(temporary, engine="netcdf4")
                if with_trajectories:
                    self._stream_trajectories_netcdf(temporary, table)
        if with_trajectories:
            shutil.rmtree(self.parts, ignore_errors=True)

    def _write_zarr(self, dataset: Any, table: SweepTable, with_trajectories: bool) -> None:
        import zarr

        with atomic_folder(self.path) as temporary:
            # Zarr format 2: its text arrays and consolidated metadata have a stable specification
            dataset.to_zarr(temporary, mode="w", consolidated=True, zarr_format=2)
            if with_trajectories:
                group = zarr.open_group(temporary, mode="a", zarr_format=2)
                variable = group.create_array(
                    "trajectory", shape=self._trajectory_shape(), chunks=self._trajectory_chunks(), dtype="f8",
                    fill_value=np.nan,
                    attributes={"_ARRAY_DIMENSIONS": [*self.spec.dims, "time", "state"],
                                "units": "rad and rad/s by state", "state_units": [UNITS[s] for s in STATE_NAMES]})
                self._stream_trajectories(variable, table)
                zarr.consolidate_metadata(temporary)

    def _trajectory_shape(self) -> tuple[int, ...]:
        return (*self.spec.shape, _trajectory_times(self.spec).size, len(STATE_NAMES))

    def _trajectory_chunks(self) -> tuple[int, ...]:
        return (*([1] * len(self.spec.shape)), _trajectory_times(self.spec).size, len(STATE_NAMES))

    def _stream_trajectories_netcdf(self, path: pathlib.Path, table: SweepTable) -> None:
        import netCDF4

        with netCDF4.Dataset(path, "a") as handle:
            variable = handle.createVariable("trajectory", "f8", (*self.spec.dims, "time", "state"),
                                             chunksizes=self._trajectory_chunks(), fill_value=np.nan, zlib=True)
            variable.units = "rad and rad/s by state"
            variable.state_units = [UNITS[s] for s in STATE_NAMES]
            self._stream_trajectories(variable, table)

    def _stream_trajectories(self, variable: Any, table: SweepTable) -> None:
        """Copy each completed run's trajectory from the parts, one part in memory at a time."""
        import xarray as xr

        for part, runs in self._own_parts():
            with xr.open_dataset(part, engine="netcdf4") as data:
                states = data["trajectory"].values
            for run, state in zip(runs, states):
                if table.completed[run]:
                    variable[np.unravel_index(run, self.spec.shape)] = state

    def write_part(self, chunk: ChunkResult) -> None:
        """Keep a finished chunk's trajectories in an atomic part file."""
        import xarray as xr

        part = xr.Dataset({"trajectory": (("run", "time", "state"), chunk.trajectories)},
                          coords={"run": chunk.indices}, attrs={"spec_digest": self.spec.digest})
        self.parts.mkdir(parents=True, exist_ok=True)
        with atomic_path(self.parts / f"runs-{int(chunk.indices[0]):09d}.nc") as temporary:
            part.to_netcdf(temporary, engine="netcdf4")

    def _parts(self) -> Iterator[tuple[pathlib.Path, np.ndarray | None]]:
        """Every part file with its runs, or None for a part of another SPEC or one that cannot be read."""
        import xarray as xr

        if not self.parts.is_dir():
            return
        for part in sorted(self.parts.glob("*.nc")):
            try:
                with xr.open_dataset(part, engine="netcdf4") as data:
                    ours = data.attrs.get("spec_digest") == self.spec.digest
                    runs = data["run"].values.astype(np.int64) if ours else None
                    expected = (_trajectory_times(self.spec).size, len(STATE_NAMES))
                    if ours and (data["trajectory"].shape[1:] != expected
                                 or not np.all((runs >= 0) & (runs < self.spec.n_runs))):
                        runs = None
            except Exception:  # noqa: BLE001 - a damaged part is as good as none: its runs are run again
                runs = None
            yield part, runs

    def _own_parts(self) -> Iterator[tuple[pathlib.Path, np.ndarray]]:
        for part, runs in self._parts():
            if runs is not None:
                yield part, runs

    def stale_parts(self) -> list[pathlib.Path]:
        """The part files in ``RESULT.parts/`` that this SPEC does not take in (another SPEC's, damaged)."""
        return [part for part, runs in self._parts() if runs is None]

    def discard_stale_parts(self) -> None:
        """Remove :meth:`stale_parts`: done when this SPEC's result replaces the old one."""
        for part in self.stale_parts():
            part.unlink(missing_ok=True)

    def _runs_in_parts(self) -> np.ndarray:
        found = np.zeros(self.spec.n_runs, dtype=bool)
        for _, runs in self._own_parts():
            found[runs] = True
        return found

    # ------------------------------------------------------------------ reading

    def read(self) -> tuple[SweepTable, bool]:
        """The table of a partial or complete result of the same SPEC, and whether it is complete.

        Raises
        ------
        ResumeError
            If the file cannot be read or was written by a different SPEC.
        """
        import xarray as xr

        try:
            with xr.open_dataset(self.path, engine="zarr" if self.zarr else "netcdf4") as dataset:
                dataset = dataset.drop_vars(["trajectory"], errors="ignore").load()
                trajectory = trajectory_shape(self.path, zarr=self.zarr)
        except Exception as error:  # noqa: BLE001 - whatever the damage, one line
            raise ResumeError(f"resume: {self.path} cannot be read ({type(error).__name__}: "
                              f"{' '.join(str(error).split())})") from None
        digest = dataset.attrs.get("spec_digest")
        if digest != self.spec.digest:
            raise ResumeError(f"resume: {self.path} holds a sweep of another SPEC (spec_digest {digest!r}, "
                              f"this SPEC's is {self.spec.digest!r}); run without --resume to start again")
        self._check_layout(dataset, trajectory)
        table = SweepTable.empty(self.spec)
        flat = {name: dataset[name].values.reshape(self.spec.n_runs, *dataset[name].shape[len(self.spec.dims):])
                for name in dataset.data_vars if name != "trajectory"}
        for column, name in enumerate(METRIC_NAMES):
            if name in flat:
                table.metrics[:, column] = flat[name]
        if "impact_time" in flat:
            table.impact_times[:] = flat["impact_time"]
            table.psi_dot_jumps[:] = flat["psi_dot_jump"]
        if "rhs_evaluations" in flat:
            table.rhs_evaluations[:] = flat["rhs_evaluations"]
        if "lyapunov_exponent" in flat:
            table.lyapunov[:, 0] = flat["lyapunov_exponent"]
            table.lyapunov[:, 1] = flat["lyapunov_spread"]
        table.errors[:] = flat["error"].astype(str).astype(object)
        table.completed[:] = flat["completed"].astype(bool)
        complete = bool(dataset.attrs.get("complete", 0))
        if self.spec.outputs.trajectories and not complete:
            # a finished run whose trajectory part is missing is run again
            table.completed &= self._runs_in_parts()
        return table, complete

    def _check_layout(self, dataset: Any, trajectory: tuple[int, ...] | None) -> None:
        """:class:`ResumeError` unless ``dataset`` has every variable and coordinate this SPEC writes, as written."""
        expected = to_dataset(self.spec, SweepTable.empty(self.spec), complete=False)
        again = "run without --resume to start again"
        for name, variable in {**expected.coords, **expected.data_vars}.items():
            if name not in dataset.variables:
                raise ResumeError(f"resume: {self.path} lacks the variable {name!r} of this SPEC; {again}")
            found = dataset[name]
            if found.dims != variable.dims or found.shape != variable.shape:
                raise ResumeError(f"resume: {self.path} has {name} of dims {found.dims} and shape {found.shape}, "
                                  f"this SPEC writes {variable.dims} and {variable.shape}; {again}")
            if _kind(found.dtype) != _kind(variable.dtype):
                raise ResumeError(f"resume: {self.path} has {name} as {_kind(found.dtype)}, "
                                  f"this SPEC writes {_kind(variable.dtype)}; {again}")
            if name in expected.coords and not np.array_equal(found.values, variable.values):
                raise ResumeError(f"resume: {self.path} has other values of the coordinate {name}; {again}")
        complete = bool(dataset.attrs.get("complete", 0))
        if complete and self.spec.outputs.trajectories and trajectory != self._trajectory_shape():
            raise ResumeError(f"resume: {self.path} is complete but its trajectory variable is "
                              f"{'missing' if trajectory is None else f'of shape {trajectory}'}; {again}")

    def check_output(self, *, force: bool = False) -> bool:
        """Whether ``out`` holds a siro sweep result that may be replaced or resumed: :func:`check_output`."""
        return check_output(self.path, zarr=self.zarr, force=force)

    def exists(self) -> bool:
        return self.path.exists()


def _kind(dtype: np.dtype) -> str:
    """A variable's kind as the formats keep it: text is object or fixed-width, integers of any width."""
    return {"f": "float", "i": "integer", "u": "integer", "b": "bool", "U": "text", "S": "text",
            "O": "text",
            "T": "text"}.get(dtype.kind, dtype.kind)
