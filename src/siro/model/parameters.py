"""The numeric parameter vector shared by the derivation and the generated code.

The order of :data:`PARAMETER_NAMES` is the contract between the sympy derivation
(which generates code reading ``p[i]``) and the simulation (which builds ``p`` from a
:class:`~siro.description.Robot`). Changing it makes the generated code stale, which
``tests/model/test_derivation.py`` detects.
"""

from __future__ import annotations

import operator
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from siro.description import Robot

#: Each parameter of the model, in the generated code's order: its symbol name and the
#: dotted robot key (as in the robot file) it is read from.
PARAMETERS: tuple[tuple[str, str], ...] = (
    ("gravity", "gravity"),
    ("cable_length", "cable.length"),
    ("hook_mass", "cable.hook_mass"),
    ("platform_mass", "platform.mass"),
    ("platform_inertia", "platform.inertia"),
    ("hinge_depth", "platform.hinge_depth"),
    ("hinge_offset", "platform.hinge_offset"),
    ("cm_depth", "platform.cm_depth"),
    ("arm_mass", "arms.mass"),
    ("arm_length", "arms.length"),
    ("arm_inertia", "arms.inertia"),
    ("pivot_damping", "damping.pivot"),
    ("hook_damping", "damping.hook"),
    ("arm_damping", "damping.arms"),
)
PARAMETER_NAMES: tuple[str, ...] = tuple(name for name, _ in PARAMETERS)
_READERS = tuple(operator.attrgetter(key) for _, key in PARAMETERS)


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
    return np.array([read(robot) for read in _READERS], dtype=np.float64)
