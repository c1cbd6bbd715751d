"""Closed-loop cost: a controlled 20 s run against the passive run, measured in the same process.

Issue 13 asks that a closed-loop run cost at most 3x the passive one. Each case is the
default robot, theta0 = 2.5 deg, psi0 = 0, independent arms, 20 s, 100 Hz output, in the
default silo and in free space; ``simulate()`` as a user calls it, warm, best of N. The
controlled cases are the strategies of :mod:`siro.control.strategies` at their 100 Hz
default and the combined strategy at 50 and 25 Hz, with the peak |psi| each reaches
(the price of a slower controller).

Run ``python benchmarks/bench_control.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np

from siro.control.strategies import STRATEGIES
from siro.description import default_robot
from siro.simulation import simulate

THETA0 = math.radians(2.5)


def best_time(run, repeats: int) -> float:
    """Best wall-clock seconds of ``run()`` over ``repeats`` calls, after one warm-up."""
    run()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    repeats = parser.parse_args().repeats
    robot = default_robot()
    cases = [(name, strategy) for name, strategy in STRATEGIES.items() if name != "passive"]
    cases += [(f"combined at {1 / period:g} Hz", dataclasses.replace(STRATEGIES["combined"], period=period))
              for period in (0.02, 0.04)]
    for wall in (True, False):
        where = "default silo" if wall else "free space"

        def passive_run(wall=wall):
            return simulate(robot, theta0=THETA0, duration=20.0, sample_rate=100.0, wall=wall)

        passive = best_time(passive_run, repeats)
        print(f"\n{where}: passive {passive * 1e3:.2f} ms")
        print(f"{'strategy':24s} {'ms':>8s} {'x passive':>10s} {'steps':>6s} {'peak |psi| deg':>15s}")
        for name, strategy in cases:
            law = strategy.law(robot)

            def controlled(law=law, wall=wall):
                return simulate(robot, theta0=THETA0, duration=20.0, sample_rate=100.0, wall=wall, controller=law)

            seconds = best_time(controlled, repeats)
            result = controlled()
            peak = math.degrees(float(np.abs(result["psi"]).max()))
            print(f"{name:24s} {seconds * 1e3:8.2f} {seconds / passive:10.2f} "
                  f"{result.statistics['accepted_steps']:6d} {peak:15.2f}")


if __name__ == "__main__":
    main()
