"""Where the runs of a sweep execute: this process, local worker processes, or Dask.

A backend maps a module-level function over a list of items and yields
``(index, result)`` as each item finishes, in any order. The caller places results by
index, so what a sweep computes does not depend on the backend or on the number of
workers, only on the items.

* :class:`LocalProcesses`: a :class:`concurrent.futures.ProcessPoolExecutor`, or this
  process for one worker. The workers ignore Ctrl-C, so that only the parent handles
  it (and writes its partial result).
* :class:`DaskScheduler`: a Dask distributed scheduler, given by address, or a
  :class:`distributed.LocalCluster` started for the sweep (``address="local"``). Dask
  is an optional extra (``pip install 'siro[dask]'``), imported only here.

A worker that dies (killed, out of memory) raises :class:`WorkerLost` in the caller.

:func:`map_parallel` is the list-in, list-out form on local processes, for work that
is not a sweep (the paper study's time histories, Lyapunov exponents...).
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol, Self

__all__ = ["Backend", "DaskScheduler", "LocalProcesses", "MissingDependency", "Progress", "WorkerLost",
           "default_workers", "make_backend", "map_parallel"]

Progress = Callable[[int, int], None]
"""``progress(done, total)``, called as work finishes (in items, or in runs for a sweep)."""


class WorkerLost(RuntimeError):
    """A worker died before returning its result."""


class MissingDependency(RuntimeError):
    """An optional dependency that a backend needs is not installed (one-line message)."""


class Backend(Protocol):
    """What a sweep needs from where it runs."""

    workers: int

    def imap_unordered(self, function: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        """Yield ``(index, function(items[index]))`` as each finishes."""

    def describe(self) -> str:
        """One line for the user: where the runs execute."""


def _ignore_interrupt() -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalProcesses:
    """Worker processes on this machine (this process itself for one worker).

    Parameters
    ----------
    workers : int
        Number of processes, at least 1.
    """

    def __init__(self, workers: int = 1) -> None:
        if int(workers) != workers or workers < 1:
            raise ValueError(f"workers = {workers!r}: must be a positive integer")
        self.workers = int(workers)

    def describe(self) -> str:
        return "this process" if self.workers == 1 else f"{self.workers} local worker processes"

    def imap_unordered(self, function: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        if self.workers == 1 or len(items) <= 1:
            for index, item in enumerate(items):
                yield index, function(item)
            return
        pool = ProcessPoolExecutor(max_workers=min(self.workers, len(items)), initializer=_ignore_interrupt)
        try:
            pending = {pool.submit(function, item): index for index, item in enumerate(items)}
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                # the finished items first: a lost worker breaks the others, not these
                broken = [future for future in done if isinstance(future.exception(), BrokenProcessPool)]
                for future in done:
                    if future not in broken:
                        yield pending.pop(future), future.result()
                if broken:
                    raise WorkerLost(f"a worker process died ({broken[0].exception()})")
        finally:
            # On an interrupt or a lost worker: drop what has not started; what runs finishes.
            pool.shutdown(wait=True, cancel_futures=True)


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MissingDependency("the Dask backend needs dask: pip install 'siro[dask]'") from None
    return distributed


class DaskScheduler:
    """A Dask distributed scheduler: the same sweep on one machine or many.

    Parameters
    ----------
    address : str
        A scheduler address (``tcp://host:8786``), or ``"local"`` to start a
        :class:`distributed.LocalCluster` of ``workers`` single-threaded processes for
        the duration of the sweep.
    workers : int
        Workers of the local cluster (ignored for an address).

    Use it as a context manager; it closes the client (and the local cluster).
    """

    def __init__(self, address: str, workers: int = 1) -> None:
        distributed = _distributed()
        self._cluster = None
        if address == "local":
            self._cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                     dashboard_address=":0")
            self._client = distributed.Client(self._cluster)
        else:
            self._client = distributed.Client(address)
        self.address = address
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))

    def describe(self) -> str:
        where = "a local Dask cluster" if self._cluster is not None else f"the Dask scheduler at {self.address}"
        return f"{where} ({self.workers} workers)"

    def imap_unordered(self, function: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        distributed = _distributed()
        futures = [self._client.submit(function, item, pure=False) for item in items]
        index = {future.key: i for i, future in enumerate(futures)}
        try:
            for future in distributed.as_completed(futures):
                try:
                    result = future.result()
                except distributed.KilledWorker as error:
                    raise WorkerLost(f"a Dask worker died ({error})") from None
                yield index[future.key], result
        finally:
            self._client.cancel([future for future in futures if not future.done()])

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_backend(workers: int = 1, scheduler: str | None = None) -> LocalProcesses | DaskScheduler:
    """Local processes, or Dask when ``scheduler`` names an address or ``"local"``."""
    return LocalProcesses(workers) if scheduler is None else DaskScheduler(scheduler, workers)


def default_workers() -> int:
    """All the cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def map_parallel(function: Callable[[Any], Any], items: Sequence[Any], *, workers: int = 1,
                 progress: Progress | None = None) -> list[Any]:
    """``[function(item) for item in items]``, in ``workers`` processes, in order.

    The result does not depend on the number of workers: every item is computed the
    same way, only where it runs changes.
    """
    total = len(items)
    results: list[Any] = [None] * total
    finished = LocalProcesses(max(1, workers)).imap_unordered(function, items)
    for done, (index, result) in enumerate(finished, start=1):
        results[index] = result
        if progress is not None:
            progress(done, total)
    return results
