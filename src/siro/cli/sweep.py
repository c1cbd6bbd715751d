"""``siro sweep SPEC.toml --out RESULT.nc``: many runs, with progress, resume and Dask.

Exit codes: 0 done; 2 bad input (a SPEC that breaks a rule or is too large, an output
it may not replace or cannot take up, another sweep writing it, a scheduler that does
not answer, a missing optional dependency), with one line naming the key, the value and
the rule, and no output file written; 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM), 1 a worker lost: in these the finished runs are in a valid partial file that
``--resume`` completes, the workers are gone, and an old result is kept when no run had
finished yet.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import pathlib
import signal
import threading
import time
from collections.abc import Iterator
from typing import Annotated

import typer

from siro.cli.common import (
    ForceOption,
    WorkersOption,
    fail,
    on_interrupt,
    out_option,
    progress_bars,
    workers_or_all,
)

#: Exit code of a sweep stopped by SIGTERM (128 + SIGTERM, as a shell reports it).
TERMINATED = 143


class _Terminated(Exception):
    """SIGTERM, raised in the main thread so that the sweep unwinds as on Ctrl-C."""


@contextlib.contextmanager
def _sigterm_unwinds() -> Iterator[None]:
    def terminate(number: int, frame: object) -> None:
        raise _Terminated

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


#: Seconds after a Ctrl-C or SIGTERM during which a further Ctrl-C is absorbed: the workers are
#: gone and the partial result written, so one landing while Python exits would only turn exit
#: code 130 into a death by SIGINT.
EXIT_WINDOW = 2.0
_absorbing_at_exit: list[bool] = []


def _absorb_interrupts(seconds: float) -> None:
    """Ignore Ctrl-C for ``seconds``, then let it raise again, and ignore it while Python exits.

    A Python handler until the exit (not inherited by the processes a test starts after an
    interrupted sweep run in-process); at the exit, once the atexit handlers run, SIG_IGN,
    because Python resets its own handlers to the default while it tears its modules down
    (half a second with numba and netCDF loaded), where a Ctrl-C would kill it.
    """
    if threading.current_thread() is not threading.main_thread():
        return
    if not _absorbing_at_exit:
        atexit.register(signal.signal, signal.SIGINT, signal.SIG_IGN)
        _absorbing_at_exit.append(True)
    until = time.monotonic() + seconds

    def absorb(number: int, frame: object) -> None:
        if time.monotonic() > until:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, absorb)


def _identity(path: pathlib.Path) -> tuple[int, int] | None:
    """What changes when a result is written (an atomic write renames a new file in)."""
    try:
        status = os.stat(path)
    except OSError:
        return None
    return status.st_ino, status.st_mtime_ns


def _workers(count: int, runs: int, scheduler: str | None) -> int:
    """``--workers`` capped at the runs; a warning above the cores (the number is the user's to choose)."""
    from siro.sweeps.backends import default_workers

    if scheduler is not None and scheduler != "local":
        return count
    used = min(count, max(1, runs))
    cores = default_workers()
    if used > cores:
        typer.echo(f"warning: --workers {count} > {cores} cores: using {used} processes on {cores} cores "
                   "slows the sweep", err=True)
    return used


def command(
    spec_path: Annotated[pathlib.Path, typer.Argument(metavar="SPEC.toml", help="The sweep specification.")],
    out: Annotated[pathlib.Path, out_option("Result: .nc (netCDF) or .zarr.")],
    workers: WorkersOption = None,
    scheduler: Annotated[str | None, typer.Option(
        help="Dask scheduler address (tcp://host:8786), or 'local' for a LocalCluster of --workers processes.",
        show_default=False)] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Complete a partial RESULT of the same SPEC.")] = False,
    force: ForceOption = False,
) -> None:
    """Run a sweep of initial conditions and robot keys; write the metrics of every run."""
    from siro.sweeps.backends import (
        MissingDependency,
        SchedulerError,
        WorkerLost,
        make_backend,
    )
    from siro.sweeps.output import OutputError
    from siro.sweeps.runner import run_sweep
    from siro.sweeps.spec import SpecError, load_spec
    from siro.sweeps.store import ResumeError, SweepStore

    count = workers_or_all(workers)
    try:
        spec = load_spec(spec_path)
    except SpecError as error:
        fail(f"{spec_path}: {error}" if not str(error).startswith(str(spec_path)) else str(error))
    try:
        store = SweepStore(out, spec)  # the output's extension and format
        store.check_output(force=force)  # before any work: what is there may be replaced
    except ValueError as error:
        fail(str(error))
    count = _workers(count, spec.n_runs, scheduler)
    try:
        backend = make_backend(count, scheduler)
    except (MissingDependency, SchedulerError) as error:
        fail(str(error))
    except OSError as error:
        fail(f"scheduler = {scheduler!r}: cannot connect ({error})")
    said: list[str] = []

    def start() -> None:
        """Say what runs, once the output is locked and what it holds taken up (a refusal comes alone)."""
        said.append(f"{spec.n_runs} runs over {' x '.join(spec.dims)} {spec.shape} on {backend.describe()}, "
                    "each chunk in one call of the compiled batch engine")
        typer.echo(said[-1])
        if stale := store.stale_parts():
            typer.echo(f"{store.parts} holds {len(stale)} trajectory part(s) of another SPEC or damaged: "
                       "they are not used, and are removed when this sweep writes its result")

    def progress(done: int, total: int) -> None:
        if not said:
            start()
        bars("sweep", done, total)

    before = _identity(out)
    left = f"the finished runs are in {out}; complete it with --resume"
    try:
        with contextlib.ExitStack() as stack:
            stack.enter_context(_sigterm_unwinds())
            if hasattr(backend, "close"):
                stack.callback(backend.close)
            bars = stack.enter_context(progress_bars())
            outcome = run_sweep(spec, out, backend=backend, resume=resume, force=force, progress=progress)
    except (ResumeError, OutputError) as error:
        fail(str(error))
    except WorkerLost as error:
        fail(f"{error}: the finished runs are in {out}; complete it with --resume", code=1)
    except (KeyboardInterrupt, _Terminated) as error:
        _absorb_interrupts(EXIT_WINDOW)
        if _identity(out) == before:
            left = f"no run had finished: {out} is as it was" if before else f"no run had finished: {out} not written"
        if isinstance(error, _Terminated):
            fail(f"terminated: {left}", code=TERMINATED)
        on_interrupt(left)
        raise
    failed = f", {outcome.failed} failed (see the error variable)" if outcome.failed else ""
    taken = f" ({outcome.resumed} of them already in the file)" if outcome.resumed else ""
    typer.echo(f"wrote {outcome.path}: {outcome.done} runs{failed}{taken} in {outcome.elapsed:.1f} s")
