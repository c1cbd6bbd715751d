"""Write the archive of compiled entry points that a fresh install of siro loads instead of compiling.

    python benchmarks/ship_compiled.py          # about 2 minutes on two cores

Compiles in a fresh numba cache for a generic CPU of this architecture (the CPU the
shipped code must run on; see ``siro/_numba_cache.py``), running what the commands run:
``siro simulate`` in the silo and in free space, the batch engine of ``siro sweep``
and ``siro paper``, and ``siro control``'s designs and a controlled run. Every function compiled from Python (not from compiled code) is an
entry point; their cache files go to ``src/siro/_compiled/<key>.zip``, the key naming
the source digest, numba, Python and platform. An archive whose key no longer matches
(after any edit to a module of ``COMPILED_SOURCES``) is ignored: rerun this and commit
the new archive in place of the old one.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import os
import sys
import tempfile
import time
from typing import Any

# before anything imports numba: a fresh cache, and the CPU the archive is built for
os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="siro-ship-")
os.environ["NUMBA_CPU_NAME"] = "generic"

from numba.core import event


class EntryPoints(event.Listener):
    """The dispatchers compiled with no compilation around them: those called from Python."""

    def __init__(self) -> None:
        self.depth = 0
        self.found: dict[int, Any] = {}

    def on_start(self, ev: event.Event) -> None:
        if self.depth == 0:
            self.found.setdefault(id(ev.data["dispatcher"]), ev.data["dispatcher"])
        self.depth += 1

    def on_end(self, ev: event.Event) -> None:
        self.depth -= 1


def workload() -> None:
    """What the commands compile: one run of each engine entry point, through the CLI where it has one."""
    import siro
    from siro.cli.app import app
    from siro.simulation import batch

    out = tempfile.mkdtemp(prefix="siro-ship-out-")
    for extra in ([], ["--no-wall"]):
        app(["simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "1", "--out", f"{out}/run.csv", *extra],
            standalone_mode=False)
    cases = [batch.batch_case(siro.default_robot(), theta0=math.radians(angle), duration=1.0) for angle in (1.0, 2.5)]
    batch.run_batch(cases)
    batch.run_batch(cases, keep_samples=True)
    # what siro paper's linear modes call from Python (siro.analysis.modes)
    from siro.analysis import modes
    from siro.model import equations

    robot = siro.default_robot()
    for model in equations.MODEL_IDS:
        modes.linearise(robot, robot.arms.stop_angle, model=model)
    # what siro control calls: the designs (the actuated model from Python) and a controlled run
    # with every actuator, the hook lock included, and the wall clearance that follows the trolley
    from siro.control import design
    from siro.simulation.sampled_law import law_to_toml

    with open(f"{out}/combined.toml", "w", encoding="utf-8") as handle:
        handle.write(law_to_toml(design(robot, "combined-hook-lock")))
    app(["simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "1", "--controller", f"{out}/combined.toml",
         "--out", f"{out}/controlled.csv"], standalone_mode=False)
    # what a run that stops early calls from Python to name the stiff key (siro.simulation.diagnosis)
    from siro.simulation.diagnosis import stop_message
    from siro.simulation.engine.records import STEP_TOO_SMALL
    from siro.simulation.simulate import engine_inputs
    from siro.simulation.settings import SolverSettings

    system = engine_inputs(robot, arms="independent", model="rigid-body", solver=SolverSettings()).system
    stop_message(STEP_TOO_SMALL, 1.0, system, np.array([0.04, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0]), None)


#: Functions that the commands call from Python but that an earlier entry point already
#: compiled inside itself (so no compilation event names them): their own cache files
#: must be shipped too.
ALSO_CALLED_FROM_PYTHON = ("siro.model.equations.structural_basis", "siro.model.equations.mass_and_forcing")


def main() -> int:
    from siro import _numba_cache

    listener = EntryPoints()
    started = time.perf_counter()
    with event.install_listener("numba:compile", listener):
        workload()
    archive = _numba_cache.archive_path()
    archive.parent.mkdir(exist_ok=True)
    # the archive of an older source for this numba, Python and platform
    for stale in archive.parent.glob("*" + archive.name.partition("-")[2]):
        stale.unlink()
    for dotted in ALSO_CALLED_FROM_PYTHON:
        module, _, name = dotted.rpartition(".")
        dispatcher = getattr(importlib.import_module(module), name)
        listener.found.setdefault(id(dispatcher), dispatcher)
    names = _numba_cache.write_archive(listener.found.values(), archive)
    print(f"compiled in {time.perf_counter() - started:.0f} s; {len(listener.found)} entry points: "
          + ", ".join(sorted(d.py_func.__qualname__ for d in listener.found.values())))
    print(f"wrote {archive} ({archive.stat().st_size / 1e6:.1f} MB, {len(names)} files)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
