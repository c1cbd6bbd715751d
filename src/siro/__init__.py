"""siro: modelling, simulation and analysis of SIRO, the suspended silo-cleaning robot.

The public API::

    import siro
    robot = siro.default_robot()                 # or siro.load_robot("robot.toml")
    silo = siro.default_silo()                   # or siro.load_silo("silo.toml")
    result = siro.simulate(robot, theta0=0.0436, silo=silo)  # radians inside, SI units
    result.to_dataframe(); result.to_netcdf("run.nc"); result.plot("run.png")
    law = siro.control.design(robot, "combined")  # a controller (siro.control.STRATEGIES)
    controlled = siro.simulate(robot, theta0=0.0436, controller=law); controlled.actuation

The names are imported on first use (PEP 562), so that ``import siro`` and the
command line's help and checks load neither numpy nor numba; ``siro.simulate`` loads
the engine the first time it is looked up.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from siro._lazy import lazy_names

if TYPE_CHECKING:
    from siro.description import (
        DescriptionError,
        Robot,
        default_robot,
        load_robot,
        robot_from_dict,
    )
    from siro.description.silo import Silo, default_silo, load_silo
    from siro.simulation import (
        SimulationError,
        SimulationResult,
        SolverSettings,
        read_result,
        simulate,
    )

#: Each public name and the module that defines it.
_HOMES: dict[str, str] = {
    "DescriptionError": "siro.description",
    "Robot": "siro.description",
    "default_robot": "siro.description",
    "load_robot": "siro.description",
    "robot_from_dict": "siro.description",
    "Silo": "siro.description.silo",
    "default_silo": "siro.description.silo",
    "load_silo": "siro.description.silo",
    "SimulationError": "siro.simulation",
    "SimulationResult": "siro.simulation",
    "SolverSettings": "siro.simulation",
    "read_result": "siro.simulation",
    "simulate": "siro.simulation",
    "control": "siro.control",
}

__all__ = [
    "DescriptionError", "Robot", "Silo", "SimulationError", "SimulationResult", "SolverSettings", "control",
    "default_robot", "default_silo", "load_robot", "load_silo", "read_result", "robot_from_dict", "simulate",
]
__version__ = "0.1.0"


__getattr__, __dir__ = lazy_names(__name__, _HOMES)
