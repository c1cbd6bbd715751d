"""Sweep benchmark: siro's batch engine on W1 and W2 against SciPy, MuJoCo and the RHS limit.

Workloads (default robot, independent arms, rigid plastic stops, 20 s):

* W1: one run, theta0 = 2.5 deg, psi0 = 0, rtol 1e-10 (atol 1e-12).
* W2: 10,000 runs, theta0 in [0, 6] deg x psi0 in [-10, 10] deg (100 x 100 grid),
  rtol 1e-9 (atol 1e-12, as ``siro sweep`` derives it), metrics only (200 Hz grid).

Baselines, all measured in this one run on this machine:

(a) ``scipy.integrate.solve_ivp(DOP853)`` with events on a lambdified right-hand side:
    ``bench_core.ScipyBaseline`` (imported, not copied), the faster ``math`` back-end.
(b) MuJoCo ``rollout`` on siro's planar-equivalent MuJoCo model (``siro.engines.mujoco``,
    built from the same robot description, stops as chosen in docs/3d.md), RK4 and
    Euler, at 1 ms and at smaller steps, each against its own tight reference (1e-5 s)
    and against siro's rigid-stop reference.
(c) The limit: the right-hand-side evaluations the adaptive scheme needs times the cost
    of one compiled evaluation (``engine.dynamics.derivative``) timed in a tight compiled loop.

Parts of W2 that would take too long here (SciPy, MuJoCo) run on an evenly spread
subset of the 10,000 points and are extrapolated per run; the report says which.

Run ``python benchmarks/bench_sweep.py [--json PATH] [--quick]``; see ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bench_core  # the SciPy baseline, machine and source descriptions

DURATION = bench_core.DURATION
W1_THETA0_DEG = 2.5
W1_RTOL, W1_ATOL = 1e-10, 1e-12
W2_RTOL, W2_ATOL = 1e-9, 1e-12
W2_SAMPLE_RATE = 200.0
REFERENCE_RTOL, REFERENCE_ATOL = 1e-13, 1e-15
MUJOCO_REFERENCE_STEP = 1e-5  # s, MuJoCo's own tight reference
W2_SPEC = """
duration = 20.0
sample_rate = 200.0
[solver]
rtol = 1e-9
[axes.theta0]
grid = [0.0, 6.0, {theta}]
[axes.psi0]
grid = [-10.0, 10.0, {psi}]
[output]
checkpoint_interval = 1000.0
"""


def w2_spec(theta: int = 100, psi: int = 100):
    from siro.sweeps.spec import spec_from_text

    return spec_from_text(W2_SPEC.format(theta=theta, psi=psi), source="W2")


def seconds(value: float) -> str:
    return f"{value * 1e3:.2f} ms" if value < 1 else f"{value:.2f} s"


# --------------------------------------------------------------------------- (c) the limit


def rhs_cost(repeats: int = 200_000) -> dict:
    """Seconds per compiled ``engine.dynamics.derivative`` (and per ``mass_and_forcing``) in a tight loop."""
    import numba

    from siro.description import default_robot
    from siro.model.equations import mass_and_forcing
    from siro.simulation import SolverSettings
    from siro.simulation.engine.dynamics import derivative
    from siro.simulation.simulate import engine_inputs

    @numba.njit
    def loop_derivative(n, y, system, active):
        total = 0.0
        for _ in range(n):
            y[0] += 1e-12  # a new state each time, so nothing is hoisted out of the loop
            total += derivative(y, system, active)[5]
        return total

    @numba.njit
    def loop_model(n, y, model, p):
        total = 0.0
        for _ in range(n):
            y[0] += 1e-12
            mass, forcing = mass_and_forcing(model, y[:4], y[4:], p)
            total += mass[1, 1] + forcing[1]
        return total

    inputs = engine_inputs(default_robot(), arms="independent", model="rigid-body", solver=SolverSettings())
    y = np.array([0.04, 0.01, 0.5, 0.6, 0.01, 0.02, 0.1, 0.2])
    system = inputs.system
    arguments = (system, np.ones(4, dtype=np.bool_))
    loop_derivative(10, y, *arguments)
    loop_model(10, y, system.model, system.p)
    best_rhs = best_model = math.inf
    for _ in range(3):
        start = time.perf_counter()
        loop_derivative(repeats, y, *arguments)
        best_rhs = min(best_rhs, (time.perf_counter() - start) / repeats)
        start = time.perf_counter()
        loop_model(repeats, y, system.model, system.p)
        best_model = min(best_model, (time.perf_counter() - start) / repeats)
    return {"derivative_s": best_rhs, "mass_and_forcing_s": best_model, "repeats": repeats}


# --------------------------------------------------------------------------- siro


def siro_w1(robot) -> dict:
    """W1 with simulate() (1000 Hz table) and with the batch engine (metrics only, 200 Hz)."""
    from siro.simulation import SolverSettings, simulate
    from siro.simulation.batch import batch_case, run_batch

    settings = SolverSettings(rtol=W1_RTOL, atol=W1_ATOL)
    theta0 = math.radians(W1_THETA0_DEG)
    def run():
        return simulate(robot, theta0=theta0, duration=DURATION, sample_rate=1000.0, solver=settings)

    run()
    simulate_s, _, result = bench_core.best_of(run, 10)
    case = batch_case(robot, theta0=theta0, duration=DURATION, sample_rate=W2_SAMPLE_RATE, solver=settings)
    run_batch([case])
    batch_s, _, batch = bench_core.best_of(lambda: run_batch([case]), 10)
    reference = simulate(robot, theta0=theta0, duration=DURATION, sample_rate=1000.0,
                         solver=SolverSettings(rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL))
    return {"simulate_s": simulate_s, "batch_s": batch_s, "rhs_evaluations": int(batch.statistics[0, 2]),
            "final_state": result.states[-1].tolist(), "reference_final_state": reference.states[-1].tolist(),
            "error": state_error(result.states[-1], reference.states[-1])}


def state_error(state: np.ndarray, reference: np.ndarray) -> dict:
    """Largest |difference| of the swing angles (theta, psi) and of their rates."""
    difference = np.abs(np.asarray(state) - np.asarray(reference))
    return {"angle_rad": float(difference[[0, 1]].max()), "rate_rad_s": float(difference[[4, 5]].max())}


def siro_sweep_timing(spec, workers: int) -> dict:
    """``run_sweep`` of a SPEC on ``workers`` local processes, writing netCDF (wall time)."""
    import xarray as xr

    from siro.sweeps.backends import LocalProcesses
    from siro.sweeps.runner import run_sweep

    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "w2.nc"
        start = time.perf_counter()
        outcome = run_sweep(spec, path, backend=LocalProcesses(workers))
        wall = time.perf_counter() - start
        with xr.open_dataset(path) as data:
            rhs = data.rhs_evaluations.values
            failed = int((data.error.values != "").sum())
    return {"runs": outcome.done, "workers": workers, "wall_s": wall, "per_run_s": wall / outcome.done,
            "rhs_evaluations_mean": float(rhs.mean()), "failed": failed}


def w2_subset(spec, count: int) -> list[int]:
    """``count`` run indices spread evenly over the W2 grid."""
    return [int(i) for i in np.linspace(0, spec.n_runs - 1, count).round()]


def siro_subset(spec, indices: list[int]) -> dict:
    """The batch engine on some W2 runs in this process (one core), per run."""
    from siro.sweeps.grid import run_chunk

    chunk = (np.array(indices), [spec.run_spec(i) for i in indices])
    run_chunk(spec.robot, spec.outputs, (chunk[0][:1], chunk[1][:1]))
    start = time.perf_counter()
    result = run_chunk(spec.robot, spec.outputs, chunk)
    elapsed = time.perf_counter() - start
    return {"runs": len(indices), "per_run_s": elapsed / len(indices),
            "rhs_evaluations_mean": float(result.rhs_evaluations.mean())}


# --------------------------------------------------------------------------- (a) SciPy


def scipy_baseline(robot, theta0: float, psi0: float, rtol: float, atol: float, sample_rate: float):
    from siro.simulation import SolverSettings
    from siro.simulation.simulate import engine_inputs, sample_times

    settings = SolverSettings(rtol=rtol, atol=atol)
    alpha = robot.arms.release_angle
    arguments = {"y0": np.array([theta0, psi0, alpha, alpha, 0.0, 0.0, 0.0, 0.0]),
                 "times": sample_times(DURATION, sample_rate),
                 "inputs": engine_inputs(robot, arms="independent", model="rigid-body", solver=settings)}
    return bench_core.ScipyBaseline(arguments, settings, "math")


def scipy_w1(robot) -> dict:
    baseline = scipy_baseline(robot, math.radians(W1_THETA0_DEG), 0.0, W1_RTOL, W1_ATOL, 1000.0)
    baseline.run()
    best, _, out = bench_core.best_of(baseline.run, 3)
    return {"best_s": best, "nfev": out["nfev"], "final_state": out["states"][-1].tolist()}


def scipy_w2_subset(spec, indices: list[int]) -> dict:
    baselines = []
    for index in indices:
        run = spec.run_spec(index)
        baselines.append(scipy_baseline(spec.robot, run.theta0, run.psi0, W2_RTOL, W2_ATOL, W2_SAMPLE_RATE))
    baselines[0].run()
    start = time.perf_counter()
    nfev = [baseline.run()["nfev"] for baseline in baselines]
    elapsed = time.perf_counter() - start
    return {"runs": len(indices), "per_run_s": elapsed / len(indices), "nfev_mean": float(np.mean(nfev))}


# --------------------------------------------------------------------------- (b) MuJoCo


def mujoco_rollout(robot, initial: np.ndarray, timestep: float, integrator: str) -> tuple[np.ndarray, float]:
    """States at 20 s (siro's order and coordinates) of runs from ``initial`` (n, 2: theta0, psi0).

    The model is siro's own planar-equivalent MuJoCo model (``siro.engines.mujoco.build_spec``
    with no 3-D body: the stops as validated in docs/3d.md), posed and read back by the engine's
    ``pose`` and ``ModelReader``. One ``rollout`` call per block of steps over all runs (one
    thread); returns the states (n, 8) and the wall time.
    """
    import mujoco
    from mujoco import rollout

    from siro.engines.mujoco import ModelReader, MujocoSettings, build_spec, pose

    spec_model, names = build_spec(robot, None, MujocoSettings(timestep=timestep, integrator=integrator.lower()))
    model = spec_model.compile()
    reader = ModelReader(model, names)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    size = mujoco.mj_stateSize(model, spec)
    states = np.empty((initial.shape[0], size))
    alpha = robot.arms.release_angle
    for row, (theta0, psi0) in enumerate(initial):
        pose(reader, robot, None, np.array([theta0, psi0, alpha, alpha, 0.0, 0.0, 0.0, 0.0]))
        mujoco.mj_getState(model, reader.data, states[row], spec)
    steps = round(DURATION / timestep)
    block = max(1, min(steps, 2_000_000 // initial.shape[0]))
    start = time.perf_counter()
    done = 0
    while done < steps:
        count = min(block, steps - done)
        out, _ = rollout.rollout(model, reader.data, states, nstep=count)
        states = np.ascontiguousarray(out[:, -1])
        done += count
    elapsed = time.perf_counter() - start
    mapped = np.empty((initial.shape[0], 8))
    for row in range(initial.shape[0]):
        mujoco.mj_setState(model, reader.data, states[row], spec)
        mujoco.mj_forward(model, reader.data)
        mapped[row] = reader.planar_state()
    return mapped, elapsed


def mujoco_w1(robot, siro_reference: np.ndarray, steps: tuple[float, ...], reference_step: float) -> dict:
    initial = np.array([[math.radians(W1_THETA0_DEG), 0.0]])
    out = {}
    for integrator in ("RK4", "Euler"):
        reference, reference_s = mujoco_rollout(robot, initial, reference_step, integrator)
        rows = []
        for step in steps:
            state, elapsed = mujoco_rollout(robot, initial, step, integrator)
            rows.append({"step_s": step, "wall_s": elapsed, "per_step_s": elapsed * step / DURATION,
                         "error_vs_own_reference": state_error(state[0], reference[0]),
                         "error_vs_siro_reference": state_error(state[0], siro_reference)})
        out[integrator] = {"rows": rows, "reference_step_s": reference_step, "reference_wall_s": reference_s,
                           "reference_vs_siro_reference": state_error(reference[0], siro_reference)}
    return out


def mujoco_w2_subset(spec, indices: list[int]) -> dict:
    initial = np.array([[spec.run_spec(i).theta0, spec.run_spec(i).psi0] for i in indices])
    out = {}
    for integrator in ("RK4", "Euler"):
        _, elapsed = mujoco_rollout(spec.robot, initial, 1e-3, integrator)
        out[integrator] = {"runs": len(indices), "step_s": 1e-3, "per_run_s": elapsed / len(indices)}
    return out


# --------------------------------------------------------------------------- report


def report(r: dict) -> None:
    m = r["machine"]
    print(f"\nmachine: {m['cpu']}, {m['usable_cores']} usable cores, load average at start {r['load_average']}; "
          f"Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, numba {m['numba']}, "
          f"mujoco {r['mujoco_version']}")
    source = r["source"]
    print(f"siro: commit {source['commit']}" + (" with local modifications" if source["modified"] else ""))

    c = r["rhs"]
    print(f"\n(c) one compiled right-hand side (engine.dynamics.derivative, tight loop): {c['derivative_s'] * 1e6:.3f} us "
          f"(of which mass_and_forcing {c['mass_and_forcing_s'] * 1e6:.3f} us)")

    w1 = r["w1"]
    limit_w1 = w1["siro"]["rhs_evaluations"] * c["derivative_s"]
    print(f"\nW1: one 20 s run, theta0 = {W1_THETA0_DEG} deg, rtol {W1_RTOL:g}")
    print(f"  siro simulate() (1000 Hz table)        {seconds(w1['siro']['simulate_s']):>10}")
    print(f"  siro batch engine (metrics only)       {seconds(w1['siro']['batch_s']):>10}   "
          f"{w1['siro']['rhs_evaluations']} rhs evals")
    print(f"  (c) limit: rhs evals x rhs cost         {seconds(limit_w1):>10}   siro batch / limit = "
          f"{w1['siro']['batch_s'] / limit_w1:.2f}")
    print(f"  (a) scipy DOP853 + lambdify[math]      {seconds(w1['scipy']['best_s']):>10}   "
          f"{w1['scipy']['nfev']} rhs evals; x{w1['scipy']['best_s'] / w1['siro']['batch_s']:.1f} siro batch")
    error = w1["siro"]["error"]
    print(f"  siro accuracy at 20 s vs siro rtol 1e-13: angles {error['angle_rad']:.2e} rad, "
          f"rates {error['rate_rad_s']:.2e} rad/s")
    for integrator, block in w1["mujoco"].items():
        print(f"  (b) MuJoCo rollout, {integrator} (reference: {integrator} at {block['reference_step_s']:g} s, "
              f"{seconds(block['reference_wall_s'])}; it differs from siro's rigid reference by "
              f"{block['reference_vs_siro_reference']['angle_rad']:.2e} rad)")
        for row in block["rows"]:
            own, siro = row["error_vs_own_reference"], row["error_vs_siro_reference"]
            print(f"      step {row['step_s']:8.0e} s {seconds(row['wall_s']):>10} "
                  f"({row['per_step_s'] * 1e6:.2f} us/step)  error vs own reference {own['angle_rad']:.2e} rad "
                  f"{own['rate_rad_s']:.2e} rad/s; vs siro's {siro['angle_rad']:.2e} rad")

    w2 = r["w2"]
    one, two, full = w2["siro_one_worker"], w2["siro_two_workers"], w2["siro_full"]
    print(f"\nW2: 10,000 runs (100 x 100), rtol {W2_RTOL:g}, metrics only")
    print(f"  siro, {full['workers']} workers, all {full['runs']} runs (run_sweep, netCDF): "
          f"{seconds(full['wall_s'])} wall, {full['per_run_s'] * 1e3:.2f} ms/run, "
          f"{full['rhs_evaluations_mean']:.0f} rhs evals/run, {full['failed']} failed")
    print(f"  siro on the {one['runs']}-run sub-grid: 1 worker {seconds(one['wall_s'])} "
          f"({one['per_run_s'] * 1e3:.2f} ms/run/core), 2 workers {seconds(two['wall_s'])}: "
          f"speed-up {one['wall_s'] / two['wall_s']:.2f}x")
    limit = full["rhs_evaluations_mean"] * c["derivative_s"]
    print(f"  (c) limit per run: {full['rhs_evaluations_mean']:.0f} x {c['derivative_s'] * 1e6:.3f} us = "
          f"{limit * 1e3:.2f} ms; siro per run per core / limit = {one['per_run_s'] / limit:.2f}")
    sub, scipy = w2["siro_subset"], w2["scipy_subset"]
    print(f"  (a) scipy on {scipy['runs']} evenly spread runs: {scipy['per_run_s'] * 1e3:.1f} ms/run "
          f"({scipy['nfev_mean']:.0f} rhs evals); siro on the same runs {sub['per_run_s'] * 1e3:.2f} ms/run: "
          f"x{scipy['per_run_s'] / sub['per_run_s']:.1f}; extrapolated to 10,000 runs: "
          f"{scipy['per_run_s'] * 1e4:.0f} s on one core")
    for integrator, block in w2["mujoco_subset"].items():
        print(f"  (b) MuJoCo {integrator} at 1 ms on {block['runs']} runs: {block['per_run_s'] * 1e3:.1f} ms/run, "
              f"x{block['per_run_s'] / one['per_run_s']:.1f} siro per core; extrapolated to 10,000 runs: "
              f"{block['per_run_s'] * 1e4:.0f} s")
    goals = r["goals"]
    print("\ngoals")
    for name, goal in goals.items():
        print(f"  {name:58s} {goal['value']:8.2f} (goal {goal['goal']}) {'met' if goal['met'] else 'MISSED'}")


def matched_accuracy(r: dict) -> dict:
    """MuJoCo's W1 cost at siro's W1 accuracy, or a lower bound when no step tried reaches it.

    The accuracy is the angle error at 20 s, each engine against its own tight reference.
    For each integrator: the cheapest step whose error is at most siro's; if none is, the
    cost at the smallest step tried bounds the cost at matched accuracy from below.
    """
    target = r["w1"]["siro"]["error"]["angle_rad"]
    best = None
    for integrator, block in r["w1"]["mujoco"].items():
        rows = sorted(block["rows"], key=lambda row: row["wall_s"])
        good = [row for row in rows if row["error_vs_own_reference"]["angle_rad"] <= target]
        row, bound = (good[0], False) if good else (rows[-1], True)
        candidate = {"integrator": integrator, "step_s": row["step_s"], "wall_s": row["wall_s"],
                     "lower_bound": bound, "ratio": row["wall_s"] / r["w1"]["siro"]["batch_s"]}
        if best is None or candidate["ratio"] < best["ratio"]:
            best = candidate
    return best


def goals(r: dict) -> dict:
    w2, c = r["w2"], r["rhs"]
    one = w2["siro_one_worker"]
    limit = w2["siro_full"]["rhs_evaluations_mean"] * c["derivative_s"]
    scipy_ratio = w2["scipy_subset"]["per_run_s"] / w2["siro_subset"]["per_run_s"]
    matched = matched_accuracy(r)
    speedup = one["wall_s"] / w2["siro_two_workers"]["wall_s"]
    return {
        "W2 vs (a) scipy, per run per core (x)": {"value": scipy_ratio, "goal": ">= 100", "met": scipy_ratio >= 100},
        "vs (b) MuJoCo at matched accuracy, W1 (x" + (", a lower bound)" if matched["lower_bound"] else ")"): {
            "value": matched["ratio"], "goal": ">= 10", "met": matched["ratio"] >= 10, **matched},
        "W2 siro per run per core / (c) limit": {"value": one["per_run_s"] / limit, "goal": "<= 2",
                                                 "met": one["per_run_s"] / limit <= 2},
        "W2 2 workers / 1 worker (x)": {"value": speedup, "goal": ">= 1.8", "met": speedup >= 1.8},
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=pathlib.Path, help="also write every number as JSON to this path")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke test: a 10 x 10 W2, fewer subset runs, MuJoCo at 1 ms and 0.1 ms only")
    options = parser.parse_args(argv)
    import mujoco

    from siro.description import default_robot

    started = time.perf_counter()
    robot = default_robot()
    results = {"machine": bench_core.machine_description(), "source": bench_core.source_state(),
               "load_average": os.getloadavg(), "mujoco_version": mujoco.__version__, "quick": options.quick}
    results["rhs"] = rhs_cost()
    siro = siro_w1(robot)
    results["w1"] = {"siro": siro, "scipy": scipy_w1(robot),
                     "mujoco": mujoco_w1(robot, np.array(siro["reference_final_state"]),
                                         (1e-3, 5e-4) if options.quick else (1e-3, 1e-4, 2e-5),
                                         1e-4 if options.quick else MUJOCO_REFERENCE_STEP)}
    full = w2_spec(10, 10) if options.quick else w2_spec()
    sub_grid = w2_spec(10, 10) if options.quick else w2_spec(40, 25)
    spread = w2_spec()
    siro_sweep_timing(w2_spec(2, 1), 1)  # warm-up: imports and file writing, not timed
    results["w2"] = {
        "siro_one_worker": siro_sweep_timing(sub_grid, 1),
        "siro_two_workers": siro_sweep_timing(sub_grid, 2),
        "siro_full": siro_sweep_timing(full, 2),
        "siro_subset": siro_subset(spread, w2_subset(spread, 4 if options.quick else 20)),
        "scipy_subset": scipy_w2_subset(spread, w2_subset(spread, 4 if options.quick else 20)),
        "mujoco_subset": mujoco_w2_subset(spread, w2_subset(spread, 10 if options.quick else 100)),
    }
    results["goals"] = goals(results)
    results["wall_s"] = time.perf_counter() - started
    report(results)
    print(f"\nbenchmark wall time: {results['wall_s']:.0f} s")
    if options.json:
        options.json.parent.mkdir(parents=True, exist_ok=True)
        options.json.write_text(json.dumps(results, indent=2, default=bench_core._json_default) + "\n")
        print(f"wrote {options.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
