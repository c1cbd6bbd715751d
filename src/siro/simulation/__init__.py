"""Time: the hybrid integrator, contact laws, events and the result object."""

from siro.simulation.result import COLUMNS, Event, SimulationResult, read_result
from siro.simulation.simulate import (
           PenetrationWarning,
           SimulationError,
           SiroWarning,
           SolverSettings,
           simulate,
)

__all__ = ["COLUMNS", "Event", "PenetrationWarning", "SimulationError", "SimulationResult", "SiroWarning",
           "SolverSettings", "read_result", "simulate"]
