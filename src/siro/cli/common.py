"""What every command shares: errors, Ctrl-C, progress, the description loaders and the option types.

:func:`fail` is the one way a command reports bad input: one line ``error: ...`` on
stderr, exit code 2 (or the code given), nothing written. :func:`interruptible` is the
one place that turns Ctrl-C into one line and exit code 130. :func:`progress_bars` is
the one progress display of long commands. :func:`claim_folder` and :func:`claim_files`
check an output before any work, so a command never computes for minutes and then
cannot write (or would replace what it must not). The ``Annotated`` aliases below spell each
shared argument and option once, so that ``--silo`` or ``--workers`` mean the same in
every command.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import pathlib
import signal
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Annotated, Any, NoReturn, TypeVar

import typer

from siro import _interrupt

if TYPE_CHECKING:
    from siro.description import Robot
    from siro.description.body3d import Body3D
    from siro.description.silo import Silo

#: Exit code of a command stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
INTERRUPTED = 130
#: New objects between two collections of the youngest generation while a command runs
#: (Python's default: 700). Loading numba and the engine makes some 10^5 objects that
#: live as long as the process; at 700 the collector walks them over and over, 0.1 s of
#: a 20 s `siro simulate`, at 5,000 half that. A few thousand more young objects before
#: a collection cost no memory worth the name.
GC_YOUNG = 5_000

Command = TypeVar("Command", bound=Callable[..., Any])

# Typer reads these at registration, so they are real types, not strings.
RobotArgument = Annotated[
    pathlib.Path | None,
    typer.Argument(metavar="ROBOT.toml", show_default=False,
                   help="Robot description (TOML); the built-in default robot if omitted."),
]
ResultArgument = Annotated[
    pathlib.Path, typer.Argument(metavar="RESULT", help="A result written by siro simulate."),
]
SiloOption = Annotated[
    pathlib.Path | None,
    typer.Option("--silo", metavar="SILO.toml", show_default=False,
                 help="Silo description (TOML) [default: the built-in 4 m silo]."),
]
WorkersOption = Annotated[
    int | None,
    typer.Option("--workers", show_default=False,
                 help="Worker processes on this machine, 1 to run in this process "
                      "[default: every core this process may use]."),
]
FpsOption = Annotated[float, typer.Option("--fps", help="Frames per second.")]


def out_option(help: str) -> Any:
    """The ``--out`` option of a command, required, with the command's own ``help``."""
    return typer.Option("--out", help=help, show_default=False)


ReportFolder = Annotated[pathlib.Path, out_option(
    "Report folder: created, or replaced when siro wrote it or it is empty (else see --force).")]
ForceOption = Annotated[bool, typer.Option(
    "--force", help="Replace an output siro did not write (never a file by a folder or the reverse, the working "
                    "directory or an input's folder).")]


def fail(message: str, code: int = 2) -> NoReturn:
    """Print ``error: message`` on stderr and exit with ``code``."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


# What the running command asks to add to its Ctrl-C line; one command runs per process.
_interrupt_note: list[str] = []


def on_interrupt(note: str) -> None:
    """Say what a Ctrl-C from now on leaves behind: ``error: interrupted: note``."""
    _interrupt_note[:] = [note]


def _show_warning(message: Warning | str, category: type[Warning], *_: Any, **__: Any) -> None:
    """Show a warning as one line ``warning: ...`` on stderr, not Python's two with the source line."""
    typer.echo(f"warning: {message}", err=True)


# Set by Ctrl-C. The KeyboardInterrupt it raises can land in a finaliser or a weakref
# callback (matplotlib's transforms, importlib's module locks), where Python prints
# "Exception ignored" and goes on: the flag keeps the request, and the engine's waiting
# thread, the next progress report or the command's end honours it.
_signalled = _interrupt.requested


def _on_sigint(signum: int, frame: Any) -> None:
    _signalled.set()
    raise KeyboardInterrupt


def interrupted() -> None:
    """Raise KeyboardInterrupt if Ctrl-C was pressed, even if its first KeyboardInterrupt was swallowed."""
    if _signalled.is_set():
        raise KeyboardInterrupt


def interruptible(command: Command) -> Command:
    """Wrap a command so that Ctrl-C prints one line and exits with :data:`INTERRUPTED`.

    Warnings (a compliant stop too soft, say) are shown as one line ``warning: ...``; an
    operating-system error the checks could not foresee (a full disk) is one line, exit 1.
    Without it Python prints a traceback; typer reads the wrapped signature through
    ``functools.wraps``, so the options are those of ``command``. While it runs, the
    garbage collector waits for :data:`GC_YOUNG` new objects, not 700.
    """

    @functools.wraps(command)
    def run(*args: Any, **kwargs: Any) -> Any:
        _interrupt_note.clear()
        _signalled.clear()
        previous = signal.signal(signal.SIGINT, _on_sigint)
        thresholds = gc.get_threshold()
        gc.set_threshold(max(thresholds[0], GC_YOUNG), *thresholds[1:])
        try:
            with warnings.catch_warnings():
                warnings.showwarning = _show_warning
                value = command(*args, **kwargs)
            if _signalled.is_set():  # a Ctrl-C that Python swallowed on the way (see _on_sigint)
                raise KeyboardInterrupt
            return value
        except KeyboardInterrupt:
            fail(": ".join(["interrupted", *_interrupt_note]), code=INTERRUPTED)
        except OSError as error:
            # a disk that fills up while writing cannot be foreseen; the writes are atomic,
            # so nothing half-written stays behind, and the user gets one line, not a traceback
            where = f"{error.filename}: " if error.filename else ""
            fail(f"{where}cannot write or read: {error.strerror or error}", code=1)
        finally:
            signal.signal(signal.SIGINT, previous)
            _signalled.clear()  # outside a command no Ctrl-C is pending: a later call in-process runs
            gc.set_threshold(*thresholds)  # a command run in-process leaves the collector as it was

    return run  # type: ignore[return-value]


def check_suffix(out: pathlib.Path, suffixes: Sequence[str]) -> None:
    """:func:`fail` unless ``out`` ends in one of ``suffixes``: checked before any long work."""
    if out.suffix.lower() in suffixes:
        return
    if len(suffixes) <= 2:
        allowed = " or ".join(suffixes)
    else:
        allowed = f"one of {', '.join(suffixes)}"
    fail(f"out = {str(out)!r}: the extension must be {allowed}")


def claim_folder(out: pathlib.Path, *, inputs: Sequence[pathlib.Path | None], force: bool) -> None:
    """:func:`fail` unless the report folder ``out`` may be written: checked before any computation.

    The rule is :func:`siro._files.claim_folder`'s: a folder siro wrote, an empty one, or
    with ``force`` any folder, never a file, the working directory or an input's folder.
    """
    from siro._files import OutputError
    from siro._files import claim_folder as claim

    try:
        claim(out, inputs=inputs, force=force)
    except OutputError as error:
        fail(str(error))


def claim_files(*outs: pathlib.Path, inputs: Sequence[pathlib.Path | None]) -> None:
    """:func:`fail` unless every output file of ``outs`` may be written: checked before any computation.

    The rule is :func:`siro._files.claim_file`'s: an existing regular file is replaced,
    never a folder or one of ``inputs``; the folder must be writable.
    """
    from siro._files import OutputError, claim_file

    try:
        for out in outs:
            claim_file(out, inputs=inputs)
    except OutputError as error:
        fail(str(error))


def workers_or_all(workers: int | None) -> int:
    """The ``--workers`` value, every core this process may use when it was not given.

    Checked here for every command: the paper study would take 0 as 1 and a Dask
    cluster would start without workers.
    """
    from siro.sweeps.backends import default_workers

    if workers is None:
        return default_workers()
    if workers < 1:
        fail(f"workers = {workers!r}: must be a positive integer")
    return workers


def _robot_or_fail(loader: Callable[[Any], Any], path: pathlib.Path | None) -> Any:
    from siro.description import DescriptionError
    from siro.description.silo import load_silo as read_silo

    try:
        return loader(path)
    except DescriptionError as error:
        problem = str(error)
    # a silo file where the robot goes is the old order of siro plan: say what to use
    with contextlib.suppress(DescriptionError):
        if path is not None and read_silo(path):
            fail(f"{path} is a silo description, given where the robot goes: give the robot file (or none, "
                 f"for the built-in robot) and the silo as --silo {path}")
    fail(problem)


def load_robot(path: pathlib.Path | None) -> Robot:
    """The planar robot of ``path`` (``None``: the default); :func:`fail` on a bad file."""
    from siro.description import load_robot as read_robot

    return _robot_or_fail(read_robot, path)


def load_robot3d(path: pathlib.Path | None) -> tuple[Robot, Body3D]:
    """The planar robot and its 3-D body from ``path`` (``None``: the default); :func:`fail` on a bad file."""
    from siro.description.robot3d import load_robot3d as read_robot3d

    return _robot_or_fail(read_robot3d, path)


def load_silo(path: pathlib.Path | None) -> Silo:
    """The silo of ``path`` (``None``: the default); :func:`fail` on a bad file."""
    from siro.description import DescriptionError
    from siro.description.silo import load_silo as read_silo

    try:
        return read_silo(path)
    except DescriptionError as error:
        fail(str(error))


@contextlib.contextmanager
def progress_bars() -> Iterator[Callable[[str, int, int], None]]:
    """A rich display with one bar per stage: yields ``progress(stage, done, total)``.

    Each bar shows items done, the rate (items/s) and the ETA. Items already done when
    a stage is first reported (a resumed sweep) do not count in its rate. The display
    starts with the first report, so that a command that fails before any work prints
    its one error line and nothing else.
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
    display = Progress(*columns)
    try:
        def progress(stage: str, done: int, total: int) -> None:
            interrupted()
            if not tasks:
                display.start()
            if stage not in tasks:
                tasks[stage] = (display.add_task(stage, total=total, completed=done, rate=""), done)
                return
            task, first = tasks[stage]
            display.update(task, completed=done, total=total)
            elapsed = display.tasks[task].elapsed or 0.0
            if elapsed > 0:
                display.update(task, rate=f"{(done - first) / elapsed:.1f}/s")

        yield progress
    finally:
        if tasks:
            display.stop()
