"""Each key declared once, as a dataclass field with its rule, unit and default.

A description class (a section of the robot or the silo) or a settings class
declares its keys as fields::

    @dataclass(frozen=True)
    class Cable:
        length: float = key(POSITIVE, unit="m")

:func:`key` keeps the :class:`~siro.description.rules.Field` (rules, unit,
default, angle flag) in the field's metadata; :func:`section` marks a field that
holds a whole TOML table (a :class:`Cable` in a ``Robot``); :func:`computed` marks
a field the file never gives (it is derived from the context). Everything else
walks ``dataclasses.fields``: :func:`keys_of` and :func:`tables_of` give the
tables the validator of :mod:`siro.description.rules` reads, :func:`build` turns
validated tables into the dataclasses, :func:`to_tables` writes them back, and
:func:`validate_settings` checks a settings instance in its ``__post_init__``. So
there is no second list of keys anywhere.

Dataclass metadata rather than pydantic: the validator must write the exact
one-line errors ``source: key = value: rule`` the CLI and the tests read, and
loading the default robot must stay cheap (no pydantic import, no model build).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

from siro.description.errors import DescriptionError, line
from siro.description.rules import REQUIRED, Derive, Field, Rule, broken_rule, is_number
from siro.description.toml_files import exact_degrees

__all__ = [
    "Section",
    "build",
    "computed",
    "key",
    "keys_of",
    "section",
    "setting",
    "tables_of",
    "to_tables",
    "validate_settings",
]

# The metadata names; private so that only this module reads or writes them.
_KEY, _SECTION, _COMPUTED = "siro.key", "siro.section", "siro.computed"


@dataclass(frozen=True)
class Section:
    """Marks a field that holds a TOML table.

    Attributes
    ----------
    cls : type
        The dataclass of the table.
    name : str
        The table's name in the file; empty for the field's own name.
    prefix : str
        Put before each key of ``cls`` in the file (``"top_"`` in ``[platforms]``).
    optional : bool
        Whether a file may leave the table out.
    """

    cls: type
    name: str = ""
    prefix: str = ""
    optional: bool = False


def key(
    *rules: Rule,
    choices: tuple[str, ...] = (),
    unit: str = "",
    default: Any = REQUIRED,
    derive: Derive | None = None,
    angle: bool = False,
    doc: str = "",
) -> Any:
    """Declare a description key: a dataclass field whose metadata says what it accepts.

    Parameters
    ----------
    *rules : Rule
        For a number, checked in order (in the file's units).
    choices : tuple of str, optional
        For a key that takes one of these strings.
    unit : str, optional
        The unit in the file; ``"deg"`` for an angle.
    default : Any, optional
        The value (file units) of an omitted key; without it, or ``derive``, the key
        is required.
    derive : callable, optional
        ``derive(values, context)`` computes an omitted key.
    angle : bool, optional
        Degrees in the file, radians in the dataclass.
    doc : str, optional
        One line describing the key.

    Returns
    -------
    dataclasses.Field
        With no dataclass default: a description is built by :func:`build`.
    """
    spec = Field(rules=rules, choices=choices, default=default, derive=derive, angle=angle,
                 unit=unit, doc=doc)
    return dataclasses.field(metadata={_KEY: spec})


def setting(default: Any, *rules: Rule, unit: str = "", angle: bool = False, doc: str = "") -> Any:
    """Declare a settings key: as :func:`key`, with a dataclass default.

    Parameters
    ----------
    default : Any
        The default, as the dataclass holds it (radians for an angle).
    *rules : Rule
        Checked in order by :func:`validate_settings` (on degrees for an angle).
    unit, angle, doc
        As for :func:`key`.

    Returns
    -------
    dataclasses.Field
    """
    spec = Field(rules=rules, default=default, angle=angle, unit=unit, doc=doc)
    return dataclasses.field(default=default, metadata={_KEY: spec})


def section(cls: type, *, name: str = "", prefix: str = "", optional: bool = False) -> Any:
    """Declare a field that holds a table of the file, described by ``cls``.

    Returns
    -------
    dataclasses.Field
    """
    return dataclasses.field(metadata={_SECTION: Section(cls, name, prefix, optional)})


def computed(value: Callable[[Any], Any]) -> Any:
    """Declare a field the file does not give: ``value(context)`` when built.

    Returns
    -------
    dataclasses.Field
    """
    return dataclasses.field(metadata={_COMPUTED: value})


@cache
def keys_of(cls: type) -> dict[str, Field]:
    """The keys ``cls`` declares, in field order (without any section's).

    Parameters
    ----------
    cls : type
        A dataclass.

    Returns
    -------
    dict of str to Field
    """
    return {f.name: f.metadata[_KEY] for f in dataclasses.fields(cls) if _KEY in f.metadata}


@cache
def sections_of(cls: type) -> dict[str, Section]:
    """The fields of ``cls`` that hold tables, by field name."""
    return {f.name: f.metadata[_SECTION] for f in dataclasses.fields(cls) if _SECTION in f.metadata}


@cache
def tables_of(cls: type, own: str = "") -> dict[str, dict[str, Field]]:
    """Every table of the file that ``cls`` describes, with its keys in file order.

    ``cls``'s own keys go in the table ``own`` (``""``: the top level); a section
    field adds its class's keys, prefixed, to the table it names, so several
    fields may fill one table (``[platforms]``).

    Parameters
    ----------
    cls : type
        A dataclass.
    own : str, optional
        The table of ``cls``'s own keys.

    Returns
    -------
    dict of str to dict of str to Field
        A table with no keys is left out.
    """
    tables: dict[str, dict[str, Field]] = {}
    for f in dataclasses.fields(cls):
        if _KEY in f.metadata:
            tables.setdefault(own, {})[f.name] = f.metadata[_KEY]
        elif _SECTION in f.metadata:
            part = f.metadata[_SECTION]
            table = tables.setdefault(part.name or f.name, {})
            table.update({part.prefix + name: spec for name, spec in keys_of(part.cls).items()})
    return tables


def build(
    cls: type, tables: Mapping[str, Mapping[str, Any] | None], context: Any = None, *,
    own: str = "", prefix: str = "",
) -> Any:
    """Build ``cls`` from validated tables (file units), converting angles to radians.

    Parameters
    ----------
    cls : type
        A dataclass.
    tables : Mapping
        Validated values by table name (as :func:`tables_of` names them); a section
        whose table is absent or ``None`` is built as ``None``.
    context : Any, optional
        Passed to each :func:`computed` field.
    own, prefix : str, optional
        Where ``cls``'s keys are: the table and the prefix of their names.

    Returns
    -------
    object
        A ``cls``; plain fields take their dataclass defaults.
    """
    kwargs: dict[str, Any] = {}
    for name, what, meta in _plan(cls):
        if what == _KEY:
            value = tables[own][prefix + name]  # type: ignore[index]
            kwargs[name] = math.radians(value) if meta.angle else value
        elif what == _SECTION:
            table = meta.name or name
            kwargs[name] = (None if tables.get(table) is None else
                            build(meta.cls, tables, context, own=table, prefix=meta.prefix))
        else:
            kwargs[name] = meta(context)
    return cls(**kwargs)


def to_tables(obj: Any, own: str = "") -> dict[str, dict[str, Any]]:
    """The tables of a built description, in file units and order (:func:`build` reversed).

    Parameters
    ----------
    obj : dataclass instance
    own : str, optional
        The table of ``obj``'s own keys.

    Returns
    -------
    dict of str to dict
        A section holding ``None`` is left out.
    """
    tables: dict[str, dict[str, Any]] = {}
    _collect(obj, tables, own, "")
    return tables


def _collect(obj: Any, tables: dict[str, dict[str, Any]], table: str, prefix: str) -> None:
    for name, what, meta in _plan(type(obj)):
        value = getattr(obj, name)
        if what == _KEY:
            tables.setdefault(table, {})[prefix + name] = exact_degrees(value) if meta.angle else value
        elif what == _SECTION and value is not None:
            _collect(value, tables, meta.name or name, meta.prefix)


@cache
def _plan(cls: type) -> tuple[tuple[str, str, Any], ...]:
    """The declared fields of ``cls``: (name, kind of declaration, its metadata); read often, so cached."""
    return tuple((f.name, what, f.metadata[what]) for f in dataclasses.fields(cls)
                 for what in (_KEY, _SECTION, _COMPUTED) if what in f.metadata)


def validate_settings(obj: Any, prefix: str = "") -> None:
    """Check every declared key of a settings instance; call it from ``__post_init__``.

    Parameters
    ----------
    obj : dataclass instance
        Its values as Python holds them (radians for an angle, which is checked and
        shown in degrees).
    prefix : str, optional
        Put before each name in the message (``"solver."``).

    Raises
    ------
    DescriptionError
        (a ``ValueError``) ``<prefix><name> = <value>: <rule>`` for the first value
        that breaks a rule of its key, in field order; a value of the wrong type (a
        boolean or a string for a number, 1.5 for a count) breaks it too.
    """
    for name, spec in keys_of(type(obj)).items():
        value = getattr(obj, name)
        broken = broken_rule(spec.rules, value, angle=spec.angle)
        if broken is not None:
            shown = f"{math.degrees(value):g} deg" if spec.angle and is_number(value) else repr(value)
            raise DescriptionError(line(prefix + name, shown, broken), key=prefix + name)
