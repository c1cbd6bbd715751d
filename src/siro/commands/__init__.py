"""Command-line commands beyond the core ones, each with a ``register(app)`` that adds it.

:func:`fail` is the one way every command reports bad input: one line on stderr, exit
code 2 (or the code given), nothing written.
"""

from __future__ import annotations

import typer


def fail(message: str, code: int = 2) -> None:
    """Print ``error: message`` on stderr and exit with ``code``."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)
