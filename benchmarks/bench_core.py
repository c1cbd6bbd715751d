"""Core benchmark: siro's compiled hybrid integrator against a SciPy baseline.

One run measures, on the same workload (default robot, theta0 = 2.5 deg, psi0 = 0,
independent arms, rigid contact, 20 s, rtol 1e-10, atol 1e-12, 1000 Hz output):

1. ``siro.simulation.simulate`` (numba-compiled DOP853 with event location), warm,
   best of several runs; also the bare ``hybrid.integrate`` call inside it.
2. A baseline: ``scipy.integrate.solve_ivp(method="DOP853")``, segment by segment
   between events, on a right-hand side from ``sympy.lambdify(..., cse=True)`` of the
   derivation's mass matrix and forcing, solved with numpy on every call. At each
   event the baseline calls the engine's own compiled transition functions
   (``engine.rigid.rigid_impact``, ``engine.rigid.release``, ``engine.events.event_values``,
   ``engine.dynamics.active_columns``, ``engine.rigid.initial_phase``), so the two runs differ only
   in the integrator and in the right-hand side. Two lambdify back-ends are timed
   ("numpy": matrices built by numpy; "math": a flat list of scalars built with the
   ``math`` module); the faster one is the baseline of the headline ratio.
3. Agreement: event sequence and times, the state at t = 20 s and the largest
   difference over all samples, each side also against tight-tolerance references.
4. Whole process: ``python -c "import sys"`` (start-up), ``python -c "import
   siro.cli"`` and ``siro simulate --theta0 2.5 --duration 20 --out FILE`` in
   subprocesses, split into start-up, imports and run; plus a fresh-process
   breakdown of the library call (import, first call with numba cache load, warm call).
   Parts whose command does not exist yet are reported as skipped.

Run ``python benchmarks/bench_core.py [--json PATH]``; see ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

THETA0_DEG = 2.5
PSI0 = 0.0
DURATION = 20.0
SAMPLE_RATE = 1000.0
RTOL = 1e-10
ATOL = 1e-12
REFERENCE_RTOL = 1e-13
REFERENCE_ATOL = 1e-15
TARGET_SPEEDUP = 5.0

SIRO_REPEATS = 15
BASELINE_REPEATS = 3
PROCESS_REPEATS = 5


# --------------------------------------------------------------------------- helpers


def best_of(function, repeats: int) -> tuple[float, list[float], object]:
    """Run ``function`` ``repeats`` times; return (best seconds, all seconds, last result)."""
    times = []
    result = None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), times, result


def machine_description() -> dict:
    model = platform.processor() or platform.machine()
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    import numba
    import scipy
    import sympy

    return {
        "cpu": model,
        "usable_cores": usable,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "sympy": sympy.__version__,
        "platform": platform.platform(),
    }


def source_state() -> dict:
    """The siro checkout measured: commit and whether the working tree had changes."""
    root = pathlib.Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True,
                                text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=10).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "modified": None}
    return {"commit": commit or None, "modified": dirty}


# --------------------------------------------------------------------------- workload


def workload():
    """The default robot (rigid contact is required) and the benchmark's solver settings."""
    from siro.description import default_robot
    from siro.simulation import SolverSettings

    robot = default_robot()
    if robot.contact.model != "rigid":
        raise SystemExit(f"the default robot's contact model is {robot.contact.model!r}, expected 'rigid'")
    settings = SolverSettings(rtol=RTOL, atol=ATOL)
    return robot, settings


def run_siro(robot, settings):
    from siro.simulation import simulate

    # free space, as the SciPy baseline (it has no wall)
    return simulate(robot, theta0=math.radians(THETA0_DEG), psi0=PSI0, arms="independent",
                    model="rigid-body", duration=DURATION, sample_rate=SAMPLE_RATE, solver=settings, wall=False)


def engine_arguments(robot, settings):
    """What ``simulate`` hands to ``hybrid.integrate`` for this workload: state, times, records."""
    from siro.simulation.simulate import engine_inputs, sample_times

    alpha = robot.arms.release_angle
    return {
        "y0": np.array([math.radians(THETA0_DEG), PSI0, alpha, alpha, 0.0, 0.0, 0.0, 0.0]),
        "times": sample_times(DURATION, SAMPLE_RATE),
        "inputs": engine_inputs(robot, arms="independent", model="rigid-body", solver=settings),
    }


def run_engine(arguments):
    """The bare compiled call inside ``simulate`` (no energy column, no Event objects)."""
    from siro.simulation import hybrid

    a = arguments
    return hybrid.integrate(a["y0"], a["times"], DURATION, *a["inputs"])


# --------------------------------------------------------------------------- baseline


def lambdified_model(backend: str):
    """``(evaluate, unpack)``: a lambdified ``(M, f)`` and a function returning numpy arrays."""
    import sympy

    from siro.model import derivation
    from siro.model.parameters import PARAMETER_NAMES

    system = _derived_system()
    q, qd = derivation.state_symbols()
    symbols = derivation.parameter_symbols()
    arguments = [q, qd, [symbols[name] for name in PARAMETER_NAMES]]
    if backend == "numpy":
        evaluate = sympy.lambdify(arguments, [system.mass_matrix, system.forcing], modules="numpy", cse=True)

        def unpack(values):
            mass, forcing = values
            return mass, forcing[:, 0]
    elif backend == "math":
        flat = list(system.mass_matrix) + list(system.forcing)
        evaluate = sympy.lambdify(arguments, flat, modules="math", cse=True)

        def unpack(values):
            array = np.array(values)
            return array[:16].reshape(4, 4), array[16:]
    else:
        raise ValueError(backend)
    return evaluate, unpack


_SYSTEM = None


def _derived_system():
    global _SYSTEM
    if _SYSTEM is None:
        from siro.model import derivation

        _SYSTEM = derivation.rigid_body_lagrange()
    return _SYSTEM


class ScipyBaseline:
    """``solve_ivp(DOP853)`` between events on a lambdified right-hand side.

    The transitions at events are the compiled engine's own functions, called from
    Python with the same arrays as ``hybrid.integrate`` uses.
    """

    def __init__(self, arguments, settings, backend: str):
        from siro.model.equations import structural_basis

        self.a = arguments
        self.system = arguments["inputs"].system
        self.settings = settings
        self.backend = backend
        self.evaluate, self.unpack = lambdified_model(backend)
        self.p_list = [float(value) for value in self.system.p]
        self.basis = structural_basis(self.system.arm_mode)

    def right_hand_side(self, active: np.ndarray):
        """``f(t, y)`` for one segment: locked structural coordinates have zero acceleration."""
        evaluate, unpack, p = self.evaluate, self.unpack, self.p_list
        solve = np.linalg.solve
        if active.all() and self.basis.shape[1] == 4 and np.array_equal(self.basis, np.eye(4)):
            def rhs(t, y):
                values = y.tolist()
                mass, forcing = unpack(evaluate(values[:4], values[4:], p))
                out = np.empty(8)
                out[:4] = y[4:]
                out[4:] = solve(mass, forcing)
                return out
        else:
            reduced = np.ascontiguousarray(self.basis[:, active])
            reduced_t = np.ascontiguousarray(reduced.T)

            def rhs(t, y):
                values = y.tolist()
                mass, forcing = unpack(evaluate(values[:4], values[4:], p))
                out = np.empty(8)
                out[:4] = y[4:]
                out[4:] = reduced @ solve(reduced_t @ mass @ reduced, reduced_t @ forcing)
                return out
        return rhs

    def event_functions(self, mode):
        """The engine's four event slots as terminal, rising scipy events (one compiled call per state)."""
        from siro.simulation.engine.events import event_values

        system = self.system
        cache = {"key": None, "values": None}

        def values_at(t, y):
            key = (t, y.tobytes())
            if cache["key"] != key:
                cache["values"] = event_values(y, system, mode)
                cache["key"] = key
            return cache["values"]

        functions = []
        for slot in range(4):
            def event(t, y, slot=slot):
                return float(values_at(t, y)[slot])

            event.terminal = True
            event.direction = 1.0
            functions.append(event)
        return functions

    def run(self, rtol=None, atol=None):
        """Integrate the workload; returns a dict with samples, event records, counters."""
        from scipy.integrate import solve_ivp

        from siro.simulation.engine.dynamics import active_columns
        from siro.simulation.engine.records import FREE, PHASE, new_event_log, new_mode
        from siro.simulation.engine.rigid import initial_phase, release, rigid_impact

        a = self.a
        system = self.system
        rtol = self.settings.rtol if rtol is None else rtol
        atol = self.settings.atol if atol is None else atol
        capacity = a["inputs"].settings.event_capacity
        records = new_event_log(capacity)
        count = 0
        times = a["times"]
        y = a["y0"].copy()
        none = np.zeros(2, dtype=np.int64)
        mode = new_mode(active_columns(system.arm_mode, none), none.copy())
        mode.ints[PHASE, :2] = initial_phase(y, system, mode)
        sample_t = [times[times <= 0.0]]
        sample_y = [np.tile(y, (sample_t[0].shape[0], 1))]
        t = 0.0
        nfev = 0
        segments = 0
        while t < DURATION:
            segments += 1
            active = active_columns(system.arm_mode, mode.ints[PHASE, :2])
            mode.active[:] = active
            wanted = times[(times > t) & (times <= DURATION)]
            solution = solve_ivp(
                self.right_hand_side(active), (t, DURATION), y, method="DOP853", t_eval=wanted,
                events=self.event_functions(new_mode(active.copy(), mode.ints[PHASE, :2].copy())),
                rtol=rtol, atol=atol, first_step=self.settings.first_step, max_step=self.settings.max_step,
            )
            nfev += solution.nfev
            if solution.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {t}: {solution.message}")
            sample_t.append(solution.t)
            sample_y.append(solution.y.T)
            if solution.status == 0:
                t = DURATION
                break
            hits = [(float(te[0]), slot) for slot, te in enumerate(solution.t_events) if te.size]
            t_event, slot = min(hits)
            y_event = np.array(solution.y_events[slot][0], dtype=np.float64)
            arm, side = divmod(slot, 2)
            t = t_event
            if mode.ints[PHASE, arm] == FREE:
                y, count = rigid_impact(y_event, arm, side, system, mode, records, count, t)
            else:
                # the unlock branch of the engine's loop: record it, free the arm, keep the state
                count = release(y_event, arm, system, mode.ints[PHASE, :2], records, count, t)
                y = y_event
            if count > capacity:
                raise RuntimeError("baseline: more events than the event capacity")
        return {
            "time": np.concatenate(sample_t),
            "states": np.vstack(sample_y),
            "records": records,
            "n_events": count,
            "nfev": nfev,
            "segments": segments,
        }


# --------------------------------------------------------------------------- agreement


def event_rows(events) -> list[tuple]:
    return [(e.time, e.kind, e.arm, e.stop) for e in events]


def compare(siro_time, siro_states, siro_events, other_time, other_states, other_events) -> dict:
    """Differences between two runs of the workload (the second against the first)."""
    same_grid = siro_time.shape == other_time.shape and np.allclose(siro_time, other_time, rtol=0, atol=1e-12)
    out = {"same_sample_grid": bool(same_grid)}
    first, second = event_rows(siro_events), event_rows(other_events)
    out["events"] = len(first)
    out["events_other"] = len(second)
    out["event_sequence_equal"] = [r[1:] for r in first] == [r[1:] for r in second]
    if out["event_sequence_equal"]:
        differences = [abs(a[0] - b[0]) for a, b in zip(first, second)]
        out["event_time_max_abs_diff_s"] = max(differences) if differences else 0.0
        out["event_time_diffs_s"] = differences
    if same_grid:
        final = np.abs(siro_states[-1] - other_states[-1])
        out["final_angle_max_abs_diff_rad"] = float(final[:4].max())
        out["final_rate_max_abs_diff_rad_s"] = float(final[4:].max())
        out["final_state_abs_diff"] = final.tolist()
        everywhere = np.abs(siro_states - other_states)
        out["samples_angle_max_abs_diff_rad"] = float(everywhere[:, :4].max())
        out["samples_rate_max_abs_diff_rad_s"] = float(everywhere[:, 4:].max())
    return out


# --------------------------------------------------------------------------- processes


def failure_reason(completed: subprocess.CompletedProcess) -> str:
    """The last meaningful line of a failed command's output (rich's box drawing removed)."""
    text = (completed.stderr or "") + "\n" + (completed.stdout or "")
    lines = [line.strip(" \u2502\u256d\u256e\u256f\u2570\u2500") for line in text.splitlines()]
    lines = [line for line in lines if any(ch.isalnum() for ch in line)]
    error = [line for line in lines if "Error" in line or "error" in line or "Missing" in line]
    return (error or lines or ["no output"])[-1]


def time_command(command: list[str], repeats: int, check_file: pathlib.Path | None = None) -> dict:
    """Wall time of a subprocess (best and median), or why it was skipped."""
    times = []
    for _ in range(repeats):
        if check_file is not None and check_file.exists():
            check_file.unlink()
        start = time.perf_counter()
        completed = subprocess.run(command, capture_output=True, text=True)
        elapsed = time.perf_counter() - start
        if completed.returncode != 0:
            return {"skipped": True, "command": command, "returncode": completed.returncode,
                    "reason": failure_reason(completed)}
        if check_file is not None and not (check_file.exists() and check_file.stat().st_size > 0):
            return {"skipped": True, "command": command, "reason": f"{check_file} was not written"}
        times.append(elapsed)
    return {"skipped": False, "command": command, "best_s": min(times), "median_s": statistics.median(times),
            "all_s": times}


FRESH_PROCESS_PROBE = f"""
import json, math, time
start = time.perf_counter()
from siro.description import default_robot
from siro.simulation import SolverSettings, simulate
imported = time.perf_counter()
robot = default_robot()
settings = SolverSettings(rtol={RTOL!r}, atol={ATOL!r})
def once():
    return simulate(robot, theta0=math.radians({THETA0_DEG!r}), duration={DURATION!r}, solver=settings, wall=False)
t0 = time.perf_counter(); once(); t1 = time.perf_counter(); result = once(); t2 = time.perf_counter()
result.write({{target!r}})
t3 = time.perf_counter()
print(json.dumps({{"import_s": imported - start, "first_call_s": t1 - t0, "warm_call_s": t2 - t1,
                  "write_csv_s": t3 - t2}}))
"""

IMPORT_MODULES = ("numpy", "numba", "scipy", "scipy.integrate", "scipy.special", "scipy.optimize",
                  "scipy.linalg", "pandas", "xarray", "pyarrow", "matplotlib", "typer", "rich", "sympy",
                  "siro.description", "siro.model", "siro.simulation", "siro.cli")


def import_breakdown(module: str) -> dict:
    """``python -X importtime -c "import MODULE"``: cumulative seconds of some heavy modules.

    A module's time is counted where it is first imported (inside its first importer).
    """
    completed = subprocess.run([sys.executable, "-X", "importtime", "-c", f"import {module}"],
                               capture_output=True, text=True)
    if completed.returncode != 0:
        return {"skipped": True, "module": module, "reason": failure_reason(completed)}
    cumulative = {}
    for line in completed.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        fields = line[len("import time:"):].split("|")
        name = fields[2].strip()
        try:
            cumulative[name] = int(fields[1]) * 1e-6
        except ValueError:
            continue
    return {"skipped": False, "module": module,
            "cumulative_s": {name: cumulative[name] for name in IMPORT_MODULES if name in cumulative}}


def fresh_process_breakdown(repeats: int) -> dict:
    """Inside a new interpreter: import siro.simulation, first and second simulate call, CSV write."""
    rows = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as folder:
            probe = FRESH_PROCESS_PROBE.replace("{target!r}", repr(str(pathlib.Path(folder) / "probe.csv")))
            completed = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
        if completed.returncode != 0:
            return {"skipped": True, "reason": failure_reason(completed)}
        rows.append(json.loads(completed.stdout.strip().splitlines()[-1]))
    return {"skipped": False, **{key: min(row[key] for row in rows) for key in rows[0]}}


def whole_process(repeats: int) -> dict:
    python = sys.executable
    out = {"repeats": repeats}
    out["python_startup"] = time_command([python, "-c", "import sys"], repeats)
    out["import_siro_cli"] = time_command([python, "-c", "import siro.cli.app"], repeats)
    script = pathlib.Path(python).with_name("siro")
    if not script.exists():
        found = shutil.which("siro")
        script = pathlib.Path(found) if found else None
    with tempfile.TemporaryDirectory() as folder:
        target = pathlib.Path(folder) / "x.csv"
        if script is None:
            out["siro_simulate"] = {"skipped": True, "reason": "no 'siro' console script"}
        else:
            common = [str(script), "simulate", "--theta0", str(THETA0_DEG), "--duration", f"{DURATION:g}",
                      "--no-wall", "--out", str(target)]
            row = time_command(common + ["--psi0", "0"], repeats, check_file=target)
            if row["skipped"] and "psi0" in row.get("reason", ""):
                # a CLI without a --psi0 option (psi0 = 0 is the default of simulate())
                row = time_command(common, repeats, check_file=target)
            out["siro_simulate"] = row
    out["library_in_fresh_process"] = fresh_process_breakdown(3)
    cli = import_breakdown("siro.cli")
    out["imports"] = cli if not cli["skipped"] else import_breakdown("siro.simulation")
    startup, imports, full = out["python_startup"], out["import_siro_cli"], out["siro_simulate"]
    split = {}
    if not startup["skipped"]:
        split["startup_s"] = startup["best_s"]
        if not imports["skipped"]:
            split["imports_s"] = imports["best_s"] - startup["best_s"]
            if not full["skipped"]:
                split["run_s"] = full["best_s"] - imports["best_s"]
                split["total_s"] = full["best_s"]
                split["startup_fraction"] = startup["best_s"] / full["best_s"]
                split["dominated_by_startup"] = startup["best_s"] > max(split["imports_s"], split["run_s"])
    out["split"] = split
    return out


# --------------------------------------------------------------------------- report


def seconds(value: float) -> str:
    return f"{value * 1e3:9.1f} ms" if value < 10 else f"{value:9.2f} s "


def report(results: dict) -> None:
    m = results["machine"]
    print(f"\nmachine: {m['cpu']}, {m['usable_cores']} usable cores; Python {m['python']}, numpy {m['numpy']}, "
          f"scipy {m['scipy']}, numba {m['numba']}, sympy {m['sympy']}")
    src = results["source"]
    print(f"siro: commit {src['commit']}" + (" with local modifications" if src["modified"] else ""))
    w = results["workload"]
    print(f"workload: default robot, theta0 = {w['theta0_deg']} deg, psi0 = 0, independent arms, rigid contact, "
          f"{w['duration_s']:g} s, rtol {w['rtol']:g}, atol {w['atol']:g}, {w['sample_rate_hz']:g} Hz output\n")

    s = results["siro"]
    print("integration (steady state, best of N)")
    print(f"  {'run':44s} {'time':>12s} {'rhs evals':>10s} {'x siro':>8s}")
    print(f"  {'siro simulate() (best of %d)' % s['repeats']:44s} {seconds(s['best_s'])} "
          f"{s['rhs_evaluations']:10d} {1.0:8.2f}")
    print(f"  {'siro hybrid.integrate only':44s} {seconds(s['engine_best_s'])} {'':10s} "
          f"{s['engine_best_s'] / s['best_s']:8.2f}")
    for name, b in results["baselines"].items():
        label = f"scipy DOP853 + lambdify[{name}] (best of {b['repeats']})"
        print(f"  {label:44s} {seconds(b['best_s'])} {b['nfev']:10d} {b['best_s'] / s['best_s']:8.2f}")
    h = results["headline"]
    verdict = "meets" if h["speedup"] >= TARGET_SPEEDUP else "MISSES"
    print(f"\n  speed-up over the faster baseline ({h['baseline']}): {h['speedup']:.1f}x "
          f"({verdict} the {TARGET_SPEEDUP:g}x target)")
    print(f"  one-off costs: numba first call {seconds(s['first_call_s']).strip()}, sympy derivation "
          f"{seconds(results['setup']['derivation_s']).strip()}, lambdify "
          + ", ".join(f"{k} {seconds(v).strip()}" for k, v in results["setup"]["lambdify_s"].items()))

    print("\nagreement (siro at rtol 1e-10 is the reference of each row)")
    print(f"  {'run':30s} {'events':>7s} {'max |dt_event|':>15s} {'final |d angle|':>16s} "
          f"{'final |d rate|':>15s} {'all samples |d angle|':>22s}")
    for name, c in results["agreement"].items():
        events = f"{c['events_other']}/{c['events']}" + ("" if c["event_sequence_equal"] else " !")
        dt = f"{c['event_time_max_abs_diff_s']:.2e} s" if "event_time_max_abs_diff_s" in c else "n/a"
        if "final_angle_max_abs_diff_rad" in c:
            print(f"  {name:30s} {events:>7s} {dt:>15s} {c['final_angle_max_abs_diff_rad']:12.2e} rad "
                  f"{c['final_rate_max_abs_diff_rad_s']:9.2e} rad/s {c['samples_angle_max_abs_diff_rad']:18.2e} rad")
        else:
            print(f"  {name:30s} {events:>7s} {dt:>15s}   (sample grids differ)")
    print("  tight-tolerance cross-checks (rtol 1e-13):")
    for name, c in results["reference_checks"].items():
        if "samples_angle_max_abs_diff_rad" in c:
            print(f"    {name:36s} events equal: {c['event_sequence_equal']}, max |dt_event| "
                  f"{c.get('event_time_max_abs_diff_s', float('nan')):.2e} s, all samples: |d angle| "
                  f"{c['samples_angle_max_abs_diff_rad']:.2e} rad, |d rate| "
                  f"{c['samples_rate_max_abs_diff_rad_s']:.2e} rad/s")
    print("  events (siro): " + "; ".join(
        f"{row[0]:.9f} s {row[1]} arm {row[2]} {row[3]}" for row in results["events_siro"]))

    p = results["process"]
    print(f"\nwhole process (subprocesses, best of {p['repeats']})")
    for key, label in (("python_startup", 'python -c "import sys"'), ("import_siro_cli", 'python -c "import siro.cli.app"'),
                       ("siro_simulate", "siro simulate --theta0 2.5 --duration 20 --out F.csv")):
        row = p[key]
        if row["skipped"]:
            print(f"  {label:56s} skipped: {row['reason']}")
        else:
            print(f"  {label:56s} {seconds(row['best_s'])} (median {seconds(row['median_s']).strip()})")
    if p["split"]:
        parts = ", ".join(f"{k[:-2]} {seconds(v).strip()}" for k, v in p["split"].items()
                          if k.endswith("_s") and k != "total_s")
        print(f"  split: {parts}")
        if "startup_fraction" in p["split"]:
            split = p["split"]
            shares = {name: 100 * split[f"{name}_s"] / split["total_s"] for name in ("startup", "imports", "run")}
            dominated = max(shares, key=shares.get) == "startup"
            print(f"  shares of the whole `siro simulate` process: start-up {shares['startup']:.0f}%, imports "
                  f"{shares['imports']:.0f}%, run {shares['run']:.0f}% -> "
                  + ("dominated by Python start-up (target met)" if dominated
                     else "NOT dominated by Python start-up (target missed)"))
    f = p["library_in_fresh_process"]
    if not f["skipped"]:
        print(f"  library in a fresh interpreter: import siro.simulation {seconds(f['import_s']).strip()}, "
              f"first simulate() {seconds(f['first_call_s']).strip()} (numba cache load + run), "
              f"warm simulate() {seconds(f['warm_call_s']).strip()}, result.write(csv) "
              f"{seconds(f['write_csv_s']).strip()}")
    i = p.get("imports", {"skipped": True, "reason": "not measured"})
    if not i["skipped"]:
        print(f"  python -X importtime -c \"import {i['module']}\" (cumulative, where first imported): "
              + ", ".join(f"{name} {seconds(value).strip()}" for name, value in i["cumulative_s"].items()))


# --------------------------------------------------------------------------- main


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=pathlib.Path, help="also write the results as JSON to this path")
    parser.add_argument("--no-process", action="store_true", help="skip the whole-process (subprocess) timings")
    options = parser.parse_args(argv)
    wall_start = time.perf_counter()

    from siro.simulation import Event, SolverSettings

    robot, settings = workload()
    arguments = engine_arguments(robot, settings)
    results = {
        "machine": machine_description(),
        "source": source_state(),
        "workload": {"theta0_deg": THETA0_DEG, "psi0": PSI0, "arms": "independent", "contact": "rigid",
                     "duration_s": DURATION, "rtol": RTOL, "atol": ATOL, "sample_rate_hz": SAMPLE_RATE,
                     "max_step_s": settings.max_step, "first_step_s": settings.first_step},
    }

    # siro: the first call compiles or loads the numba cache
    start = time.perf_counter()
    run_siro(robot, settings)
    first_call = time.perf_counter() - start
    best, all_times, siro_result = best_of(lambda: run_siro(robot, settings), SIRO_REPEATS)
    run_engine(arguments)
    engine_best, _, _ = best_of(lambda: run_engine(arguments), SIRO_REPEATS)
    results["siro"] = {"best_s": best, "all_s": all_times, "repeats": SIRO_REPEATS, "first_call_s": first_call,
                       "engine_best_s": engine_best, **siro_result.statistics}
    results["events_siro"] = event_rows(siro_result.events)

    # baselines: derive and lambdify once (not timed in the steady state), warm up, then time
    start = time.perf_counter()
    _derived_system()
    results["setup"] = {"derivation_s": time.perf_counter() - start, "lambdify_s": {}}
    results["baselines"] = {}
    baseline_runs = {}
    for backend in ("numpy", "math"):
        start = time.perf_counter()
        baseline = ScipyBaseline(arguments, settings, backend)
        results["setup"]["lambdify_s"][backend] = time.perf_counter() - start
        baseline.run()  # warm-up
        b_best, b_all, b_out = best_of(baseline.run, BASELINE_REPEATS)
        results["baselines"][backend] = {"best_s": b_best, "all_s": b_all, "repeats": BASELINE_REPEATS,
                                         "nfev": b_out["nfev"], "segments": b_out["segments"],
                                         "speedup_of_siro": b_best / best}
        baseline_runs[backend] = (baseline, b_out)
    fastest = min(results["baselines"], key=lambda name: results["baselines"][name]["best_s"])
    results["headline"] = {"baseline": fastest, "siro_s": best,
                           "baseline_s": results["baselines"][fastest]["best_s"],
                           "speedup": results["baselines"][fastest]["best_s"] / best,
                           "target": TARGET_SPEEDUP,
                           "meets_target": results["baselines"][fastest]["best_s"] / best >= TARGET_SPEEDUP}

    # agreement, each side also against tight-tolerance references of both integrators
    siro_events = siro_result.events
    agreement = {}
    for backend, (_, out) in baseline_runs.items():
        agreement[f"scipy[{backend}] rtol 1e-10"] = compare(
            siro_result.time, siro_result.states, siro_events, out["time"], out["states"],
            Event.from_records(out["records"], out["n_events"]))
    reference_settings = SolverSettings(rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL)
    siro_reference = run_siro(robot, reference_settings)
    scipy_reference = baseline_runs[fastest][0].run(rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL)
    scipy_reference_events = Event.from_records(scipy_reference["records"], scipy_reference["n_events"])
    agreement["siro rtol 1e-13"] = compare(siro_result.time, siro_result.states, siro_events,
                                           siro_reference.time, siro_reference.states, siro_reference.events)
    agreement["scipy rtol 1e-13"] = compare(siro_result.time, siro_result.states, siro_events,
                                            scipy_reference["time"], scipy_reference["states"],
                                            scipy_reference_events)
    references = compare(siro_reference.time, siro_reference.states, siro_reference.events,
                         scipy_reference["time"], scipy_reference["states"], scipy_reference_events)
    fast_out = baseline_runs[fastest][1]
    baseline_vs_reference = compare(scipy_reference["time"], scipy_reference["states"], scipy_reference_events,
                                    fast_out["time"], fast_out["states"],
                                    Event.from_records(fast_out["records"], fast_out["n_events"]))
    results["agreement"] = agreement
    results["reference_checks"] = {
        "siro_1e-13_vs_scipy_1e-13": references,
        f"scipy[{fastest}]_1e-10_vs_scipy_1e-13": baseline_vs_reference,
    }

    results["process"] = whole_process(PROCESS_REPEATS) if not options.no_process else {
        "repeats": 0, "python_startup": {"skipped": True, "reason": "--no-process"},
        "import_siro_cli": {"skipped": True, "reason": "--no-process"},
        "siro_simulate": {"skipped": True, "reason": "--no-process"},
        "library_in_fresh_process": {"skipped": True, "reason": "--no-process"}, "split": {}}
    results["benchmark_wall_s"] = time.perf_counter() - wall_start

    report(results)
    print(f"\nbenchmark wall time: {results['benchmark_wall_s']:.1f} s")
    if options.json:
        options.json.parent.mkdir(parents=True, exist_ok=True)
        options.json.write_text(json.dumps(results, indent=2, default=_json_default) + "\n")
        print(f"wrote {options.json}")
    return 0


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value)}")


if __name__ == "__main__":
    sys.exit(main())
