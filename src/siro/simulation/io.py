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

The side file records which output it belongs to (``"table": "FILE.csv"``) and how
many rows it has (``"rows"``), and :func:`read_stored` checks both: a table cut short
(a partial last row, fewer rows) is refused, not read silently. Why not a name like
``FILE.csv.events.json``: since a netCDF result needs no side file, the only outputs
left that could share one are a CSV and a Parquet table of the same stem, and there
the check turns a silent mix-up (the events of one run read with the table of
another) into a one-line error. Only the
extension is compared, so a table renamed together with its side file still reads. A
side file without the record (written before it existed) is accepted as it is; its
table must then have the ``duration * sample_rate + 1`` rows of the run.

**Versions.** Every file records the layout it was written in
(:data:`~siro.simulation.result_layout.FORMAT_VERSION`, declared with the columns and
the document's fields in :mod:`siro.simulation.result_layout`)
(``"format_version"`` in the side file, the ``format_version`` attribute of a netCDF
file), and the siro that wrote it (``"written_by"``). A file of a later format is
refused, naming both versions; a file without the record is format 0, written before
the record existed in the layout of format 1. Every read checks the layout itself
(the columns, each field of the document and of each event) and reports the first
thing out of place in one line that names the file: ``x.csv: cut short: 1203 of 20001
rows``.

This module works on the result's data and never on the class, so that
:mod:`siro.simulation.result` can call it without an import cycle;
:func:`siro.simulation.result.read_result` turns what :func:`read_stored` returns into
a :class:`~siro.simulation.result.SimulationResult`.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from siro._files import atomic_path, write_text_atomic

# The layout is declared in result_layout.py; its names are imported from here too.
from siro.simulation.result_layout import (
    COLUMNS,
    EVENT_KINDS,
    FORMAT_KEY,
    FORMAT_VERSION,
    STATE_NAMES,
    STOP_NAMES,
    UNITS,
    WRITER_KEY,
    check_document,
    check_version,
    field_error,
    stamp,
)

if TYPE_CHECKING:
    import xarray

    from siro.simulation.result import SimulationResult

__all__ = ["COLUMNS", "EVENT_KINDS", "FORMAT_VERSION", "STATE_NAMES", "STOP_NAMES", "SUFFIXES", "UNITS",
           "StoredResult", "events_file", "read_stored", "to_dataset", "write_netcdf", "write_result"]

#: The file formats, by extension.
SUFFIXES: tuple[str, ...] = (".csv", ".nc", ".parquet")
#: Rows of a CSV table formatted at once (:func:`_write_csv`).
_CSV_BLOCK = 10_000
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
    """The result as an :class:`xarray.Dataset` indexed by time, with units and its document;
    a controlled run adds what its actuators applied along ``tick``."""
    import xarray as xr

    variables = {name: ("t", result[name], {"units": UNITS[name]}) for name in COLUMNS if name != "t"}
    coords = {"t": ("t", result.time, {"units": UNITS["t"]})}
    if result.actuation is not None:  # what a controller's actuators applied, tick by tick
        log = result.actuation
        coords["tick"] = ("tick", log.time, {"units": "s", "long_name": f"ticks of the controller {log.law.name!r}"})
        variables.update({name: ("tick", log[name], {"units": unit}) for name, unit in ACTUATION_UNITS.items()})
    dataset = xr.Dataset(variables, coords=coords)
    document = result.document()
    events = document.pop("events")
    # the robot twice: as TOML for a person reading the attributes, inside the metadata for reading back
    dataset.attrs.update(stamp())
    dataset.attrs[_ROBOT_ATTRIBUTE] = result.robot.to_toml()
    dataset.attrs[_METADATA_ATTRIBUTE] = json.dumps(document)
    dataset.attrs[_EVENTS_ATTRIBUTE] = json.dumps(events)
    return dataset


#: The actuation log's variables in a netCDF result, along ``tick``, and their units.
ACTUATION_UNITS: dict[str, str] = {"tau1": "N m", "tau2": "N m", "x_p_ddot": "m/s^2", "x_p": "m", "x_p_dot": "m/s",
                                   "hook_torque": "N m"}


def write_netcdf(result: SimulationResult, path: str | os.PathLike) -> None:
    """Write :func:`to_dataset` to netCDF atomically."""
    with atomic_path(path) as temporary:
        to_dataset(result).to_netcdf(temporary, engine="netcdf4")


def _write_csv(table: np.ndarray, path: pathlib.Path) -> None:
    """The table as CSV: the header of :data:`COLUMNS`, then each row at 12 significant digits.

    The bytes of ``numpy.savetxt(fmt="%.12g", delimiter=",")``, formatted by one ``%``
    per block of rows instead of one per row: 30 % less time on a 20 s run at 1 kHz
    (20,001 rows), a block of a few MB in memory on the longest run.
    """
    row = ",".join(["%.12g"] * table.shape[1]) + "\n"
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(",".join(COLUMNS) + "\n")
        for start in range(0, table.shape[0], _CSV_BLOCK):
            block = table[start:start + _CSV_BLOCK]
            handle.write((row * block.shape[0]) % tuple(block.ravel().tolist()))


def write_result(result: SimulationResult, path: str | os.PathLike, *,
                 summary: dict[str, Any] | None = None) -> pathlib.Path:
    """Write a result in the format of ``path``'s extension (.csv, .nc, .parquet).

    Every file is written atomically; an unknown extension writes nothing.

    Parameters
    ----------
    result : SimulationResult
    path : path-like
    summary : dict, optional
        ``result.summary()`` when the caller has it already (the side file of a CSV or
        Parquet table holds it); computed here otherwise.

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
            _write_csv(result.table(), temporary)
    else:
        with atomic_path(path) as temporary:
            result.to_dataframe().to_parquet(temporary, index=False)
    side = events_file(path)
    document = {**stamp(), "table": path.name, "rows": len(result.time), **result.document(),
                "summary": result.summary() if summary is None else summary}
    write_text_atomic(side, json.dumps(document, indent=1))
    return side


# ----------------------------------------------------------------------------
# Reading: every damage is one line that names the file
# ----------------------------------------------------------------------------


def _unreadable(path: pathlib.Path, error: OSError) -> ValueError:
    return ValueError(f"{path}: cannot be read: {error.strerror or error}")


def _json(text: str, name: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:  # truncated, or not JSON at all
        raise ValueError(f"{name}: not valid JSON, damaged or cut short ({error})") from None


def _read_netcdf(path: pathlib.Path) -> tuple[np.ndarray, dict[str, Any]]:
    import xarray as xr

    try:
        dataset = xr.open_dataset(path, engine="netcdf4")
    except (FileNotFoundError, IsADirectoryError, PermissionError) as error:
        raise _unreadable(path, error) from None
    except (OSError, ValueError) as error:  # netCDF4 says "Unknown file format" as an OSError
        raise ValueError(f"{path}: not a netCDF file ({error})") from None
    with dataset:
        attrs = dataset.attrs
        check_version(attrs.get(FORMAT_KEY), attrs.get(WRITER_KEY), str(path))
        missing = [name for name in (_METADATA_ATTRIBUTE, _EVENTS_ATTRIBUTE) if name not in attrs]
        if missing:
            raise ValueError(f"{path}: not a siro simulation result (no attribute {' or '.join(missing)})")
        for name in COLUMNS:
            if name not in dataset.variables or dataset[name].dims != ("t",):
                raise ValueError(f"{path}: not a siro simulation result (no variable {name!r} along t)")
        table = np.column_stack([dataset[name].values for name in COLUMNS])
        metadata = _json(attrs[_METADATA_ATTRIBUTE], f"{path}: attribute {_METADATA_ATTRIBUTE}")
        events = _json(attrs[_EVENTS_ATTRIBUTE], f"{path}: attribute {_EVENTS_ATTRIBUTE}")
    if not isinstance(metadata, dict):
        raise field_error(str(path), _METADATA_ATTRIBUTE, metadata, "must be a JSON object")
    return table, {**metadata, "events": events}


def _read_csv(path: pathlib.Path) -> np.ndarray:
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    if not lines or lines[0].split(",") != list(COLUMNS):
        header = lines[0] if lines else ""
        raise ValueError(f"{path}: the header {header!r} is not {','.join(COLUMNS)}: not a siro result table")
    rows = lines[1:]
    while rows and not rows[-1].strip():  # blank lines at the end (an editor's) are no rows
        rows.pop()
    width = len(COLUMNS)
    for number, row in enumerate(rows, start=2):
        count = row.count(",") + 1
        if count != width:
            where = "the last row" if number == len(rows) + 1 else f"row {number}"
            problem = "cut short: " if where == "the last row" and count < width else ""
            raise ValueError(f"{path}: {problem}{where} (line {number}) has {count} of {width} values")
    if rows and not text.endswith(("\n", "\r")):  # every row written ends its line
        raise ValueError(f"{path}: cut short: the last row (line {len(rows) + 1}) has no end of line")
    if not rows:
        return np.empty((0, width))
    try:
        return np.loadtxt(rows, delimiter=",", ndmin=2)
    except ValueError as error:
        raise ValueError(f"{path}: not a table of numbers ({error})") from None


def _read_parquet(path: pathlib.Path) -> np.ndarray:
    import pandas as pd

    try:
        frame = pd.read_parquet(path)
    except (FileNotFoundError, IsADirectoryError, PermissionError) as error:
        raise _unreadable(path, error) from None
    except Exception as error:  # noqa: BLE001  (pyarrow's errors for a damaged file have no common base)
        raise ValueError(f"{path}: not a Parquet table, or damaged ({error})") from None
    if list(frame.columns) != list(COLUMNS):
        raise ValueError(f"{path}: columns {list(frame.columns)} are not {list(COLUMNS)}: not a siro result table")
    try:
        return frame.to_numpy(dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{path}: not a table of numbers ({error})") from None


def _read_side_file(path: pathlib.Path) -> dict[str, Any]:
    side = events_file(path)
    try:
        text = side.read_text(encoding="utf-8")
    except OSError as error:
        raise ValueError(f"{side}: cannot be read: {error.strerror or error} (the events of {path.name})") from None
    except UnicodeDecodeError as error:
        raise ValueError(f"{side}: not UTF-8 text ({error.reason} at byte {error.start})") from None
    document = _json(text, str(side))
    check_document(document, str(side))
    table = document.get("table")
    if table is not None and pathlib.Path(str(table)).suffix.lower() != path.suffix.lower():
        raise ValueError(f"{side.name} belongs to {table}, written after this file; write this result again")
    return document


def _check_rows(path: pathlib.Path, table: np.ndarray, document: dict[str, Any], side: str) -> None:
    """Refuse a table with other than the rows its side file records (or, unrecorded, fewer than the run's)."""
    recorded = document.get("rows")
    found = table.shape[0]
    if recorded is None:
        # the samples k / sample_rate, k = 0 .. floor(duration * rate): simulate.sample_times' rule
        expected = math.floor(document["duration"] * document["sample_rate"] * (1 + 1e-12)) + 1
        if found < expected:
            raise ValueError(f"{path}: cut short: {found} of {expected} rows")
        return
    if not isinstance(recorded, int) or isinstance(recorded, bool) or recorded < 0:
        raise field_error(side, "rows", recorded, "must be a count of rows")
    if found < recorded:
        raise ValueError(f"{path}: cut short: {found} of {recorded} rows")
    if found > recorded:
        raise ValueError(f"{path}: {found} rows where {pathlib.Path(side).name} records {recorded}")


def read_stored(path: str | os.PathLike) -> StoredResult:
    """Read the table and the document of a result file (and its side file, if it has one).

    Raises
    ------
    ValueError
        One line naming the file at fault, if the file or its side file is missing,
        damaged, cut short, of a later format or not of this result:
        ``x.csv: cut short: 1203 of 20001 rows``.
    """
    path = pathlib.Path(path)
    suffix = _suffix(path, "result")
    if suffix == ".nc":
        table, document = _read_netcdf(path)
        check_document(document, str(path))
        return StoredResult(table=table, document=document, source=str(path))
    source = str(events_file(path))
    try:
        table = _read_csv(path) if suffix == ".csv" else _read_parquet(path)
    except OSError as error:
        raise _unreadable(path, error) from None
    except UnicodeDecodeError as error:
        raise ValueError(f"{path}: not UTF-8 text ({error.reason} at byte {error.start})") from None
    document = _read_side_file(path)
    _check_rows(path, table, document, source)
    return StoredResult(table=table, document=document, source=source)
