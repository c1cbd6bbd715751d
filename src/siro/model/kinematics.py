"""Where the planar robot's points are: the forward kinematics of ``docs/model.md`` section 2.

One place for the geometry that the animation, the deployment checks and the wall
clearances all read. Conventions: ``x`` right, ``y`` up, the cable pivot O0 at the
origin; the hook ``O1 = l (sin theta, -cos theta)``; the body's down vector
``d = (sin psi, -cos psi)``, up ``u = -d`` and lateral ``e = (cos psi, sin psi)``; the
hinges at ``O1 + a d +- b e``; arm 1 along ``cos(alpha1) u + sin(alpha1) e`` from the
``+b`` hinge, arm 2 along ``cos(alpha2) u - sin(alpha2) e`` from the ``-b`` hinge, both
of length ``L``. Every function broadcasts over leading dimensions; the last axis of a
point is ``(x, y)`` in m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from siro.description import Robot

__all__ = ["ArmGeometry", "arm_points", "body_axes", "hook_position", "robot_points"]


@dataclass(frozen=True)
class ArmGeometry:
    """Where a body carries its two arms.

    Attributes
    ----------
    hinge_depth : float
        Distance *a* from the body's top point down its axis to the hinges, m.
    hinge_offset : float
        Lateral distance *b* of each hinge from the axis, m.
    arm_length : float
        Hinge to tip, m.
    """

    hinge_depth: float
    hinge_offset: float
    arm_length: float

    @classmethod
    def of(cls, robot: Robot) -> ArmGeometry:
        """The planar description's arm geometry."""
        return cls(robot.platform.hinge_depth, robot.platform.hinge_offset, robot.arms.length)


def _pair(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    return np.stack([first, second], axis=-1)


def hook_position(cable_length: float, theta: np.ndarray) -> np.ndarray:
    """The hook O1 at cable angle ``theta`` (rad): shape ``theta.shape + (2,)``, m."""
    theta = np.asarray(theta, dtype=float)
    return cable_length * _pair(np.sin(theta), -np.cos(theta))


def body_axes(psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The body's unit vectors down ``d`` and lateral ``e`` at tilt ``psi`` (rad)."""
    psi = np.asarray(psi, dtype=float)
    return _pair(np.sin(psi), -np.cos(psi)), _pair(np.cos(psi), np.sin(psi))


def arm_points(top: np.ndarray, down: np.ndarray, lateral: np.ndarray, alpha1: np.ndarray,
               alpha2: np.ndarray, geometry: ArmGeometry) -> dict[str, np.ndarray]:
    """The axis point at the hinges' depth, both hinges and both arm tips of one body.

    Parameters
    ----------
    top : ndarray, shape (..., 2)
        The body's top point on its axis (the hook O1 for the planar robot), m.
    down, lateral : ndarray, shape (..., 2)
        The body's unit vectors (:func:`body_axes`).
    alpha1, alpha2 : ndarray, shape (...)
        Opening angles of arm 1 (on the ``+e`` side) and arm 2, rad.
    geometry : ArmGeometry

    Returns
    -------
    dict of str to ndarray, each of shape (..., 2)
        ``"hinge_depth"``, ``"hinge1"``, ``"hinge2"``, ``"tip1"``, ``"tip2"``, m.
    """
    axis_point = top + geometry.hinge_depth * down
    points = {"hinge_depth": axis_point}
    for arm, sign, alpha in ((1, 1.0, alpha1), (2, -1.0, alpha2)):
        alpha = np.asarray(alpha, dtype=float)[..., np.newaxis]
        hinge = axis_point + sign * geometry.hinge_offset * lateral
        points[f"hinge{arm}"] = hinge
        points[f"tip{arm}"] = hinge + geometry.arm_length * (-np.cos(alpha) * down + sign * np.sin(alpha) * lateral)
    return points


def robot_points(robot: Robot, states: np.ndarray) -> dict[str, np.ndarray]:
    """The points of the planar robot for one state or many.

    Parameters
    ----------
    robot : Robot
        Supplies the cable length ``l``, the hinge depth ``a`` and offset ``b`` and the
        arm length ``L`` (m).
    states : ndarray, shape (..., 4) or (..., 8)
        ``theta, psi, alpha1, alpha2`` (rad) first; any rates after them are ignored.

    Returns
    -------
    dict of str to ndarray, each of shape (..., 2)
        Positions (x, y) in m, origin at the cable pivot O0, ``y`` up: ``"hook"`` (O1),
        ``"hinge_depth"`` (the point on the body axis at depth ``a``), ``"hinge1"`` and
        ``"hinge2"`` (at ``+b`` and ``-b``), ``"tip1"`` and ``"tip2"`` (the arms' free ends).
    """
    states = np.asarray(states, dtype=float)
    theta, psi, alpha1, alpha2 = (states[..., i] for i in range(4))
    hook = hook_position(robot.cable.length, theta)
    down, lateral = body_axes(psi)
    return {"hook": hook, **arm_points(hook, down, lateral, alpha1, alpha2, ArmGeometry.of(robot))}
