"""Settings of the planar engine's integrator: :class:`SolverSettings`.

Apart from :mod:`siro.simulation.simulate` so that the result and its files
(:mod:`siro.simulation.result`, :mod:`siro.simulation.io`) can name the settings
without importing the entry point that builds results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SolverSettings:
    """Integrator settings.

    Attributes
    ----------
    rtol, atol : float
        Relative and absolute local error tolerances of DOP853 (states in rad, rad/s).
    first_step, max_step : float
        Initial and largest step, s. The largest step also bounds how short an
        excursion between two crossings of a stop can be and still be seen.
    max_steps : int
        Accepted plus rejected steps before giving up.
    lock_velocity : float
        Rigid contact: a rebound slower than this (rad/s) is made plastic and the arm
        locks on the stop, ending a Zeno sequence of bounces.
    event_capacity : int
        Most events recorded in one run.
    """

    rtol: float = 1e-10
    atol: float = 1e-12
    first_step: float = 1e-4
    max_step: float = 0.1
    max_steps: int = 10_000_000
    lock_velocity: float = 1e-3
    event_capacity: int = 10_000

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "first_step", "max_step", "lock_velocity"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"solver.{name} = {value!r}: must be a positive finite number")
        if not 1e-14 <= self.rtol < 1:
            raise ValueError(f"solver.rtol = {self.rtol!r}: must lie in [1e-14, 1)")
        for name in ("max_steps", "event_capacity"):
            if getattr(self, name) < 1:
                raise ValueError(f"solver.{name} = {getattr(self, name)!r}: must be a positive integer")
