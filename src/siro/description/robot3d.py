"""The robot and its 3-D description, loaded together.

The 3-D dataclasses, their keys and their validation are in
:mod:`siro.description.body3d`; the planar robot, which holds them, is in
:mod:`siro.description.robot`. This module sits above both, so that neither
imports the other back.
"""

from __future__ import annotations

import os

from siro.description.body3d import Body3D, body3d_of
from siro.description.robot import Robot, load_robot

__all__ = ["load_robot3d"]


def load_robot3d(path: str | os.PathLike[str] | None = None) -> tuple[Robot, Body3D]:
    """Load a robot file and its 3-D description (:func:`body3d_of`).

    Parameters
    ----------
    path : str, os.PathLike or None, optional
        The file; ``None`` gives the default robot.

    Returns
    -------
    robot : Robot
    body : Body3D

    Raises
    ------
    DescriptionError
        As :func:`~siro.description.robot.load_robot`.
    """
    robot = load_robot(path)
    return robot, body3d_of(robot)
