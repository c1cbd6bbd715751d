"""Table-driven validation of TOML descriptions, shared by the robot, its 3-D body and the silo.

A description module states what each key accepts as a table of :class:`Field`
values (a :class:`Rule` on a number, or a set of choices, an optional default and
whether the key is an angle); the functions here read a parsed TOML document
against such tables, key by key, and report the first broken rule as one
:class:`~siro.description.errors.DescriptionError` line
``<source>: <key> = <value>: <rule>`` (:mod:`siro.description.errors`). Files are
read and written by :mod:`siro.description.toml_files`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

from siro.description.errors import DescriptionError, fail, format_value, kind

__all__ = [
    "ANGLE",
    "AT_LEAST_ONE",
    "FINITE",
    "NON_NEGATIVE",
    "OPEN_ANGLE",
    "POSITIVE",
    "POSITIVE_INTEGER",
    "REQUIRED",
    "UNIT_INTERVAL",
    "Derive",
    "Failure",
    "Field",
    "Rule",
    "broken_rule",
    "check_names",
    "is_number",
    "one_of",
    "unknown_key",
    "validate_field",
    "validate_section",
    "validate_table",
]


# ----------------------------------------------------------------------------
# The tables
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Rule:
    """A predicate on a value (in TOML units) and the text that explains it.

    Attributes
    ----------
    test : callable
        ``test(value) -> bool``, true when the value obeys the rule.
    text : str
        What the value must be, the end of the error message.
    number : bool
        Whether the rule is on a number: a value of another type (a boolean, a
        string) breaks it before ``test`` is asked (:func:`broken_rule`).
    """

    test: Callable[[Any], bool]
    text: str
    number: bool = True


# Every rule text is written here, once; NaN fails every comparison below.
#: A positive finite number.
POSITIVE = Rule(lambda v: math.isfinite(v) and v > 0.0, "must be a positive finite number")
#: A finite number >= 0.
NON_NEGATIVE = Rule(lambda v: math.isfinite(v) and v >= 0.0, "must be a finite number >= 0")
#: Any finite number.
FINITE = Rule(math.isfinite, "must be a finite number")
#: A finite number in [0, 1].
UNIT_INTERVAL = Rule(
    lambda v: math.isfinite(v) and 0.0 <= v <= 1.0, "must be a finite number in [0, 1]"
)
#: A finite number >= 1.
AT_LEAST_ONE = Rule(lambda v: math.isfinite(v) and v >= 1.0, "must be a finite number >= 1")
#: An integer count of at least one (1.5 is not a count; numpy's integers are).
POSITIVE_INTEGER = Rule(lambda v: isinstance(v, numbers.Integral) and v >= 1, "must be a positive integer")
#: A finite angle in [0, 180) degrees.
ANGLE = Rule(
    lambda v: math.isfinite(v) and 0.0 <= v < 180.0, "angles must be finite and in [0, 180) deg"
)
#: A finite angle in (0, 180) degrees.
OPEN_ANGLE = Rule(
    lambda v: math.isfinite(v) and 0.0 < v < 180.0, "must be a finite angle in (0, 180) deg"
)


def unknown_key(known: Iterable[str]) -> str:
    """The rule a key breaks when no table declares it: ``unknown key (expected one of a, b)``."""
    return f"unknown key (expected one of {', '.join(known)})"


def one_of(choices: tuple[str, ...]) -> Rule:
    """A rule for a Python-side setting that takes one of ``choices`` (shown unquoted).

    Parameters
    ----------
    choices : tuple of str
        The allowed values.

    Returns
    -------
    Rule
    """
    return Rule(lambda v: isinstance(v, str) and v in choices, f"must be one of {', '.join(choices)}",
                number=False)


#: Computes an omitted key from the table's already-validated values (TOML units)
#: and the context the description is read in (the planar robot for the 3-D keys).
Derive = Callable[[Mapping[str, Any], Any], Any]

#: Marks a key without a default: the file must give it.
REQUIRED: Final = object()


@dataclass(frozen=True)
class Field:
    """What one key accepts: the metadata of a declared dataclass field.

    Attributes
    ----------
    rules : tuple of Rule
        For a numeric key, checked in order; empty for a key that takes one of
        ``choices``.
    choices : tuple of str
        The allowed strings of a choice key.
    default : Any
        The value when the file omits the key, in TOML units, or :data:`REQUIRED`.
    derive : callable or None
        Computes the value when the file omits the key (overrides ``default``).
    angle : bool
        Degrees in the file, radians in the dataclass.
    unit : str
        The unit in the file (``"m"``, ``"kg m^2"``, ``"deg"``); empty when none.
    doc : str
        One line for the reader of a generated file or a listing.
    """

    rules: tuple[Rule, ...] = ()
    choices: tuple[str, ...] = ()
    default: Any = REQUIRED
    derive: Derive | None = None
    angle: bool = False
    unit: str = ""
    doc: str = ""

    @property
    def required(self) -> bool:
        """Whether the file must give the key."""
        return self.derive is None and self.default is REQUIRED

    def resolve(self, values: Mapping[str, Any], context: Any) -> Any:
        """The value of an omitted key, from the keys before it and the context."""
        return self.default if self.derive is None else self.derive(values, context)


#: A failed cross-key check: (dotted key, shown value, rule text).
Failure = tuple[str, str, str]


# ----------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------


def is_number(value: Any) -> bool:
    """Whether ``value`` is a real number: ``int``, ``float`` or numpy's, never a boolean or a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def broken_rule(rules: Sequence[Rule], value: Any, *, angle: bool = False) -> str | None:
    """The text of the first rule a Python value breaks, its type first; ``None`` when it obeys all.

    The one check of a value given in Python rather than in a file (a settings field,
    an argument of :func:`siro.simulation.simulate`); :func:`validate_field` checks a
    TOML value the same way.

    Parameters
    ----------
    rules : sequence of Rule
        Checked in order.
    value : Any
        The value as Python holds it.
    angle : bool, optional
        ``value`` is in radians and the rules are on degrees.

    Returns
    -------
    str or None
        ``"must be a number, not a boolean"`` for a value of the wrong type (booleans
        are not numbers), else the broken rule's text.
    """
    if any(rule.number for rule in rules):
        if not is_number(value):
            return f"must be a number, not {kind(value)}"
        if angle:
            try:
                value = math.degrees(value)
            except OverflowError:  # an integer too large for a float
                value = math.inf
    for rule in rules:
        try:
            obeyed = rule.test(value)
        except OverflowError:  # an integer too large for a float is no finite number
            obeyed = False
        if not obeyed:
            return rule.text
    return None


def validate_field(source: str, dotted: str, spec: Field, value: Any) -> Any:
    """Check one present value against its field; return it in TOML units.

    Parameters
    ----------
    source : str
        Where the description came from, for the message.
    dotted : str
        The value's dotted key, for the message.
    spec : Field
        What the key accepts.
    value : Any
        The parsed TOML value.

    Returns
    -------
    float or str
        A number as a float (an integer too large for one is infinite, and fails
        any finite rule), or the chosen string.

    Raises
    ------
    DescriptionError
        If the value is of the wrong type, breaks the rule or is not a choice.
    """
    if not spec.rules:  # a choice key
        allowed = ", ".join(format_value(c) for c in spec.choices)
        if not isinstance(value, str) or value not in spec.choices:
            raise fail(source, dotted, format_value(value), f"must be one of {allowed}")
        return value
    # bool is an int subclass but True is no mass; TOML strings are never numbers.
    if not is_number(value):
        raise fail(source, dotted, format_value(value), f"must be a number, not {kind(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer too large for a float
        number = math.inf
    for rule in spec.rules:
        if not rule.test(number):
            unit = f" {spec.unit}" if spec.angle else ""  # deg, deg/s
            raise fail(source, dotted, format_value(value) + unit, rule.text)
    return number


def validate_table(
    source: str,
    prefix: str,
    table: Mapping[str, Any],
    fields: Mapping[str, Field],
    context: Any = None,
) -> dict[str, Any]:
    """Validate the keys of one table (the top level or a section).

    Keys of ``table`` not in ``fields`` are not looked at; :func:`check_names`
    and :func:`validate_section` reject them.

    Parameters
    ----------
    source : str
        Where the description came from, for the message.
    prefix : str
        Put before each key in messages: ``""`` or ``"<section>."``.
    table : Mapping
        The parsed table.
    fields : Mapping of str to Field
        Its keys in order; a default may read only the keys before it.
    context : Any, optional
        Passed to each :attr:`Field.derive` (the planar robot for the 3-D keys).

    Returns
    -------
    dict
        Every key of ``fields``, in order, in TOML units, defaults resolved.

    Raises
    ------
    DescriptionError
        For the first value that breaks its field, or a missing required key.
    """
    values: dict[str, Any] = {}
    for key, spec in fields.items():
        dotted = f"{prefix}{key}"
        if key in table:
            values[key] = validate_field(source, dotted, spec, table[key])
        elif not spec.required:
            values[key] = spec.resolve(values, context)
        else:
            raise DescriptionError(
                f"{source}: {dotted}: missing required key", key=dotted, source=source
            )
    return values


def check_names(
    source: str,
    data: Any,
    top_level: Mapping[str, Field],
    sections: Mapping[str, Any],
    *,
    what: str,
) -> None:
    """Require a table whose every name is a known top-level key or section.

    Unknown names are reported before anything else, so that a typo is named
    as itself rather than as the required key it hides.

    Parameters
    ----------
    source : str
        Where the description came from, for the message.
    data : Any
        The parsed document.
    top_level : Mapping of str to Field
        The known top-level keys.
    sections : Mapping
        The known sections, by name.
    what : str
        The kind of description, for the message when ``data`` is no table.

    Raises
    ------
    DescriptionError
        If ``data`` is not a table or holds an unknown name.
    """
    if not isinstance(data, Mapping):
        raise DescriptionError(
            f"{source}: a {what} description must be a table, not {kind(data)}", source=source
        )
    known = ", ".join([*top_level, *(f"[{s}]" for s in sections)])
    for name, value in data.items():
        if name not in top_level and name not in sections:
            noun = "section" if isinstance(value, Mapping) else "key"
            raise fail(
                source, str(name), format_value(value), f"unknown {noun} (expected {known})"
            )


def validate_section(
    source: str, section: str, table: Any, fields: Mapping[str, Field], context: Any = None
) -> dict[str, Any]:
    """Validate one section: a table with known keys, each obeying its rule.

    Parameters
    ----------
    source : str
        Where the description came from, for the message.
    section : str
        The section's name.
    table : Any
        The parsed section.
    fields : Mapping of str to Field
        Its keys, as for :func:`validate_table`.
    context : Any, optional
        As for :func:`validate_table`.

    Returns
    -------
    dict
        As :func:`validate_table`.

    Raises
    ------
    DescriptionError
        If ``table`` is not a table, holds an unknown key, or a value breaks its
        field.
    """
    if not isinstance(table, Mapping):
        raise fail(source, section, format_value(table), f"must be a table, not {kind(table)}")
    for key, value in table.items():
        if key not in fields:
            raise fail(
                source,
                f"{section}.{key}",
                format_value(value),
                unknown_key(fields),
            )
    return validate_table(source, f"{section}.", table, fields, context)
