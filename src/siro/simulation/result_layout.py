"""The layout of a result file, declared once: its columns, its document, its format version.

:mod:`siro.simulation.io` writes and reads the files; what they must hold is stated
here, as :mod:`siro.simulation.metric_layout` states the swing metrics: the columns
of the table with their units, the fields of the JSON document and of each event with
the rule each obeys, and :data:`FORMAT_VERSION`, the version of this layout that every
file records with the siro that wrote it. :func:`check_document` reports the first
field out of place in one line naming the file (``x.events.json: events[3].kind =
"bounce": must be one of stop_hit, lock, unlock``); :func:`check_version` refuses a
file of a later layout, naming both versions.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np

from siro.description.errors import format_value, kind, line
from siro.description.rules import is_number

__all__ = ["COLUMNS", "EVENT_KINDS", "FORMAT_VERSION", "STATE_NAMES", "STOP_NAMES", "UNITS", "check_document",
           "check_version", "field_error", "stamp", "writer"]

#: The layout of the result files this siro writes; raised when the layout changes.
#: 2: the silo (``silo``, null for free space) and the wall events' fields.
#: 3: the hook lock's events (``hook_lock``, ``hook_release`` at the stop ``hook``).
FORMAT_VERSION = 3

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
#: What an event is (its ``kind``) and which stop it is at, as the files name them.
EVENT_KINDS: tuple[str, ...] = ("stop_hit", "lock", "unlock", "wall_hit", "wall_leave", "wall_stick", "wall_slip",
                                "hook_lock", "hook_release")
STOP_NAMES: tuple[str, ...] = ("shoulder", "body", "right_wall", "left_wall", "hook")

# The record of the layout and of the writer: a side file's keys and a netCDF file's attributes.
FORMAT_KEY, WRITER_KEY = "format_version", "written_by"


@cache
def writer() -> str:
    """``siro <version>``, for the record of who wrote a file."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"siro {version('siro')}"
    except PackageNotFoundError:  # run from a source tree that is not installed
        return "siro (not installed)"


def stamp() -> dict[str, Any]:
    """The record every file carries: ``{"format_version": FORMAT_VERSION, "written_by": "siro ..."}``."""
    return {FORMAT_KEY: FORMAT_VERSION, WRITER_KEY: writer()}


def check_version(found: Any, written_by: Any, name: str) -> None:
    """Refuse a file whose recorded layout is not one this siro reads.

    Parameters
    ----------
    found : Any
        The file's ``format_version``; ``None`` where it has none: format 0, written
        before the record existed, in the layout of format 1.
    written_by : Any
        The file's ``written_by``, for the message.
    name : str
        The file, for the message.

    Raises
    ------
    ValueError
        ``NAME: written by siro 9.0 in result format 2; this siro (siro 0.1.0) reads
        formats up to 1: upgrade siro to read it``, or for a record that is no format.
    """
    if found is None:
        return
    if not isinstance(found, int | np.integer) or isinstance(found, bool) or found < 0:
        raise ValueError(f"{name}: {line(FORMAT_KEY, format_value(found), 'not a siro result format')}")
    if found > FORMAT_VERSION:
        by = written_by if isinstance(written_by, str) else "a later siro"
        raise ValueError(f"{name}: written by {by} in result format {found}; this siro ({writer()}) reads "
                         f"formats up to {FORMAT_VERSION}: upgrade siro to read it")


def field_error(name: str, where: str, value: Any, rule: str) -> ValueError:
    """``NAME: where = value: rule``, the one error format with the file in front."""
    return ValueError(f"{name}: {line(where, format_value(value), rule)}")


# The document's fields, each with its test and what it must be.
_DOCUMENT: tuple[tuple[str, Any, str], ...] = (
    ("events", lambda v: isinstance(v, list), "must be an array of events"),
    ("robot", lambda v: isinstance(v, dict), "must be a table (the robot description)"),
    ("initial", lambda v: isinstance(v, dict) and all(map(is_number, v.values())),
     "must be a table of numbers (the initial state)"),
    ("arms", lambda v: isinstance(v, str), "must be a string"),
    ("model", lambda v: isinstance(v, str), "must be a string"),
    ("solver", lambda v: isinstance(v, dict), "must be a table (the solver settings)"),
    ("statistics", lambda v: isinstance(v, dict), "must be a table"),
    ("sample_rate", lambda v: is_number(v) and math.isfinite(v) and v > 0, "must be a positive finite number"),
    ("duration", lambda v: is_number(v) and math.isfinite(v) and v >= 0, "must be a finite number >= 0"),
)
#: Fields a document of format 1 does not have, with what their absence means (free space).
_LATER_DOCUMENT: tuple[tuple[str, Any, str], ...] = (
    ("silo", lambda v: v is None or isinstance(v, dict), "must be a table (the silo description) or null"),
)


def _is_state(value: Any) -> bool:
    return isinstance(value, dict) and set(value) == set(STATE_NAMES) and all(map(is_number, value.values()))


# An event's fields, each with its test and what it must be.
_EVENT: tuple[tuple[str, Any, str], ...] = (
    ("time", is_number, "must be a number"),
    ("kind", lambda v: v in EVENT_KINDS, f"must be one of {', '.join(EVENT_KINDS)}"),
    ("arm", lambda v: v in (1, 2, "both", "body") and not isinstance(v, bool), 'must be 1, 2, "both" or "body"'),
    ("stop", lambda v: v in STOP_NAMES, f"must be one of {', '.join(STOP_NAMES)}"),
    ("state_before", _is_state, f"must be a table of the eight states ({', '.join(STATE_NAMES)})"),
    ("state_after", _is_state, f"must be a table of the eight states ({', '.join(STATE_NAMES)})"),
    ("energy_lost", is_number, "must be a number"),
)
_OPTIONAL_NUMBER = (lambda v: v is None or is_number(v), "must be a number or null")
#: The wall events' fields, which the stops' events (and format 1) leave out or null.
_WALL_EVENT: tuple[tuple[str, Any, str], ...] = (
    ("point", lambda v: v is None or isinstance(v, str), "must be a point's name or null"),
    ("normal_speed", *_OPTIONAL_NUMBER),
    ("impulse", *_OPTIONAL_NUMBER),
    ("peak_force", *_OPTIONAL_NUMBER),
)


def check_document(document: Any, name: str) -> None:
    """Require every field of the document, and of each event, to be what this version writes.

    Parameters
    ----------
    document : Any
        The parsed JSON document (:meth:`siro.simulation.result.SimulationResult.document`).
    name : str
        The file it came from, for the message.

    Raises
    ------
    ValueError
        One line naming the file, for a later format (:func:`check_version`), a missing
        field, or the first field (or event field) that breaks its rule.
    """
    if not isinstance(document, dict):
        # a damaged file, not a caller's type error: every read error is a ValueError
        raise ValueError(f"{name}: not a siro result document (a JSON object), but {kind(document)}")  # noqa: TRY004
    check_version(document.get(FORMAT_KEY), document.get(WRITER_KEY), name)
    for field, test, rule in _DOCUMENT:
        if field not in document:
            raise ValueError(f"{name}: {field}: missing (not a siro result document, or damaged)")
        if not test(document[field]):
            raise field_error(name, field, document[field], rule)
    for field, test, rule in _LATER_DOCUMENT:
        if field in document and not test(document[field]):
            raise field_error(name, field, document[field], rule)
    for index, event in enumerate(document["events"]):
        where = f"events[{index}]"
        if not isinstance(event, dict):
            raise field_error(name, where, event, "must be a table (an event)")
        for field, test, rule in _EVENT:
            if field not in event:
                raise ValueError(f"{name}: {where}.{field}: missing")
            if not test(event[field]):
                raise field_error(name, f"{where}.{field}", event[field], rule)
        for field, test, rule in _WALL_EVENT:
            if field in event and not test(event[field]):
                raise field_error(name, f"{where}.{field}", event[field], rule)
        unknown = sorted(set(event) - {field for field, _, _ in (*_EVENT, *_WALL_EVENT)})
        if unknown:
            raise field_error(name, f"{where}.{unknown[0]}", event[unknown[0]], "unknown key")
