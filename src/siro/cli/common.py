"""Command-line commands beyond the core ones, each with a ``register(app)`` that adds it.

:func:`fail` is the one way every command reports bad input: one line on stderr, exit
code 2 (or the code given), nothing written. :func:`progress_bars` is the one progress
display of long commands.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

import typer


def fail(message: str, code: int = 2) -> None:
    """Print ``error: message`` on stderr and exit with ``code``."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def progress_bars() -> Iterator[Callable[[str, int, int], None]]:
    """A rich display with one bar per stage: yields ``progress(stage, done, total)``.

    Each bar shows items done, the rate (items/s) and the ETA. Items already done when
    a stage is first reported (a resumed sweep) do not count in its rate.
    """
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns = (TextColumn("{task.description:<30}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[rate]:>9}"), TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn())
    tasks: dict[str, tuple[int, int]] = {}
    with Progress(*columns) as display:
        def progress(stage: str, done: int, total: int) -> None:
            if stage not in tasks:
                tasks[stage] = (display.add_task(stage, total=total, completed=done, rate=""), done)
                return
            task, first = tasks[stage]
            display.update(task, completed=done, total=total)
            elapsed = display.tasks[task].elapsed or 0.0
            if elapsed > 0:
                display.update(task, rate=f"{(done - first) / elapsed:.1f}/s")

        yield progress
