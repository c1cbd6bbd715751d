"""Keep numba's on-disk cache in step with the source of every compiled function.

numba invalidates a cached function only when its own file changes, not when a
function it calls (in another module) does: after an edit to the model or the engine,
a caller's stale cache would still run the old code. So siro keys its cache folder by a
hash of all the modules that hold compiled code; any edit starts a fresh folder.
Imported before any of them; a user's own ``NUMBA_CACHE_DIR`` is respected.

A fresh folder costs minutes of compilation. When the package carries the compiled
entry points for exactly this source, numba version, Python and platform (an archive
in ``_compiled/``, written by :func:`write_archive`), the folder is seeded from it
instead and numba compiles for a generic CPU of the architecture, the CPU the
archive was built for: numba keys each cache entry by the CPU name.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import os
import pathlib
import platform
import sys
import zipfile
from collections.abc import Iterable
from typing import Any

_PACKAGE = pathlib.Path(__file__).parent
#: Every module with numba-compiled functions, and what they call or read as constants.
COMPILED_SOURCES = (
    "model/generated/rigid_body.py",
    "model/generated/paper_eq6.py",
    "model/generated/actuated.py",
    "model/equations.py",
    "model/actuation.py",
    "model/contact_points.py",
    "simulation/dop853_tableau.py",
    "simulation/dop853.py",
    "simulation/metric_layout.py",
    "simulation/engine/records.py",
    "simulation/engine/drive.py",
    "simulation/engine/hook.py",
    "simulation/engine/controller.py",
    "simulation/engine/dynamics.py",
    "simulation/engine/isolation.py",
    "simulation/engine/events.py",
    "simulation/engine/rigid.py",
    "simulation/engine/compliant.py",
    "simulation/engine/wall.py",
    "simulation/engine/wall_events.py",
    "simulation/engine/reduction.py",
    "simulation/engine/stepping.py",
    "simulation/engine/loop.py",
    "simulation/batch.py",
    "simulation/result.py",
)
#: Where the package keeps its archives of compiled entry points.
SHIPPED = _PACKAGE / "_compiled"
#: The CPU an archive is compiled for: any CPU of its architecture runs its code.
SHIPPED_CPU = "generic"


@functools.cache
def source_digest() -> str:
    """Hash of the compiled modules' source text (16 hex digits), as this process imported them."""
    digest = hashlib.sha256()
    for name in COMPILED_SOURCES:
        digest.update((_PACKAGE / name).read_bytes())
    return digest.hexdigest()[:16]


def archive_path() -> pathlib.Path:
    """The archive that would serve this source, numba version, Python and platform."""
    import numba

    python = f"py{sys.version_info.major}{sys.version_info.minor}"
    return SHIPPED / f"{source_digest()}-numba{numba.__version__}-{python}-{sys.platform}-{platform.machine()}.zip"


def cache_folder(shipped: bool = False) -> pathlib.Path:
    """``$XDG_CACHE_HOME/siro/numba/<digest>`` (``~/.cache`` by default), ``<digest>-generic``
    when it runs the shipped archive's CPU."""
    base = pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache")
    return base / "siro" / "numba" / (source_digest() + (f"-{SHIPPED_CPU}" if shipped else ""))


def seed(folder: pathlib.Path, archive: pathlib.Path) -> None:
    """Unpack ``archive`` into numba's cache ``folder``, once; files already there are kept.

    numba files a module's entries under a folder named after the absolute path of the
    module's directory, so the archive holds them by their directory inside the
    package and each one is put where numba looks for it on this install.
    """
    from numba.core.caching import _CacheLocator

    marker = folder / ".seeded"
    if marker.exists():
        return
    try:
        with zipfile.ZipFile(archive) as members:
            # the data files before the indexes that name them: a process that reads
            # an index while another seeds finds its data there
            for member in sorted(members.namelist(), key=lambda name: name.endswith(".nbi")):
                directory, name = member.rsplit("/", 1)
                target = folder / _CacheLocator.get_suitable_cache_subpath(str(_PACKAGE / directory / name)) / name
                if target.exists():
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                # another process may seed at the same time: each file appears whole
                partial = target.with_name(f"{name}.{os.getpid()}.partial")
                partial.write_bytes(members.read(member))
                os.replace(partial, target)
        marker.touch()
    except (OSError, zipfile.BadZipFile):
        pass  # numba compiles what it does not find


def write_archive(dispatchers: Iterable[Any], archive: pathlib.Path) -> list[str]:
    """Write the cache files of ``dispatchers`` (compiled with ``cache=True``) to ``archive``.

    Only the functions called from Python need to be there: a cached function's code
    holds every compiled function it calls. Returns the archive's member names.
    """
    names = []
    with zipfile.ZipFile(archive, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as out:
        for dispatcher in dispatchers:
            cache = dispatcher._cache
            directory = pathlib.Path(inspect.getfile(dispatcher.py_func)).parent.relative_to(_PACKAGE).as_posix()
            for path in sorted(pathlib.Path(cache.cache_path).glob(cache._impl.filename_base + ".*")):
                names.append(f"{directory}/{path.name}")
                out.write(path, names[-1])
    return names


def configure() -> None:
    """Point numba's cache at :func:`cache_folder` unless the user chose one; seed it from
    the shipped archive when one fits."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    from numba.core import config

    archive = archive_path()
    shipped = archive.is_file() and os.environ.get("NUMBA_CPU_NAME", SHIPPED_CPU) == SHIPPED_CPU
    folder = cache_folder(shipped)
    if shipped:
        # numba rereads its NUMBA_ variables before each compilation, and worker
        # processes inherit them: set both the variable and the live setting
        os.environ["NUMBA_CPU_NAME"] = SHIPPED_CPU
        config.CPU_NAME, config.CPU_FEATURES = SHIPPED_CPU, ""
        seed(folder, archive)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    config.CACHE_DIR = str(folder)


configure()
