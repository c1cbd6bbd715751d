"""The safety of a sweep's output: one writer at a time, and only a siro result replaced.

:class:`OutputLock` lets one sweep at a time write a result: ``RESULT.nc.lock``, created
with O_EXCL, holds the writer's pid; a lock whose process is gone is taken over.
:func:`check_output` says whether what is at ``--out`` may be replaced: nothing, a siro
sweep result (its ``title`` and ``spec_digest`` attributes, read from the header only)
or, with ``force``, anything of the right kind, never a folder by a file or the reverse.
"""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import time
from typing import Self

__all__ = ["TITLE", "OutputError", "OutputLock", "check_output", "is_sweep_result", "trajectory_shape"]

#: The ``title`` attribute that marks a file as a siro sweep result.
TITLE = "siro sweep"


class OutputError(ValueError):
    """An output the sweep may not write: another sweep writes it, siro did not write it, or it cannot be written."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    return True


class OutputLock:
    """An exclusive lock on a result: ``RESULT.nc.lock``, created with O_EXCL, holding the writer's pid.

    A lock whose pid no longer runs (a sweep killed with SIGKILL, a machine restarted) is
    stale and taken over. Use it as a context manager; it removes its file on exit.

    Raises
    ------
    OutputError
        If a live process holds the lock, or the lock cannot be created (one line).
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.target = pathlib.Path(path)
        self.path = self.target.with_name(self.target.name + ".lock")
        self._held = False

    def acquire(self) -> None:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise OutputError(f"out = {str(self.target)!r}: cannot be written ({error.strerror})") from None
        for _ in range(2):  # the second try after taking over a stale lock
            try:
                handle = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._holder()
                if holder is not None and holder != os.getpid() and _pid_alive(holder):
                    raise OutputError(f"another sweep is writing {self.target} (pid {holder})") from None
                if holder is None and self._age() < 2.0:  # its writer is still writing the pid
                    raise OutputError(f"another sweep is writing {self.target} (it is starting)") from None
                with contextlib.suppress(FileNotFoundError):
                    self.path.unlink()  # stale: its writer is gone
                continue
            except OSError as error:
                raise OutputError(f"out = {str(self.target)!r}: cannot be written ({error.strerror})") from None
            with os.fdopen(handle, "w") as file:
                file.write(f"{os.getpid()}\n")
            self._held = True
            return
        raise OutputError(f"another sweep is writing {self.target} (it took the lock as this one started)")

    def _holder(self) -> int | None:
        try:
            return int(self.path.read_text().strip())
        except (OSError, ValueError):
            return None  # unreadable or half-written: treated as stale

    def _age(self) -> float:
        try:
            return time.time() - self.path.stat().st_mtime
        except OSError:
            return float("inf")

    def release(self) -> None:
        if self._held and self._holder() == os.getpid():
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
        self._held = False

    def __enter__(self) -> Self:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def check_output(path: pathlib.Path, *, zarr: bool, force: bool = False) -> bool:
    """Whether ``path`` holds a siro sweep result that may be replaced or resumed (False: nothing there).

    Parameters
    ----------
    path : path
        ``RESULT.nc`` or ``RESULT.zarr``.
    zarr : bool
        The result is a Zarr folder (else a netCDF file).
    force : bool
        Replace an output siro did not write (never a folder by a file or the reverse).

    Raises
    ------
    OutputError
        If ``path`` is a folder where the result is a file (``.nc``) or the reverse
        (``.zarr``), or exists and is not a siro sweep result and ``force`` is not given.
    """
    if not os.path.lexists(path):
        return False
    name = str(path)
    if zarr and not path.is_dir():
        raise OutputError(f"out = {name!r}: is a file and a .zarr result is a folder; choose another name")
    if not zarr and (path.is_dir() or not path.is_file()):
        raise OutputError(f"out = {name!r}: is a folder and a .nc result is a file; choose another name")
    if is_sweep_result(path, zarr):
        return True
    if force or (zarr and not any(path.iterdir())):
        return False
    raise OutputError(f"out = {name!r}: exists and is not a siro sweep result; choose another name "
                      "or replace it with --force")


def is_sweep_result(path: pathlib.Path, zarr: bool) -> bool:
    """Whether ``path`` was written by a sweep: its ``title`` and a ``spec_digest``, read from the header only."""
    try:
        if zarr:
            attributes = json.loads((path / ".zattrs").read_text())
        else:
            import netCDF4

            with netCDF4.Dataset(path, "r") as handle:
                attributes = {name: handle.getncattr(name) for name in handle.ncattrs()}
    except Exception:  # noqa: BLE001 - unreadable, not netCDF, not Zarr: not ours
        return False
    return attributes.get("title") == TITLE and "spec_digest" in attributes


def trajectory_shape(path: pathlib.Path, *, zarr: bool) -> tuple[int, ...] | None:
    """The shape of the ``trajectory`` variable in a result, None without one (its values are not read)."""
    if zarr:
        try:
            return tuple(json.loads((path / "trajectory" / ".zarray").read_text())["shape"])
        except FileNotFoundError:
            return None
    import netCDF4

    with netCDF4.Dataset(path, "r") as handle:
        return tuple(handle.variables["trajectory"].shape) if "trajectory" in handle.variables else None
