"""Write the states and event records of seven free-space runs, to compare two trees bit for bit.

How ``--no-wall`` was shown to reproduce the engine of before the wall (issue 11): run
this once with each tree's source and compare the two files::

    PYTHONPATH=OLD/src python benchmarks/free_space_runs.py old.npz
    python benchmarks/free_space_runs.py new.npz --no-wall
    python -c "import numpy as np; a, b = np.load('old.npz'), np.load('new.npz'); \\
               print(all(np.array_equal(a[k], b[k]) for k in a.files))"

The runs: the default robot at theta0 = 3 deg, psi0 = 1 deg for 15 s, each arm mode with
rigid and compliant contact, and the paper's model (symmetric arms) for 8 s.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import siro


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="the .npz file to write")
    parser.add_argument("--no-wall", action="store_true", help="pass wall=False (a siro that has the wall)")
    options = parser.parse_args()
    free = {"wall": False} if options.no_wall else {}
    robot = siro.default_robot()
    arrays = {}
    for arms in ("independent", "symmetric", "fixed"):
        for contact in ("rigid", "compliant"):
            run = siro.simulate(robot.replace(**{"contact.model": contact}), theta0=math.radians(3.0),
                                psi0=math.radians(1.0), arms=arms, duration=15.0, **free)
            arrays[f"{arms}_{contact}_states"] = run.states
            arrays[f"{arms}_{contact}_events"] = np.array([[e.time, e.energy_lost] for e in run.events])
    paper = siro.simulate(robot, theta0=0.05, arms="symmetric", model="paper", duration=8.0, **free)
    arrays["paper_states"] = paper.states
    np.savez(options.out, **arrays)


if __name__ == "__main__":
    main()
