"""MuJoCo speed and accuracy: python benchmarks/bench_mujoco.py (about a minute on two cores).

Reports MuJoCo steps per second (the bare ``rollout`` loop, no recording) for the
planar-equivalent and the full model, and, for the planar-equivalent model against a
planar reference at rtol 1e-12, the largest angle error at t = 1, 3 and 6 s and the
opening-time error of each engine setting against its wall time, so that the two
engines are compared at matched wall time. Prints a Markdown section.
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np
from mujoco import rollout

import siro
from siro.description.body3d import default_body3d
from siro.engines.mujoco import MujocoSettings, build_spec, simulate_mujoco
from siro.simulation import SolverSettings

THETA0 = math.radians(2.5)
DURATION = 6.0
STEPS = 20_000


def best_of(function, repeats: int = 3) -> tuple[float, object]:
    best, value = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return best, value


def steps_per_second(robot, body) -> float:
    spec, _ = build_spec(robot, body, MujocoSettings())
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    bits = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, bits))
    mujoco.mj_getState(model, data, state, bits)
    seconds, _ = best_of(lambda: rollout.rollout(model, data, state, nstep=STEPS))
    return STEPS / seconds


def errors(result, reference) -> tuple[float, float]:
    angle = max(np.abs(result.states[int(t * 1000), :4] - reference.states[int(t * 1000), :4]).max()
                for t in (1.0, 3.0, 6.0))
    opening = max(abs(result.opening_times()[arm] - reference.opening_times()[arm]) for arm in (1, 2))
    return math.degrees(angle), opening


def main() -> None:
    robot = siro.default_robot()
    reference = siro.simulate(robot, theta0=THETA0, duration=DURATION, solver=SolverSettings(rtol=1e-12, atol=1e-14))
    rows = []
    for rtol in (1e-6, 1e-8, 1e-10):
        solver = SolverSettings(rtol=rtol, atol=min(1e-12, rtol / 100))
        seconds, result = best_of(lambda: siro.simulate(robot, theta0=THETA0, duration=DURATION, solver=solver))
        rows.append((f"planar engine, rtol {rtol:.0e}", seconds, *errors(result, reference)))
    for dt in (1e-3, 5e-4, 2e-4, 1e-4, 5e-5):
        settings = MujocoSettings(timestep=dt, stop_timeconst=2 * dt, cable_timeconst=2 * dt)
        seconds, run = best_of(lambda: simulate_mujoco(robot, theta0=THETA0, duration=DURATION, settings=settings),
                               repeats=1)
        rows.append((f"MuJoCo planar-equivalent, dt {dt:.0e}", seconds, *errors(run.result, reference)))
    full_seconds, _ = best_of(lambda: simulate_mujoco(robot, default_body3d(robot), theta0=THETA0, duration=DURATION),
                              repeats=1)
    print("## MuJoCo engine (`benchmarks/bench_mujoco.py`)\n")
    print(f"Bare MuJoCo stepping (`mujoco.rollout`, {STEPS} steps, best of 3, timestep 1e-4 s):\n")
    print("| model | steps/s | simulated s per wall s |\n|---|---:|---:|")
    for label, body in (("planar-equivalent (5 dof)", None), ("full robot (19 dof, wall)", default_body3d(robot))):
        rate = steps_per_second(robot, body)
        print(f"| {label} | {rate:,.0f} | {rate * 1e-4:.1f} |")
    print(f"\nA whole 6 s run of the full robot with recording at 1 kHz: {full_seconds:.2f} s.\n")
    print("Error against the planar engine at rtol 1e-12 (default robot, theta0 = 2.5 deg, 6 s; "
          "largest angle error at t = 1, 3, 6 s; largest opening-time error; wall time of the whole run):\n")
    print("| engine | wall time (s) | angle error (deg) | opening-time error (s) |\n|---|---:|---:|---:|")
    for label, seconds, angle, opening in rows:
        print(f"| {label} | {seconds:.3f} | {angle:.1e} | {opening:.1e} |")


if __name__ == "__main__":
    main()
