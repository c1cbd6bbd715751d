"""The files of a simulation result: CSV, netCDF and Parquet, chosen by extension.

A result is two things: its state table (exactly the columns of :data:`COLUMNS`, in
the units of :data:`UNITS`) and a JSON document with everything else: the events, the
robot, the initial conditions, the arms and model, the solver settings, the
statistics, the sample rate and the duration (see
:meth:`siro.simulation.result.SimulationResult.document`). Where the document goes:

* **netCDF** (``FILE.nc``) is self-contained: the columns are variables with their
  units, and the document rides in the attributes (``robot_toml``, ``metadata_json``,
  ``events_json``), so one file reads back whole and no side file is written. Files
  of earlier versions carry the same attributes and read back the same way.
* **CSV and Parquet** hold a bare table, so the document goes beside it to
  ``FILE.events.json``, the name every script and page already knows.

The side file records which output it belongs to (``"table": "FILE.csv"``) and
:func:`read_stored` checks it. Why not a name like ``FILE.csv.events.json``: since a
netCDF result needs no side file, the only outputs left that could share one are a CSV
and a Parquet table of the same stem, and there the check turns a silent mix-up (the
events of one run read with the table of another) into a one-line error. Only the
extension is compared, so a table renamed together with its side file still reads. A
side file without the record (written before it existed) is accepted as it is.

This module works on the result's data and never on the class, so that
:mod:`siro.simulation.result` can call it without an import cycle;
:func:`siro.simulation.result.read_result` turns what :func:`read_stored` returns into
a :class:`~siro.simulation.result.SimulationResult`.
"""

from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from siro._files import atomic_path, write_text_atomic

if TYPE_CHECKING:
    import xarray

    from siro.simulation.result import SimulationResult

__all__ = ["COLUMNS", "STATE_NAMES", "SUFFIXES", "UNITS", "StoredResult", "events_file", "read_stored",
           "to_dataset", "write_netcdf", "write_result"]

#: The eight states of the planar model, in the order of every state vector.
STATE_NAMES: tuple[str, ...] = (
    "theta", "psi", "alpha1", "alpha2", "theta_dot", "psi_dot", "alpha1_dot", "alpha2_dot",
)
#: The columns of a result's table, in order: time, the states, the total energy.
COLUMNS: tuple[str, ...] = ("t", *STATE_NAMES, "energy")
#: The unit of each column.
UNITS: dict[str, str] = {
    "t": "s", "theta": "rad", "psi": "rad", "alpha1": "rad", "alpha2": "rad",
    "theta_dot": "rad/s", "psi_dot": "rad/s", "alpha1_dot": "rad/s", "alpha2_dot": "rad/s",
    "energy": "J",
}
#: The file formats, by extension.
SUFFIXES: tuple[str, ...] = (".csv", ".nc", ".parquet")

# The dataset attributes that carry the document inside a netCDF file.
_ROBOT_ATTRIBUTE, _METADATA_ATTRIBUTE, _EVENTS_ATTRIBUTE = "robot_toml", "metadata_json", "events_json"


@dataclass(frozen=True)
class StoredResult:
    """What a result file holds, before it becomes a result object.

    Attributes
    ----------
    table : ndarray, shape (n, len(COLUMNS))
        The state table, in the order and units of :data:`COLUMNS`.
    document : dict
        The JSON document (see the module's docstring).
    source : str
        Where the document was read from (the netCDF file or the side file), for
        error messages.
    """

    table: np.ndarray
    document: dict[str, Any]
    source: str


def events_file(path: str | os.PathLike) -> pathlib.Path:
    """``FILE.events.json``, the side file of a CSV or Parquet result ``FILE.ext``."""
    path = pathlib.Path(path)
    return path.with_name(path.stem + ".events.json")


def _suffix(path: pathlib.Path, what: str) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{what} = {str(path)!r}: the extension must be one of {', '.join(SUFFIXES)}")
    return suffix


def to_dataset(result: SimulationResult) -> xarray.Dataset:
    """The result as an :class:`xarray.Dataset` indexed by time, with units and its document."""
    import xarray as xr

    variables = {name: ("t", result[name], {"units": UNITS[name]}) for name in COLUMNS if name != "t"}
    dataset = xr.Dataset(variables, coords={"t": ("t", result.time, {"units": UNITS["t"]})})
    document = result.document()
    events = document.pop("events")
    # the robot twice: as TOML for a person reading the attributes, inside the metadata for reading back
    dataset.attrs[_ROBOT_ATTRIBUTE] = result.robot.to_toml()
    dataset.attrs[_METADATA_ATTRIBUTE] = json.dumps(document)
    dataset.attrs[_EVENTS_ATTRIBUTE] = json.dumps(events)
    return dataset


def write_netcdf(result: SimulationResult, path: str | os.PathLike) -> None:
    """Write :func:`to_dataset` to netCDF atomically."""
    with atomic_path(path) as temporary:
        to_dataset(result).to_netcdf(temporary, engine="netcdf4")


def write_result(result: SimulationResult, path: str | os.PathLike) -> pathlib.Path:
    """Write a result in the format of ``path``'s extension (.csv, .nc, .parquet).

    Every file is written atomically; an unknown extension writes nothing.

    Returns
    -------
    pathlib.Path
        The file that holds the events: ``FILE.events.json`` for CSV and Parquet,
        ``path`` itself for netCDF.
    """
    path = pathlib.Path(path)
    suffix = _suffix(path, "out")
    if suffix == ".nc":
        write_netcdf(result, path)
        return path
    if suffix == ".csv":
        with atomic_path(path) as temporary:
            np.savetxt(temporary, result.table(), delimiter=",", header=",".join(COLUMNS), comments="",
                       fmt="%.12g")
    else:
        with atomic_path(path) as temporary:
            result.to_dataframe().to_parquet(temporary, index=False)
    side = events_file(path)
    document = {"table": path.name, **result.document(), "summary": result.summary()}
    write_text_atomic(side, json.dumps(document, indent=1))
    return side


def _read_netcdf(path: pathlib.Path) -> tuple[list[str], np.ndarray, dict[str, Any]]:
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as dataset:
        attrs = dataset.attrs
        if _METADATA_ATTRIBUTE not in attrs or _EVENTS_ATTRIBUTE not in attrs:
            raise ValueError(f"the attributes {_METADATA_ATTRIBUTE!r} and {_EVENTS_ATTRIBUTE!r} are missing: "
                             "not a siro result")
        table = np.column_stack([dataset[name].values for name in COLUMNS])
        document = {**json.loads(attrs[_METADATA_ATTRIBUTE]), "events": json.loads(attrs[_EVENTS_ATTRIBUTE])}
    return list(COLUMNS), table, document


def _read_side_file(path: pathlib.Path) -> dict[str, Any]:
    side = events_file(path)
    document = json.loads(side.read_text())
    table = document.get("table")
    if table is not None and pathlib.Path(table).suffix.lower() != path.suffix.lower():
        raise ValueError(f"{side.name} belongs to {table}, written after this file; write this result again")
    return document


def read_stored(path: str | os.PathLike) -> StoredResult:
    """Read the table and the document of a result file (and its side file, if it has one).

    Raises
    ------
    ValueError
        If the file or its side file is missing, malformed, or not of this result,
        naming it.
    """
    path = pathlib.Path(path)
    suffix = _suffix(path, "result")
    source = str(path if suffix == ".nc" else events_file(path))
    try:
        if suffix == ".nc":
            header, table, document = _read_netcdf(path)
        else:
            if suffix == ".csv":
                with open(path) as handle:
                    header = handle.readline().strip().split(",")
                table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
            else:
                import pandas as pd

                frame = pd.read_parquet(path)
                header, table = list(frame.columns), frame.to_numpy()
            document = _read_side_file(path)
    except (OSError, ValueError, KeyError) as error:
        raise ValueError(f"result = {str(path)!r}: cannot be read ({error})") from None
    if list(header) != list(COLUMNS):
        raise ValueError(f"result = {str(path)!r}: columns {header} are not {list(COLUMNS)}")
    return StoredResult(table=table, document=document, source=source)
