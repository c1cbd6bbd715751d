"""The compiled cache: seeding it from a shipped archive puts every file where numba looks for it."""

from __future__ import annotations

import os
import pathlib
import platform
import shutil
import subprocess
import sys
import zipfile

import pytest
from numba.core.caching import _CacheLocator

import siro
from siro import _numba_cache

PACKAGE = pathlib.Path(siro.__file__).parent


def _archive(path: pathlib.Path, members: dict[str, bytes]) -> pathlib.Path:
    with zipfile.ZipFile(path, "w") as out:
        for name, data in members.items():
            out.writestr(name, data)
    return path


def test_seeding_files_each_module_under_the_folder_numba_derives_from_its_directory(tmp_path: pathlib.Path):
    archive = _archive(tmp_path / "a.zip", {"simulation/engine/loop.run-1.py311.nbi": b"index",
                                            "simulation/engine/loop.run-1.py311.1.nbc": b"data",
                                            "model/equations.f-2.py311.nbi": b"other"})
    folder = tmp_path / "cache"
    _numba_cache.seed(folder, archive)
    engine = folder / _CacheLocator.get_suitable_cache_subpath(str(PACKAGE / "simulation" / "engine" / "loop.py"))
    model = folder / _CacheLocator.get_suitable_cache_subpath(str(PACKAGE / "model" / "equations.py"))
    assert (engine / "loop.run-1.py311.nbi").read_bytes() == b"index"
    assert (engine / "loop.run-1.py311.1.nbc").read_bytes() == b"data"
    assert (model / "equations.f-2.py311.nbi").read_bytes() == b"other"
    assert not list(folder.rglob("*.partial"))


def test_seeding_happens_once_and_keeps_what_numba_wrote(tmp_path: pathlib.Path):
    folder = tmp_path / "cache"
    first = _archive(tmp_path / "a.zip", {"model/equations.f-2.py311.nbi": b"shipped"})
    _numba_cache.seed(folder, first)
    index = next(folder.rglob("*.nbi"))
    index.write_bytes(b"numba's own")
    _numba_cache.seed(folder, _archive(tmp_path / "b.zip", {"model/equations.f-2.py311.nbi": b"again",
                                                            "model/equations.g-9.py311.nbi": b"new"}))
    assert index.read_bytes() == b"numba's own"
    assert not (index.parent / "equations.g-9.py311.nbi").exists()


def test_a_broken_archive_leaves_the_cache_to_numba(tmp_path: pathlib.Path):
    broken = tmp_path / "broken.zip"
    broken.write_bytes(b"not a zip")
    _numba_cache.seed(tmp_path / "cache", broken)
    assert not (tmp_path / "cache" / ".seeded").exists()


#: The platform the committed archive is built for (benchmarks/ship_compiled.py runs here).
SHIPPED_PLATFORM = sys.platform == "linux" and platform.machine() == "x86_64" and sys.version_info[:2] == (3, 11)


@pytest.mark.skipif(not SHIPPED_PLATFORM, reason="the shipped archive is built for Linux x86_64, Python 3.11")
def test_the_shipped_archive_is_that_of_the_present_source():
    # an edit to a compiled module makes the archive stale (a fresh install would
    # compile for minutes again): rebuild it, as the generated equations are rebuilt
    assert sorted(_numba_cache.SHIPPED.glob("*.zip")) == [_numba_cache.archive_path()], \
        "stale or missing: run python benchmarks/ship_compiled.py and commit src/siro/_compiled/"


@pytest.mark.skipif(not _numba_cache.archive_path().is_file(),
                    reason="no archive for this source, numba, Python and platform (benchmarks/ship_compiled.py)")
def test_a_fresh_install_elsewhere_simulates_from_the_archive_without_compiling(tmp_path: pathlib.Path):
    # the package at another absolute path, a cache folder never used, no NUMBA_ settings
    shutil.copytree(PACKAGE, tmp_path / "src" / "siro", ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "from numba.core import event\n"
        "compiled = []\n"
        "class Count(event.Listener):\n"
        "    def on_start(self, ev): compiled.append(ev.data['dispatcher'].py_func.__qualname__)\n"
        "    def on_end(self, ev): pass\n"
        "with event.install_listener('numba:compile', Count()):\n"
        "    import siro\n"
        "    result = siro.simulate(siro.default_robot(), theta0=0.04, duration=2.0)\n"
        "    result.summary()\n"
        "assert result.events and not compiled, compiled\n"
    )
    environment = {name: value for name, value in os.environ.items() if not name.startswith("NUMBA_")}
    environment.update(PYTHONPATH=str(tmp_path / "src"), XDG_CACHE_HOME=str(tmp_path / "xdg"))
    subprocess.run([sys.executable, "-c", code], check=True, env=environment, cwd=tmp_path, timeout=120)
    assert (tmp_path / "xdg" / "siro" / "numba" / f"{_numba_cache.source_digest()}-generic" / ".seeded").exists()
