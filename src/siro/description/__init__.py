"""What the user describes: the robot, its 3-D body and the silo, validated from TOML into frozen dataclasses.

:mod:`siro.description.robot` holds the planar robot, :mod:`~siro.description.body3d`
its 3-D sections and :mod:`~siro.description.silo` the silo; each key is declared once
(:mod:`~siro.description.keys`) and checked by :mod:`~siro.description.rules`.
:mod:`siro.description.mass_properties` derives the body's centre of mass and inertia.
SI units throughout, angles in radians (degrees only in the TOML file). The most used
names are re-exported here.
"""

from siro.description.errors import DescriptionError
from siro.description.robot import (
    DEFAULT_ROBOT_PATH,
    Robot,
    default_robot,
    load_robot,
    robot_from_dict,
)

__all__ = ["DEFAULT_ROBOT_PATH", "DescriptionError", "Robot", "default_robot", "load_robot", "robot_from_dict"]
