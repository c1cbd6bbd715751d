"""``siro sweep SPEC.toml --out RESULT.nc``: many runs, with progress, resume and Dask.

Exit codes: 0 done; 2 bad input (a SPEC that breaks a rule, an output it cannot take
up, a missing optional dependency), with one line naming the key, the value and the
rule, and no output file written; 130 interrupted (Ctrl-C), 1 a worker lost: in both
the finished runs are in a valid partial file that ``--resume`` completes.
"""

from __future__ import annotations

import contextlib
import functools
import pathlib
from typing import Annotated

import typer

from siro.cli.common import (
    WorkersOption,
    fail,
    on_interrupt,
    out_option,
    progress_bars,
    workers_or_all,
)


def command(
    spec_path: Annotated[pathlib.Path, typer.Argument(metavar="SPEC.toml", help="The sweep specification.")],
    out: Annotated[pathlib.Path, out_option("Result: .nc (netCDF) or .zarr.")],
    workers: WorkersOption = None,
    scheduler: Annotated[str | None, typer.Option(
        help="Dask scheduler address (tcp://host:8786), or 'local' for a LocalCluster of --workers processes.",
        show_default=False)] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Complete a partial RESULT of the same SPEC.")] = False,
) -> None:
    """Run a sweep of initial conditions and robot keys; write the metrics of every run."""
    from siro.sweeps.backends import MissingDependency, WorkerLost, make_backend
    from siro.sweeps.runner import run_sweep
    from siro.sweeps.spec import SpecError, load_spec
    from siro.sweeps.store import ResumeError, SweepStore

    count = workers_or_all(workers)
    try:
        spec = load_spec(spec_path)
    except SpecError as error:
        fail(f"{spec_path}: {error}" if not str(error).startswith(str(spec_path)) else str(error))
    try:
        SweepStore(out, spec)  # the output's extension and format
    except ValueError as error:
        fail(str(error))
    try:
        backend = make_backend(count, scheduler)
    except MissingDependency as error:
        fail(str(error))
    except OSError as error:
        fail(f"scheduler = {scheduler!r}: cannot connect ({error})")
    typer.echo(f"{spec.n_runs} runs over {' x '.join(spec.dims)} {spec.shape} on {backend.describe()}")
    on_interrupt(f"the finished runs are in {out}; complete it with --resume")
    try:
        with contextlib.ExitStack() as stack:
            if hasattr(backend, "close"):
                stack.callback(backend.close)
            progress = functools.partial(stack.enter_context(progress_bars()), "sweep")
            outcome = run_sweep(spec, out, backend=backend, resume=resume, progress=progress)
    except ResumeError as error:
        fail(str(error))
    except WorkerLost as error:
        fail(f"{error}: the finished runs are in {out}; complete it with --resume", code=1)
    failed = f", {outcome.failed} failed (see the error variable)" if outcome.failed else ""
    taken = f" ({outcome.resumed} of them already in the file)" if outcome.resumed else ""
    typer.echo(f"wrote {outcome.path}: {outcome.done} runs{failed}{taken} in {outcome.elapsed:.1f} s")
