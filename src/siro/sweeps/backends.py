"""Where the runs of a sweep execute: this process, local worker processes, or Dask.

A backend maps a module-level function over a list of items and yields
``(index, result)`` as each item finishes, in any order. The caller places results by
index, so what a sweep computes does not depend on the backend or on the number of
workers, only on the items.

* :class:`LocalProcesses`: a :class:`concurrent.futures.ProcessPoolExecutor`, or this
  process for one worker. The workers ignore Ctrl-C, so that only the parent handles
  it (and writes its partial result). On any way out but the end of the work (Ctrl-C,
  a second Ctrl-C, an exception, SIGTERM turned into one by the caller) the workers are
  killed at once and reaped: the runs they were doing would be dropped anyway, and
  waiting for them is what hung a parent interrupted twice. A worker also dies with its
  parent (Linux), so that not even SIGKILL of the parent leaves one running.
* :class:`DaskScheduler`: a Dask distributed scheduler, given by address, or a
  :class:`distributed.LocalCluster` started for the sweep (``address="local"``). Dask
  is an optional extra (``pip install 'siro[dask]'``), imported only here.

A worker that dies (killed, out of memory) raises :class:`WorkerLost` in the caller. A
scheduler that cannot be reached within :data:`CONNECT_TIMEOUT` seconds, or an address
that is not one, raises :class:`SchedulerError` (one line).

:func:`map_parallel` is the list-in, list-out form on local processes, for work that
is not a sweep (the paper study's time histories, Lyapunov exponents...).
"""

from __future__ import annotations

import asyncio
import contextlib
import ctypes
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol, Self

__all__ = ["CONNECT_TIMEOUT", "Backend", "DaskScheduler", "LocalProcesses", "MissingDependency", "Progress",
           "SchedulerError", "WorkerLost", "default_workers", "make_backend", "map_parallel"]

#: Seconds to reach a Dask scheduler before giving up.
CONNECT_TIMEOUT = 5.0

#: Seconds a killed worker has to be reaped before the next signal (SIGKILL after SIGTERM).
_REAP_TIMEOUT = 1.0

Progress = Callable[[int, int], None]
"""``progress(done, total)``, called as work finishes (in items, or in runs for a sweep)."""


class WorkerLost(RuntimeError):
    """A worker died before returning its result."""


class MissingDependency(RuntimeError):
    """An optional dependency that a backend needs is not installed (one-line message)."""


class SchedulerError(RuntimeError):
    """A Dask scheduler address that is not one, or a scheduler that does not answer (one-line message)."""


class Backend(Protocol):
    """What a sweep needs from where it runs."""

    workers: int

    def imap_unordered(self, function: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        """Yield ``(index, function(items[index]))`` as each finishes."""

    def describe(self) -> str:
        """One line for the user: where the runs execute."""


_PR_SET_PDEATHSIG = 1


def _ignore_interrupt() -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle; the worker dies with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def _kill_workers(pool: ProcessPoolExecutor) -> None:
    """Stop every worker of ``pool`` now and reap it: SIGTERM, then SIGKILL for one that lingers.

    ``ProcessPoolExecutor`` has no public way to do this before Python 3.14
    (``terminate_workers``), so its process table is read here, the one private name used.
    """
    processes = list((getattr(pool, "_processes", None) or {}).values())
    with _signals_deferred():  # a second Ctrl-C waits until every worker is gone, then counts
        for process in processes:
            with contextlib.suppress(OSError, ValueError, AttributeError):
                process.terminate()
        for process in processes:
            with contextlib.suppress(OSError, ValueError, AttributeError, AssertionError):
                process.join(_REAP_TIMEOUT)
                if process.is_alive():
                    process.kill()
                    process.join(_REAP_TIMEOUT)
        # its manager thread sees the workers gone and ends; joined here, it cannot hold up the exit
        pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while the block runs, then deliver the first one held.

    Handlers can only be set in the main thread; elsewhere the block runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    previous = {number: signal.signal(number, lambda number, _: held.append(number))
                for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        if held:
            signal.raise_signal(held[0])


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
        finished = False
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
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:
                # an interrupt, an exception, the caller closing early: what runs is dropped, so stop it now
                _kill_workers(pool)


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
            self._client = _connect(distributed, address)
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


def _connect(distributed: Any, address: str) -> Any:
    """A client of the scheduler at ``address``, or :class:`SchedulerError` within :data:`CONNECT_TIMEOUT` s."""
    where = f"scheduler = {address!r}"
    try:
        # the address parses before any connection: "nonsense", "tcp://host:notaport"
        _, port = distributed.comm.get_address_host_port(distributed.comm.resolve_address(address))
    except Exception as error:  # noqa: BLE001 - distributed raises ValueError, TypeError or its own for a bad address
        raise SchedulerError(f"{where}: not a scheduler address ({' '.join(str(error).split())}); "
                             "give tcp://host:port or local") from None
    if not port:
        raise SchedulerError(f"{where}: not a scheduler address (no port); give tcp://host:port or local")
    try:
        # Client's own timeout covers the connection, not a server that accepts and stays silent
        asyncio.run(asyncio.wait_for(_identity(distributed, address), CONNECT_TIMEOUT))
        return distributed.Client(address, timeout=CONNECT_TIMEOUT)
    except Exception as error:  # noqa: BLE001 - refused, timed out, not a Dask scheduler at the other end
        reason = " ".join(str(error).split()) or type(error).__name__
        raise SchedulerError(f"{where}: no Dask scheduler answered within {CONNECT_TIMEOUT:g} s "
                             f"({reason[:200]})") from None


async def _identity(distributed: Any, address: str) -> Any:
    """The scheduler's answer to ``identity``: what proves a Dask scheduler listens at ``address``."""
    comm = await distributed.comm.connect(address, timeout=CONNECT_TIMEOUT)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        await comm.close()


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
