"""The one error of a bad description and its one format, ``<source>: <key> = <value>: <rule>``.

Every description (robot, 3-D sections, silo, sweep SPEC, settings) reports a broken
rule through :func:`fail` or :func:`require`, so that every message reads alike.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

__all__ = ["DescriptionError", "fail", "format_value", "kind", "line", "require"]


class DescriptionError(ValueError):
    """A robot description that cannot be read or breaks a validation rule.

    The message is always a single line that names where the problem is (the
    source, then the dotted TOML key such as ``arms.mass``), the offending value
    and the rule it breaks, so that it can be shown to a user as-is.

    Parameters
    ----------
    message : str
        The complete one-line message.
    key : str or None, optional
        The dotted TOML key at fault, or ``None`` when the problem is not tied to
        one key (an unreadable file, a document that is not a table).
    source : str or None, optional
        Where the description came from: a file path or ``"<dict>"``.

    Attributes
    ----------
    key : str or None
        As given.
    source : str or None
        As given.
    """

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None) -> None:
        # Keep the promise of one line even if a reason from the OS or tomllib
        # (which we embed verbatim) ever spans several.
        super().__init__(" ".join(message.splitlines()))
        self.key = key
        self.source = source


def format_value(value: Any) -> str:
    """Show a parsed TOML value in an error message as TOML writes it (strings quoted, a table ``{...}``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, Mapping):
        return "{...}"
    return str(value)


def kind(value: Any) -> str:
    """Name a value's type for wrong-type messages: ``"a boolean"``, ``"a table"``, ``"None"``, ..."""
    if value is None:  # a Python argument; TOML has no null
        return "None"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list | tuple):
        return "an array"
    name = type(value).__name__
    return f"{'an' if name[0] in 'aeiou' else 'a'} {name}"


def line(key: str, shown: str, rule: str) -> str:
    """The one error format, ``<key> = <value>: <rule>``, before any source.

    Parameters
    ----------
    key : str
        The dotted key or argument name at fault.
    shown : str
        Its value as shown.
    rule : str
        The rule it breaks.

    Returns
    -------
    str
    """
    return f"{key} = {shown}: {rule}"


def require(ok: bool, name: str, value: Any, rule: str) -> None:
    """Raise ``name = value: rule`` (the value as Python writes it) unless ``ok``.

    The check of a Python argument, for the functions that take settings as
    arguments rather than as a description (:func:`siro.simulation.simulate`).

    Parameters
    ----------
    ok : bool
        Whether the value obeys the rule.
    name : str
        The argument.
    value : Any
        Its value.
    rule : str
        The rule, e.g. ``POSITIVE.text``.

    Raises
    ------
    DescriptionError
        (a ``ValueError``) when ``ok`` is false.
    """
    if not ok:
        raise DescriptionError(line(name, repr(value), rule), key=name)


def fail(source: str, key: str, shown: str, rule: str) -> DescriptionError:
    """Build the one-line error ``<source>: <key> = <value>: <rule>``.

    Parameters
    ----------
    source : str
        Where the description came from.
    key : str
        The dotted key at fault.
    shown : str
        Its value as shown (:func:`format_value`, with a unit where one helps).
    rule : str
        The rule it breaks.

    Returns
    -------
    DescriptionError
        For the caller to raise.
    """
    return DescriptionError(f"{source}: {line(key, shown, rule)}", key=key, source=source)
