"""A robot file over its base, and the record of which keys a description left out.

A robot file may start with ``base = "default"`` (the built-in robot) or ``base =
"other.toml"`` (a robot file, relative to this one) and list only what differs: each
section it gives is laid key by key over what the base gives (:meth:`Robot.given
<siro.description.robot.Robot.given>`). Because the base's left-out keys stay left out,
a derived default (the arm inertia from its mass and length) follows what the file
changes. :func:`omitted_keys` is that record, kept by every robot as
:attr:`~siro.description.robot.Robot.omitted`.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, Final

from siro.description.errors import DescriptionError, fail, format_value
from siro.description.rules import Field
from siro.description.toml_files import read_description

if TYPE_CHECKING:
    from siro.description.robot import Robot

__all__ = ["BASE_DEFAULT", "omitted_keys", "over_base"]

#: ``base = "default"`` in a robot file: the file lists what differs from the built-in robot.
BASE_DEFAULT: Final = "default"

#: Builds the robot of a base file: ``build(data, source, directory, chain)``.
Build = Callable[[Any, str, "str | os.PathLike[str] | None", "tuple[pathlib.Path, ...]"], "Robot"]


def omitted_keys(data: Mapping[str, Any], tables: Mapping[str, Mapping[str, Field]]) -> frozenset[str]:
    """The dotted keys of ``tables`` that ``data`` leaves out (a valid description: each has a default)."""
    left_out = set()
    for table, fields in tables.items():
        given = data.get(table) if table else data
        names = given if isinstance(given, Mapping) else {}
        left_out.update(f"{table}.{name}" if table else name for name in fields if name not in names)
    return frozenset(left_out)


_BASE_RULE: Final = f'must be "{BASE_DEFAULT}" or the path of a robot file (TOML), relative to this file'


def over_base(data: Mapping[str, Any], source: str, directory: str | os.PathLike[str] | None,
              chain: tuple[pathlib.Path, ...], *, build: Build, default: Callable[[], Robot]) -> dict[str, Any]:
    """``data`` laid over what its ``base`` gives (:meth:`Robot.given`), section by section, key by key.

    The base's derived keys stay left out, so that they follow what ``data`` changes.

    Parameters
    ----------
    data : Mapping
        The parsed file, with its ``base``.
    source : str
        Where ``data`` came from, for the message.
    directory : str, os.PathLike or None
        What a relative ``base`` is relative to; the working directory when ``None``.
    chain : tuple of pathlib.Path
        The files read on the way here (resolved), to refuse a cycle.
    build : callable
        ``build(data, source, directory, chain)``: the robot of a base file.
    default : callable
        The built-in robot, for ``base = "default"``.

    Returns
    -------
    dict
        The complete description to validate, without ``base``.

    Raises
    ------
    DescriptionError
        ``source: base = <value>: <rule>`` for a base that is no string, or a cycle;
        ``source: base = <value>: <the base's own line>`` for a base that cannot be
        read or breaks a rule.
    """
    value, shown = data["base"], format_value(data["base"])
    if not isinstance(value, str) or not value.strip():
        raise fail(source, "base", shown, _BASE_RULE)
    if value == BASE_DEFAULT:
        base = default()
    else:
        path = pathlib.Path(value)
        if not path.is_absolute():
            path = pathlib.Path(directory if directory is not None else ".") / path
        resolved = path.resolve()
        if resolved in chain:
            cycle = " -> ".join(p.name for p in (*chain[chain.index(resolved):], resolved))
            raise fail(source, "base", shown, f"a cycle of bases ({cycle})")
        try:
            base_data, base_source = read_description(path, "robot")
            base = build(base_data, base_source, path.parent, (*chain, resolved))
        except DescriptionError as error:  # the base's own line, behind the key that named it
            raise DescriptionError(f"{source}: base = {shown}: {error}", key="base", source=source) from None
    merged = base.given()
    for name, part in data.items():
        if name == "base":
            continue
        below = merged.get(name)
        merged[name] = {**below, **part} if isinstance(part, Mapping) and isinstance(below, Mapping) else part
    return merged
