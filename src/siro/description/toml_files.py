"""Description files: reading TOML with one-line errors, writing values back exactly.

Every description reads its file through :func:`read_description` and writes values
back with :func:`toml_value` and :func:`exact_degrees`, so that a description read,
written and read again is the same description.
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Callable
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any, TypeVar

from siro.description.errors import DescriptionError, line

__all__ = ["exact_degrees", "load_description", "parse_toml", "read_description", "toml_value"]

T = TypeVar("T")


def read_description(
    path: str | os.PathLike[str] | Traversable, what: str,
) -> tuple[dict[str, Any], str]:
    """Read and parse a description file: its document and the source its errors name.

    Parameters
    ----------
    path : str, os.PathLike or Traversable
        The file (a Traversable for package data, e.g. inside a zip).
    what : str
        The kind of description, for the message for an unreadable file.

    Returns
    -------
    data : dict
        The parsed document.
    source : str
        The path as the errors show it.

    Raises
    ------
    DescriptionError
        As :func:`parse_toml`; ``path = <value>: must be a path to a TOML file`` for
        anything that is no path (a number, ``None`` where a path is needed).
    """
    if isinstance(path, str | os.PathLike):
        source, read = os.fsdecode(path), Path(path).read_bytes
    elif isinstance(path, Traversable):
        source, read = str(path), path.read_bytes
    else:
        raise DescriptionError(line("path", repr(path), "must be a path to a TOML file"), key="path")
    return parse_toml(read, source, what), source


def load_description(path: str | os.PathLike[str] | Traversable, what: str,
                     from_dict: Callable[..., T]) -> T:
    """Read a description file and build it with ``from_dict(data, source=path)``.

    Raises
    ------
    DescriptionError
        If the file cannot be read, is not TOML, or breaks a rule; the message starts
        with the path.
    """
    data, source = read_description(path, what)
    return from_dict(data, source=source)


def parse_toml(read: Callable[[], bytes], source: str, what: str) -> dict[str, Any]:
    """Read and parse a TOML document, turning every failure into one line.

    Parameters
    ----------
    read : callable
        Returns the file's bytes.
    source : str
        Where the document comes from, for the message.
    what : str
        The kind of description, for the message for an unreadable file.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    DescriptionError
        If the file cannot be read, is not UTF-8 or is not TOML (a UTF-8 byte-order
        mark is allowed).
    """
    try:
        raw = read()
    except (OSError, ValueError) as exc:  # ValueError: a path with a NUL character
        reason = getattr(exc, "strerror", None) or str(exc)
        raise DescriptionError(
            f"{source}: cannot read {what} description: {reason}", source=source
        ) from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DescriptionError(
            f"{source}: not valid TOML: not UTF-8 text ({exc.reason} at byte {exc.start})",
            source=source,
        ) from exc
    # A byte-order mark is valid UTF-8 (editors on Windows write one) but no TOML.
    text = text.removeprefix("\ufeff")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DescriptionError(f"{source}: not valid TOML: {exc}", source=source) from exc


def exact_degrees(radians: float) -> float:
    """Convert to degrees, choosing the value that converts back exactly.

    ``math.radians(math.degrees(x))`` can miss ``x`` by an ulp, which would
    break the promise that a description's ``to_dict`` round-trips; prefer the
    shortest decimal (``2.0`` rather than ``2.0000000000000004``) that maps back
    to the same radians, else the plain conversion.

    Parameters
    ----------
    radians : float
        An angle, rad.

    Returns
    -------
    float
        The angle, deg.
    """
    raw = math.degrees(radians)
    if not math.isfinite(raw):
        return raw
    candidates = [round(raw, digits) for digits in range(17)] + [raw]
    up = down = raw
    for _ in range(4):  # a few ulps either side covers conversion round-off
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        candidates += [up, down]
    for candidate in candidates:
        if math.radians(candidate) == radians:
            return candidate
    return raw


def toml_value(value: Any) -> str:
    """Write one scalar as TOML (float repr is exact and valid TOML).

    Parameters
    ----------
    value : bool, str, int or float
        The scalar.

    Returns
    -------
    str
        Its TOML text.

    Raises
    ------
    TypeError
        For any other type.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        # A JSON string is a valid TOML basic string.
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, int | float):
        return repr(value)
    raise TypeError(f"cannot write {type(value).__name__} as a TOML scalar")
