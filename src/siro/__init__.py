"""siro: modelling, simulation and analysis of SIRO, the suspended silo-cleaning robot.

The public API::

    import siro
    robot = siro.default_robot()                 # or siro.load_robot("robot.toml")
    silo = siro.default_silo()                   # or siro.load_silo("silo.toml")
    result = siro.simulate(robot, theta0=0.0436, silo=silo)  # radians inside, SI units
    result.to_dataframe(); result.to_netcdf("run.nc"); result.plot("run.png")
"""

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

__all__ = [
    "DescriptionError", "Robot", "Silo", "SimulationError", "SimulationResult", "SolverSettings", "default_robot",
    "default_silo", "load_robot", "load_silo", "read_result", "robot_from_dict", "simulate",
]
__version__ = "0.1.0"
