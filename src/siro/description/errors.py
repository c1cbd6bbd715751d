"""The one exception type raised for a bad robot description."""

from __future__ import annotations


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
