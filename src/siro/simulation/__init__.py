"""Time: the hybrid integrator, contact laws, events and the result object.

The names below are imported on first use (PEP 562): a module beside them that needs
no engine (:mod:`~siro.simulation.settings`, :mod:`~siro.simulation.io`) loads
without numba, which costs a command line that only checks its options or prints its
help half a second.
"""

from __future__ import annotations

import sys
import types
from typing import TYPE_CHECKING, Any

from siro._lazy import lazy_names

if TYPE_CHECKING:
    from siro.simulation.result import COLUMNS, Event, SimulationResult, read_result
    from siro.simulation.settings import SolverSettings
    from siro.simulation.simulate import (
        PenetrationWarning,
        SimulationError,
        SiroWarning,
        simulate,
    )

#: Each public name and the module that defines it.
_HOMES: dict[str, str] = {
    "COLUMNS": "siro.simulation.result",
    "Event": "siro.simulation.result",
    "SimulationResult": "siro.simulation.result",
    "read_result": "siro.simulation.result",
    "SolverSettings": "siro.simulation.settings",
    "PenetrationWarning": "siro.simulation.simulate",
    "SimulationError": "siro.simulation.simulate",
    "SiroWarning": "siro.simulation.simulate",
    "simulate": "siro.simulation.simulate",
}

__all__ = ["COLUMNS", "Event", "PenetrationWarning", "SimulationError", "SimulationResult", "SiroWarning",
           "SolverSettings", "read_result", "simulate"]


__getattr__, __dir__ = lazy_names(__name__, _HOMES)


class _Package(types.ModuleType):
    """This package's type: its name ``simulate`` is the function, never the submodule of that name."""

    def __setattr__(self, name: str, value: Any) -> None:
        # Python binds a submodule to its name in the package once it is loaded; loaded by
        # anyone (``from siro.simulation.simulate import prepare_run``), it would make
        # ``from siro.simulation import simulate`` the module, not the function
        if name == "simulate" and isinstance(value, types.ModuleType):
            value = value.simulate
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
