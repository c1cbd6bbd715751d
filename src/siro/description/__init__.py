"""What the user describes: the robot, validated from TOML into frozen dataclasses.

:mod:`siro.description.robot` holds the dataclasses and their loading and
validation; :mod:`siro.description.mass_properties` derives the body's centre of
mass and inertia from them. SI units throughout, angles in radians (degrees only
in the TOML file).
"""

from siro.description.errors import DescriptionError
from siro.description.mass_properties import (
    body_mass,
    centre_of_mass,
    hook_to_centre_of_mass,
    inertia_about_centre_of_mass,
    inertia_about_hook,
    paper_inertia_eq5,
    sign_change_angle,
    total_mass,
)
from siro.description.robot import (
    CONTACT_MODELS,
    DEFAULT_ROBOT_PATH,
    Arms,
    Cable,
    Contact,
    Damping,
    Platform,
    Robot,
    default_robot,
    load_robot,
    robot_from_dict,
)

__all__ = [
    "CONTACT_MODELS",
    "DEFAULT_ROBOT_PATH",
    "Arms",
    "Cable",
    "Contact",
    "DescriptionError",
    "Damping",
    "Platform",
    "Robot",
    "body_mass",
    "centre_of_mass",
    "default_robot",
    "hook_to_centre_of_mass",
    "inertia_about_centre_of_mass",
    "inertia_about_hook",
    "load_robot",
    "paper_inertia_eq5",
    "robot_from_dict",
    "sign_change_angle",
    "total_mass",
]
