"""Outputs: what a command may replace, and atomic writes so a reader never sees half of one.

Two kinds of output, one rule each, checked before any computation so that a refused
output costs nothing and an accepted one cannot fail after minutes of work:

* A **report folder** (:func:`claim_folder`, written by :func:`atomic_folder`) carries a
  marker file, :data:`MARKER`, that says which command wrote it. An existing folder is
  replaced only when it has the marker or is empty; any other folder only with
  ``force``. Never, not even with ``force``: a plain file by a folder, the working
  directory or a folder that contains it, a folder that contains one of the command's
  inputs.
* A **single file** (:func:`claim_file`, written by :func:`atomic_path`) replaces an
  existing regular file, since running a command again is normal; never a folder or
  anything that is not a regular file (``/dev/null``), never one of the command's inputs.

For both, the folder it goes in must exist and be writable or be creatable, and the
names must fit the file system with the temporary name siro writes beside them.
Whatever breaks the rule raises :class:`OutputError`, whose message is one line.
"""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import shutil
import socket
import tempfile
from collections.abc import Iterable, Iterator

#: The file in every folder :func:`atomic_folder` builds: JSON naming the command that wrote it.
MARKER = ".siro-report"

# The temporary names beside a target are the longest the helpers below make:
# ".NAME.XXXXXXXX.tmp" (mkstemp) and ".NAME.old-PID" (pid below 2**22): at most 14 more.
_TEMPORARY_EXTRA = 14

#: The input files of a command; ``None`` (a built-in description) is skipped.
Inputs = Iterable[str | os.PathLike | None]


class OutputError(ValueError):
    """An output that must not be written there; the message is one line for the user."""


def _umask() -> int:
    """The process's file-creation mask (reading it means setting it, so set it back)."""
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _refuse(target: pathlib.Path, reason: str) -> OutputError:
    return OutputError(f"out = {str(target)!r}: {reason}")


def _within(inner: pathlib.Path, outer: pathlib.Path) -> bool:
    """Whether ``inner`` is ``outer`` or lies inside it (both resolved)."""
    return inner == outer or outer in inner.parents


def _resolve(target: pathlib.Path) -> pathlib.Path:
    """``target`` resolved, so that "..", "../here" and a link all name the folder they reach."""
    try:
        return target.resolve()
    except (OSError, RuntimeError) as error:  # a loop of links: RuntimeError before Python 3.13
        raise _refuse(target, f"cannot be resolved ({error})") from None


def _resolved_inputs(inputs: Inputs) -> list[tuple[str, pathlib.Path]]:
    return [(str(path), pathlib.Path(path).resolve()) for path in inputs if path is not None]


def _check_writable(target: pathlib.Path) -> None:
    """Raise unless ``target`` can be created in its folder, by a probe beside it.

    ``os.access`` is no test: it says yes to root everywhere, also in ``/proc`` and on a
    read-only mount. So the nearest folder that exists is tried for real, with a probe
    folder removed at once; the folders still missing below it are created later, by
    the writer, and only their names' lengths are checked here.
    """
    # walked up as the user wrote it, so that a message names their path; "." always exists
    existing = target.parent
    missing = [target.name]
    while not os.path.lexists(existing):
        missing.append(existing.name)
        existing = existing.parent
    if not existing.is_dir():
        raise _refuse(target, f"{str(existing)!r} is a file, not a folder")
    try:
        name_max = os.pathconf(existing, "PC_NAME_MAX")
        path_max = os.pathconf(existing, "PC_PATH_MAX")
    except (OSError, ValueError):  # a file system that does not say: POSIX's usual limits
        name_max, path_max = 255, 4096
    for name in missing:
        if len(os.fsencode(name)) + _TEMPORARY_EXTRA > name_max:
            raise _refuse(target, f"a name of {len(os.fsencode(name))} bytes is too long here "
                                  f"(at most {name_max - _TEMPORARY_EXTRA}: siro writes through a longer "
                                  "temporary name)")
    if len(os.fsencode(os.path.abspath(target))) + _TEMPORARY_EXTRA > path_max:
        raise _refuse(target, f"the path is too long here (at most {path_max - _TEMPORARY_EXTRA} bytes)")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".siro-probe-", dir=existing))
    except OSError as error:
        raise _refuse(target, f"cannot write in {str(existing)!r} ({error.strerror or error})") from None


def claim_folder(target: str | os.PathLike[str], *, inputs: Inputs = (), force: bool = False) -> None:
    """Check that a report folder may be written at ``target``, before computing it.

    Parameters
    ----------
    target : path-like
        The folder to create or replace.
    inputs : iterable of path-like or None
        The command's input files (``None`` entries, a default description, are
        skipped): a folder that holds one is never replaced.
    force : bool
        Replace a non-empty folder without :data:`MARKER` too.

    Raises
    ------
    OutputError
        ``target`` is a file (never replaced by a folder); is the working directory
        or contains it; contains an input; is a non-empty folder siro did not write
        and ``force`` is false; or cannot be created (see :func:`claim_file`).
    """
    target = pathlib.Path(target)
    if os.path.lexists(target) and not target.is_dir():
        raise _refuse(target, "a file, not a folder; a report folder never replaces a file")
    resolved = _resolve(target)
    if _within(pathlib.Path.cwd().resolve(), resolved):
        raise _refuse(target, "the working directory or a folder that contains it; choose a new folder")
    for name, path in _resolved_inputs(inputs):
        if _within(path, resolved):
            raise _refuse(target, f"holds the input {name!r}; choose a new folder")
    if target.is_dir():
        siro_wrote_it = (target / MARKER).is_file()
        try:
            empty = not any(target.iterdir())
        except OSError as error:
            raise _refuse(target, f"cannot read the folder ({error.strerror or error})") from None
        if not (siro_wrote_it or force or empty):
            raise _refuse(target, f"a folder siro did not write (no {MARKER}); choose a new folder or add --force "
                                  "(which replaces it and all it holds)")
        added = _files_added(target) if siro_wrote_it and not force else []
        if added:
            shown = ", ".join(added[:3]) + (f" and {len(added) - 3} more" if len(added) > 3 else "")
            raise _refuse(target, f"holds files siro did not write ({shown}); move them, choose a new folder or "
                                  "add --force (which replaces it and all it holds)")
        # an existing folder is swapped out beside itself: its parent must take new names
        _check_writable(target)
        return
    _check_writable(target)


def claim_file(target: str | os.PathLike[str], *, inputs: Inputs = ()) -> None:
    """Check that a single output file may be written at ``target``, before computing it.

    An existing regular file is replaced (running a command again is normal); the
    extension is the command's to check.

    Parameters
    ----------
    target : path-like
        The file to create or replace.
    inputs : iterable of path-like or None
        The command's input files, compared by resolved path (``None`` entries are
        skipped): an output never replaces an input.

    Raises
    ------
    OutputError
        ``target`` is a folder or not a regular file; is an input; or cannot be
        created: a path under a file, a folder that cannot be written (``/proc``, a
        read-only mount), a name too long for the file system.
    """
    target = pathlib.Path(target)
    if target.is_dir():
        raise _refuse(target, "a folder; a file never replaces a folder")
    if os.path.lexists(target) and not target.is_file():
        raise _refuse(target, "not a regular file")
    resolved = _resolve(target)
    for name, path in _resolved_inputs(inputs):
        if path == resolved:
            raise _refuse(target, f"is the input {name!r}; choose another file")
    _check_writable(target)


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[pathlib.Path]:
    """Yield a temporary path beside ``target``; rename it over ``target`` on success.

    On any exception the temporary file is removed and ``target`` is left as it was.
    """
    target = pathlib.Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.close(handle)
    temporary = pathlib.Path(name)
    # mkstemp makes the file private (0600); give it the permissions a plain open() would
    os.chmod(temporary, 0o666 & ~_umask())
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


def write_text_atomic(target: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``target`` atomically."""
    with atomic_path(target) as temporary:
        temporary.write_text(text)


def _marker(command: str, files: list[str] | None = None) -> str:
    record: dict[str, object] = {"written_by": command, "host": socket.gethostname(), "pid": os.getpid()}
    if files is not None:
        record["files"] = files
    return json.dumps(record)


def _contents(folder: pathlib.Path) -> list[str]:
    """Every file under ``folder`` but the marker, as sorted relative POSIX paths."""
    return sorted(path.relative_to(folder).as_posix() for path in folder.rglob("*")
                  if not path.is_dir() and path.name != MARKER)


def _files_added(folder: pathlib.Path) -> list[str]:
    """The files of a report folder that its marker does not list (the user's own).

    A marker without a list (an older siro's) vouches for everything.
    """
    try:
        listed = json.loads((folder / MARKER).read_text()).get("files")
    except (OSError, ValueError, AttributeError):
        return []
    if not isinstance(listed, list):
        return []
    return [name for name in _contents(folder) if name not in set(listed)]


def _is_running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def _abandoned(folder: pathlib.Path) -> bool:
    """Whether ``folder`` is a staging or retired folder of a siro run that is gone.

    It must carry :data:`MARKER` from this host with a process id that no longer runs;
    anything else, a live run's staging folder among them, is left alone.
    """
    try:
        record = json.loads((folder / MARKER).read_text())
        host, pid = record["host"], int(record["pid"])
    except (OSError, ValueError, KeyError, TypeError):
        return False
    return host == socket.gethostname() and pid != os.getpid() and not _is_running(pid)


def _clean_leftovers(target: pathlib.Path) -> None:
    """Remove the hidden ``.NAME.*`` folders that killed runs to ``target`` left behind."""
    with contextlib.suppress(OSError):
        for folder in target.parent.iterdir():
            if (folder.name.startswith(f".{target.name}.") and folder.is_dir() and not folder.is_symlink()
                    and _abandoned(folder)):
                shutil.rmtree(folder, ignore_errors=True)


@contextlib.contextmanager
def atomic_folder(target: str | os.PathLike, *, command: str = "siro") -> Iterator[pathlib.Path]:
    """Yield an empty folder beside ``target``; swap it in for ``target`` on success.

    A report folder is built here and appears whole or not at all: on any exception
    the staging folder is removed and ``target`` is left as it was. An existing
    ``target`` is replaced by two renames, so the old folder survives until the new
    one is in place. The staging folder holds :data:`MARKER` (naming ``command``)
    from the start, so the folder is recognised as siro's when it is replaced later
    and the staging folder of a killed run is recognised and removed by the next run
    to the same ``target``.

    The rules that hold even with ``--force`` are checked here again (the computation
    before may have taken minutes); whether a non-empty folder without the marker may
    be replaced is the caller's :func:`claim_folder`.
    """
    target = pathlib.Path(target)
    claim_folder(target, force=True)
    _clean_leftovers(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = pathlib.Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    staging.chmod(0o777 & ~_umask())  # mkdtemp's folder is private; the report is not
    try:
        (staging / MARKER).write_text(_marker(command))
        yield staging
        # the marker lists what siro wrote, so a later run can tell the user's files from it
        (staging / MARKER).write_text(_marker(command, _contents(staging)))
        if os.path.lexists(target):
            retired = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, retired)
            os.replace(staging, target)
            if retired.is_symlink():  # a link to a folder is replaced, never what it points to
                retired.unlink()
            else:
                shutil.rmtree(retired, ignore_errors=True)
        else:
            os.replace(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
