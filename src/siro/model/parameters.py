"""The numeric parameter vector shared by the derivation and the generated code.

The order of :data:`PARAMETER_NAMES` is the contract between the sympy derivation
(which generates code reading ``p[i]``) and the simulation (which builds ``p`` from a
:class:`~siro.description.Robot`). Changing it makes the generated code stale, which
``tests/model/test_generated.py`` detects.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from siro.description import Robot

PARAMETER_NAMES: tuple[str, ...] = (
    "gravity",
    "cable_length",
    "hook_mass",
    "platform_mass",
    "platform_inertia",
    "hinge_depth",
    "hinge_offset",
    "cm_depth",
    "arm_mass",
    "arm_length",
    "arm_inertia",
    "pivot_damping",
    "hook_damping",
    "arm_damping",
)


def parameter_vector(robot: Robot) -> np.ndarray:
    """Pack a robot description into the flat vector the generated code reads.

    Parameters
    ----------
    robot : Robot
        The validated description (SI units).

    Returns
    -------
    numpy.ndarray, shape (14,)
        Values in the order of :data:`PARAMETER_NAMES`.
    """
    values = {
        "gravity": robot.gravity,
        "cable_length": robot.cable.length,
        "hook_mass": robot.cable.hook_mass,
        "platform_mass": robot.platform.mass,
        "platform_inertia": robot.platform.inertia,
        "hinge_depth": robot.platform.hinge_depth,
        "hinge_offset": robot.platform.hinge_offset,
        "cm_depth": robot.platform.cm_depth,
        "arm_mass": robot.arms.mass,
        "arm_length": robot.arms.length,
        "arm_inertia": robot.arms.inertia,
        "pivot_damping": robot.damping.pivot,
        "hook_damping": robot.damping.hook,
        "arm_damping": robot.damping.arms,
    }
    return np.array([values[name] for name in PARAMETER_NAMES], dtype=np.float64)
