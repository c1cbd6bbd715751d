"""Run a SPEC: chunks of runs on a backend, into a result that survives interruption.

:func:`run_sweep` splits the runs not yet done into chunks, maps
:func:`siro.sweeps.grid.run_chunk` over them on a backend
(:mod:`siro.sweeps.backends`), places each chunk's results by run index, and writes
the result (:mod:`siro.sweeps.store`) every ``checkpoint_interval`` seconds
and at the end. On Ctrl-C or a lost worker it writes what is finished and re-raises,
so ``resume=True`` completes the file without redoing a finished run. One sweep at a
time writes a result (:class:`siro.sweeps.store.OutputLock`), and a new sweep leaves the
old result at ``out`` as it was until it has finished runs of its own to replace it with. The numbers of a
run depend only on the run, never on the chunking, the backend or the number of
workers, so a resumed or distributed sweep gives the same file as one uninterrupted
local run.
"""

from __future__ import annotations

import contextlib
import functools
import os
import time
from dataclasses import dataclass

import numpy as np

from siro.sweeps.backends import Backend, LocalProcesses, Progress
from siro.sweeps.grid import default_chunk_size, in_chunks, run_chunk
from siro.sweeps.output import OutputLock
from siro.sweeps.spec import SweepSpec
from siro.sweeps.store import SweepStore, SweepTable

__all__ = ["SweepOutcome", "chunk_size", "run_sweep"]


@dataclass(frozen=True)
class SweepOutcome:
    """How a sweep ended.

    Attributes
    ----------
    path : pathlib.Path
        The result.
    total, done, failed : int
        Runs in the sweep, finished (including earlier, resumed ones) and failed.
    resumed : int
        Runs that were already done in the file taken up.
    elapsed : float
        Seconds of this call.
    """

    path: os.PathLike
    total: int
    done: int
    failed: int
    resumed: int
    elapsed: float


def chunk_size(spec: SweepSpec, runs: int, workers: int) -> int:
    """Runs per chunk: the SPEC's, or :func:`siro.sweeps.grid.default_chunk_size`."""
    return spec.chunk_size or default_chunk_size(runs, workers)


def run_sweep(spec: SweepSpec, out: os.PathLike | str, *, backend: Backend | None = None, resume: bool = False,
              force: bool = False, progress: Progress | None = None) -> SweepOutcome:
    """Run every run of ``spec`` not yet in ``out`` and write the result.

    Parameters
    ----------
    spec : SweepSpec
    out : path
        ``RESULT.nc`` or ``RESULT.zarr``; replaced unless ``resume``.
    backend : Backend, optional
        Where the runs execute (default: this process).
    resume : bool
        Take up a partial (or complete) result of the same SPEC at ``out`` and run only
        what it lacks. Without a file at ``out`` the sweep starts from the beginning.
    force : bool
        Replace a file or folder at ``out`` that is not a siro sweep result.
    progress : callable, optional
        ``progress(done, total)`` in runs, after each chunk (and once at the start).

    Returns
    -------
    SweepOutcome

    Raises
    ------
    siro.sweeps.store.ResumeError
        If ``resume`` finds a file it cannot take up.
    siro.sweeps.store.OutputError
        If another sweep writes ``out``, or ``out`` is not a siro sweep result (without
        ``force``), or a folder where the result is a file or the reverse.
    KeyboardInterrupt, siro.sweeps.backends.WorkerLost
        After writing the partial result (if any run finished).
    """
    store = SweepStore(out, spec)
    with OutputLock(store.path):
        return _run_locked(spec, store, backend if backend is not None else LocalProcesses(1),
                           resume=resume, force=force, progress=progress)


def _run_locked(spec: SweepSpec, store: SweepStore, backend: Backend, *, resume: bool, force: bool,
                progress: Progress | None) -> SweepOutcome:
    started = time.perf_counter()
    ours = store.check_output(force=force)
    table, complete = store.read() if resume and ours else (SweepTable.empty(spec), False)
    resumed = table.done
    total = spec.n_runs
    if progress is not None:
        progress(resumed, total)
    if complete and resumed == total:
        return SweepOutcome(path=store.path, total=total, done=total, failed=table.failed, resumed=resumed,
                            elapsed=time.perf_counter() - started)
    todo = np.flatnonzero(~table.completed)
    size = chunk_size(spec, todo.size, backend.workers)
    chunks = [(indices, [spec.run_spec(int(i)) for i in indices]) for indices in in_chunks(todo, size)]
    task = functools.partial(run_chunk, spec.robot, spec.outputs)
    last_write = time.monotonic()
    try:
        with contextlib.closing(backend.imap_unordered(task, chunks)) as finished:
            for _, result in finished:
                if spec.outputs.trajectories:
                    store.write_part(result)
                table.record(result)
                if progress is not None:
                    progress(table.done, total)
                if time.monotonic() - last_write >= spec.checkpoint_interval:
                    store.write(table, complete=False)
                    last_write = time.monotonic()
    except BaseException:
        # the old result stays until this sweep has a run of its own to put in its place
        if table.done > resumed:
            store.write(table, complete=False)
        raise
    store.write(table, complete=True)
    return SweepOutcome(path=store.path, total=total, done=table.done, failed=table.failed, resumed=resumed,
                        elapsed=time.perf_counter() - started)
