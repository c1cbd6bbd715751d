"""Start-up benchmark: the whole ``siro simulate`` process against the floor numba sets.

Each case is a fresh process, timed best of N in wall-clock and CPU seconds (user +
system of the child: less disturbed than wall time on a shared machine):

* ``python -c pass``: the interpreter alone;
* the numba floor: ``import numpy, numba`` and one call of a tiny function from
  numba's on-disk cache, the least any process that runs a cached compiled function
  pays (numba's import, its target context with scipy.linalg, one cache load); once
  with Python's garbage collector as it comes, once tuned as ``siro``'s commands tune
  it (:data:`siro.cli.common.GC_YOUNG`, a frozen heap at exit);
* ``import siro.cli.app`` and ``siro simulate --help``, which load no engine;
* ``siro simulate --theta0 2.5 --psi0 0 --duration 20 --out FILE.csv`` with a warm cache.

The headline is ``siro simulate`` over the tuned numba floor, both measured in this run.
Also the cost of one compiled call's hand-off to a worker thread
(:func:`siro.simulation.hybrid.watched`) against a direct call.

Run ``python benchmarks/bench_startup.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

#: A cached compiled function, written to a scratch folder for the floor.
TINY = textwrap.dedent("""
    import numba

    @numba.njit(cache=True)
    def tiny(x):
        return x + 1.0
""")


#: The collector as ``siro.cli.common.interruptible`` and ``siro.cli.app`` set it.
TUNED = "import atexit, gc; gc.set_threshold(5000, 10, 10); atexit.register(gc.freeze); "


def timed(command: list[str], env: dict[str, str], cwd: str) -> tuple[float, float]:
    """(wall s, CPU s) of one child process, which must succeed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run(command, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def best(command: list[str], env: dict[str, str], cwd: str, repeats: int) -> tuple[float, float]:
    """Best wall and best CPU over ``repeats`` runs, after one untimed run (it fills numba's cache)."""
    timed(command, env, cwd)
    runs = [timed(command, env, cwd) for _ in range(repeats)]
    return min(wall for wall, _ in runs), min(cpu for _, cpu in runs)


def hand_off_us(repeats: int = 2000) -> tuple[float, float]:
    """Median microseconds of ``watched(f)`` and of ``f()`` for a function that returns at once."""
    from siro.simulation.hybrid import watched

    def direct(control: object = None) -> None:
        return None

    def median_us(call: object) -> float:
        times = []
        for _ in range(repeats):
            started = time.perf_counter()
            call()
            times.append(time.perf_counter() - started)
        return 1e6 * statistics.median(times)

    watched(direct, (), None)  # the worker exists before the clock
    return median_us(lambda: watched(direct, (), None)), median_us(direct)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per case (best is kept)")
    repeats = parser.parse_args().repeats
    source = str(pathlib.Path(__file__).resolve().parents[1] / "src")
    python = sys.executable
    with tempfile.TemporaryDirectory() as scratch:
        pathlib.Path(scratch, "tiny.py").write_text(TINY)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([source, scratch]),
               "NUMBA_CACHE_DIR": str(pathlib.Path(scratch, "numba-floor"))}
        siro_env = {**os.environ, "PYTHONPATH": source}  # siro's own cache folder (siro._numba_cache)
        out = str(pathlib.Path(scratch, "run.csv"))
        cli = [python, "-m", "siro.cli.app"]
        cases = [
            ("python -c pass", [python, "-c", "pass"], env),
            ("numba floor (import, one cached call)", [python, "-c", "import numpy, numba, tiny; tiny.tiny(1.0)"], env),
            ("numba floor, collector as siro's", [python, "-c", TUNED + "import numpy, numba, tiny; tiny.tiny(1.0)"],
             env),
            ("import siro.cli.app", [python, "-c", "import siro.cli.app"], siro_env),
            ("siro simulate --help", [*cli, "simulate", "--help"], siro_env),
            ("siro simulate, 20 s to CSV", [*cli, "simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "20",
                                            "--out", out], siro_env),
        ]
        results = {name: best(command, case_env, scratch, repeats) for name, command, case_env in cases}
    print(f"best of {repeats} fresh processes, {os.cpu_count()} cores:")
    for name, (wall, cpu) in results.items():
        print(f"  {name:40s} wall {wall:6.3f} s   cpu {cpu:6.3f} s")
    floor, run = results["numba floor, collector as siro's"], results["siro simulate, 20 s to CSV"]
    print(f"  siro simulate / tuned numba floor: wall {run[0] / floor[0]:.2f}x, cpu {run[1] / floor[1]:.2f}x")
    sys.path.insert(0, source)
    watched_us, direct_us = hand_off_us()
    print(f"  one compiled call's hand-off to a worker (watched): {watched_us - direct_us:.1f} us (median)")


if __name__ == "__main__":
    main()
