"""Keep numba's on-disk cache in step with the source of every compiled function.

numba invalidates a cached function only when its own file changes, not when a
function it calls (in another module) does: after an edit to the model or the engine,
a caller's stale cache would still run the old code. So siro keys its cache folder by a
hash of all the modules that hold compiled code; any edit starts a fresh folder.
Imported before any of them; a user's own ``NUMBA_CACHE_DIR`` is respected.
"""

from __future__ import annotations

import hashlib
import os
import pathlib

_PACKAGE = pathlib.Path(__file__).parent
#: Every module with numba-compiled functions, and what they call or read as constants.
COMPILED_SOURCES = (
    "model/generated/rigid_body.py",
    "model/generated/paper_eq6.py",
    "model/equations.py",
    "model/contact_points.py",
    "simulation/dop853_tableau.py",
    "simulation/dop853.py",
    "simulation/metric_layout.py",
    "simulation/engine/records.py",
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


def source_digest() -> str:
    """Hash of the compiled modules' source text (16 hex digits)."""
    digest = hashlib.sha256()
    for name in COMPILED_SOURCES:
        digest.update((_PACKAGE / name).read_bytes())
    return digest.hexdigest()[:16]


def cache_folder() -> pathlib.Path:
    """``$XDG_CACHE_HOME/siro/numba/<digest>`` (``~/.cache`` by default)."""
    base = pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache")
    return base / "siro" / "numba" / source_digest()


def configure() -> None:
    """Point numba's cache at :func:`cache_folder` unless the user chose one."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    folder = str(cache_folder())
    # worker processes (multiprocessing, Dask) inherit the environment variable
    os.environ["NUMBA_CACHE_DIR"] = folder
    from numba.core import config

    config.CACHE_DIR = folder


configure()
