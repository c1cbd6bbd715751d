"""What the actuators apply: the generalised forces of ``System.drive`` on the four coordinates.

Read by every right-hand side of the engine (:mod:`siro.simulation.engine.dynamics`,
and :mod:`siro.simulation.engine.wall` where it solves for accelerations itself); a
controller's ticks write ``System.drive`` (:mod:`siro.simulation.engine.controller`).
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import LEAF, mass_and_forcing
from siro.model.generated import rigid_body
from siro.simulation.engine.records import System


@numba.njit(**LEAF)
def driven(system: System) -> bool:
    """Whether an actuator acts now (``system.drive`` is not all zero)."""
    drive = system.drive
    return drive[0] != 0.0 or drive[1] != 0.0 or drive[2] != 0.0


@numba.njit(**LEAF)
def drive_forces(y: np.ndarray, system: System, out: np.ndarray) -> None:
    """The actuators' generalised forces on the four coordinates into ``out[:4]``, N m.

    A hinge torque acts on its arm's angle alone; the hanging point's acceleration
    ``a`` acts as the horizontal tilt of gravity ``-a`` on every body, i.e. ``-a``
    times the actuated mass matrix's ``x_p`` column
    (:func:`siro.model.generated.rigid_body.trolley_coupling`; the rigid-body model).
    """
    drive = system.drive
    if drive[2] != 0.0:
        rigid_body.trolley_coupling(y, system.p, out)
        for i in range(4):
            out[i] *= -drive[2]
    else:
        for i in range(4):
            out[i] = 0.0
    out[2] += drive[0]
    out[3] += drive[1]


@numba.njit(cache=True)
def driven_mass_and_forcing(y: np.ndarray, system: System) -> tuple[np.ndarray, np.ndarray]:
    """``(M, f)`` in the four coordinates at ``y``, the actuators' forces in ``f``: for the
    solves in full coordinates (a point held on the wall)."""
    mass, forcing = mass_and_forcing(system.model, y[:4], y[4:], system.p)
    if driven(system):
        applied = np.empty(4)
        drive_forces(y, system, applied)
        forcing += applied
    return mass, forcing
