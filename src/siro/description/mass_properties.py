"""Mass properties of the robot body as functions of the arm opening angles.

Conventions (all lengths in m, masses in kg, inertias in kg m^2, angles in rad):

* Body frame with origin at the hook O1; coordinates ``(x, y)`` = (lateral, up).
  ``up`` points along the body axis away from the body, which hangs along
  ``-up``; ``lateral`` points toward arm 1.
* Arm 1 is hinged at ``(+b, -a)``, arm 2 at ``(-b, -a)``, with
  ``a = platform.hinge_depth`` and ``b = platform.hinge_offset``.
* Arm 1 points along ``(sin a1, cos a1)``, arm 2 along ``(-sin a2, cos a2)``;
  each arm's centre of mass is at mid-length ``la = L / 2``.
* The platform's own centre of mass is at ``(0, -cm_depth)``.
* The hook mass is *not* part of the body: it is the bob of the first pendulum.
  Only :func:`total_mass` includes it.

Every function taking angles is vectorised: ``alpha1`` and ``alpha2`` may be
floats or arrays (they broadcast); scalars in give a ``float`` out.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from siro.description.robot import Robot

__all__ = [
    "body_mass",
    "centre_of_mass",
    "hook_to_centre_of_mass",
    "inertia_about_centre_of_mass",
    "inertia_about_hook",
    "paper_inertia_eq5",
    "sign_change_angle",
    "total_mass",
]

#: A float for scalar input, an array for array input.
FloatOrArray = float | npt.NDArray[np.float64]


def _out(value: npt.NDArray[np.float64]) -> FloatOrArray:
    """Give 0-d results back as a plain float so scalar callers get scalars."""
    return float(value) if np.ndim(value) == 0 else value


def body_mass(robot: Robot) -> float:
    """Mass of the robot body, platform plus both arms: ``M = m_p + 2 m_a``, kg (the hook excluded)."""
    return robot.platform.mass + 2.0 * robot.arms.mass


def total_mass(robot: Robot) -> float:
    """Mass hanging from the cable, the body plus the hook: ``M + m_hook``, kg."""
    return body_mass(robot) + robot.cable.hook_mass


def _arm_centres(
    robot: Robot, alpha1: npt.ArrayLike, alpha2: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], ...]:
    """Positions ``(x1, y1, x2, y2)`` of the two arm centres of mass, m."""
    a, b = robot.platform.hinge_depth, robot.platform.hinge_offset
    half = 0.5 * robot.arms.length
    alpha1 = np.asarray(alpha1, dtype=np.float64)
    alpha2 = np.asarray(alpha2, dtype=np.float64)
    x1 = b + half * np.sin(alpha1)
    y1 = -a + half * np.cos(alpha1)
    x2 = -b - half * np.sin(alpha2)
    y2 = -a + half * np.cos(alpha2)
    return x1, y1, x2, y2


def centre_of_mass(
    robot: Robot, alpha1: npt.ArrayLike, alpha2: npt.ArrayLike
) -> tuple[FloatOrArray, FloatOrArray]:
    """Centre of mass of the body (platform and both arms) in the body frame.

    The paper's eq. (1), with the platform's centre of mass at its own depth
    ``cm_depth`` and the hinges offset laterally by ``b``.

    Parameters
    ----------
    robot : Robot
    alpha1, alpha2 : float or array_like
        Opening angles of arm 1 and arm 2, rad.

    Returns
    -------
    x : float or numpy.ndarray
        Lateral coordinate, m (positive toward arm 1).
    y : float or numpy.ndarray
        Coordinate along ``up``, m (negative below the hook).
    """
    m_p, m_a = robot.platform.mass, robot.arms.mass
    total = body_mass(robot)
    x1, y1, x2, y2 = _arm_centres(robot, alpha1, alpha2)
    x = m_a * (x1 + x2) / total
    y = (m_a * (y1 + y2) - m_p * robot.platform.cm_depth) / total
    x, y = np.broadcast_arrays(x, y)
    return _out(x), _out(y)


def inertia_about_hook(robot: Robot, alpha1: npt.ArrayLike, alpha2: npt.ArrayLike) -> FloatOrArray:
    """Planar moment of inertia of the body about the hook O1, frozen arms.

    Parameters
    ----------
    robot : Robot
    alpha1, alpha2 : float or array_like
        Opening angles of arm 1 and arm 2, rad.

    Returns
    -------
    float or numpy.ndarray
        About the axis through O1 normal to the plane, kg m^2: each body's own
        inertia plus its mass times its centre's squared distance from O1.
    """
    platform, arms = robot.platform, robot.arms
    x1, y1, x2, y2 = _arm_centres(robot, alpha1, alpha2)
    own = platform.inertia + platform.mass * platform.cm_depth**2 + 2.0 * arms.inertia
    return _out(own + arms.mass * (x1**2 + y1**2 + x2**2 + y2**2))


def inertia_about_centre_of_mass(
    robot: Robot, alpha1: npt.ArrayLike, alpha2: npt.ArrayLike
) -> FloatOrArray:
    """Planar moment of inertia of the body about its own centre of mass.

    The paper's eqs. (3)-(4): platform and both arms, arms frozen at the given
    angles, by the parallel axis theorem.

    Parameters
    ----------
    robot : Robot
    alpha1, alpha2 : float or array_like
        Opening angles of arm 1 and arm 2, rad.

    Returns
    -------
    float or numpy.ndarray
        About the axis through the body centre of mass normal to the plane,
        kg m^2.
    """
    platform, arms = robot.platform, robot.arms
    x1, y1, x2, y2 = _arm_centres(robot, alpha1, alpha2)
    x, y = centre_of_mass(robot, alpha1, alpha2)
    # Summing distances from the centre directly (rather than I_O - M |r|^2)
    # avoids cancellation when the body is far from the hook.
    platform_part = platform.mass * (x**2 + (y + platform.cm_depth) ** 2)
    arm_part = arms.mass * ((x1 - x) ** 2 + (y1 - y) ** 2 + (x2 - x) ** 2 + (y2 - y) ** 2)
    own = platform.inertia + 2.0 * arms.inertia
    return _out(np.asarray(own + platform_part + arm_part, dtype=np.float64))


def hook_to_centre_of_mass(robot: Robot, alpha: npt.ArrayLike) -> FloatOrArray:
    """Signed distance from the hook down to the body centre, symmetric arms.

    Parameters
    ----------
    robot : Robot
    alpha : float or array_like
        Opening angle of both arms (``alpha1 = alpha2 = alpha``), rad.

    Returns
    -------
    float or numpy.ndarray
        ``r(alpha)``, m, measured down the body axis: positive when the centre
        of mass is below O1 (a hanging pendulum), negative when above (an
        inverted pendulum). In closed form
        ``r = (m_p c + 2 m_a a - 2 m_a la cos(alpha)) / M``.
    """
    _, y = centre_of_mass(robot, alpha, alpha)
    return _out(-np.asarray(y, dtype=np.float64))


def sign_change_angle(robot: Robot) -> float | None:
    """Opening angle at which the body centre passes the hook, if it does.

    Parameters
    ----------
    robot : Robot

    Returns
    -------
    float or None
        The ``alpha`` in ``[fold_angle, stop_angle]`` (rad) where
        :func:`hook_to_centre_of_mass` is zero, or ``None`` if it keeps one sign
        over that range.

    Notes
    -----
    ``r(alpha)`` is zero where ``cos(alpha) = (m_p c + 2 m_a a) / (2 m_a la)``.
    Since ``-cos`` increases on [0, pi], ``r`` increases with ``alpha`` and has
    at most one zero there, so the closed form is exact; the body is an
    inverted pendulum below that angle and a hanging one above it.
    """
    platform, arms = robot.platform, robot.arms
    lever = arms.mass * arms.length  # 2 m_a la
    cosine = (platform.mass * platform.cm_depth + 2.0 * arms.mass * platform.hinge_depth) / lever
    if cosine > 1.0:  # r > 0 at every angle: always hanging
        return None
    # cosine >= 0 because every term is non-negative, so acos is in [0, pi/2].
    angle = math.acos(cosine)
    if arms.fold_angle <= angle <= arms.stop_angle:
        return angle
    return None


def paper_inertia_eq5(robot: Robot, alpha: npt.ArrayLike) -> FloatOrArray:
    """The paper's eq. (5) for the inertia about the centre of mass, as printed.

    ``I = I0 + k0 + k1 cos^2(alpha) + k2 sin(alpha)`` with ``I0 = I_p + 2 I_a``,
    ``k0 = 2 m_a (b^2 + la^2)``, ``k1 = 4 m_b rho^2 la^2 + 8 m_a la^2 rho (rho - 1)``,
    ``k2 = 2 b m_a la``, ``la = L / 2``, ``rho = m_a / M``, ``m_b`` the platform
    mass and ``M`` the body mass.

    Parameters
    ----------
    robot : Robot
    alpha : float or array_like
        Opening angle of both arms, rad.

    Returns
    -------
    float or numpy.ndarray
        kg m^2.

    Notes
    -----
    Kept only for comparison; use :func:`inertia_about_centre_of_mass`. The
    printed formula assumes the platform's centre of mass at the hinge depth
    (``cm_depth`` is ignored), and even then its ``k2`` is half the correct
    ``4 b m_a la``: it is low by exactly ``2 b m_a la sin(alpha)``. Its ``k1``
    reduces to the correct ``-4 M rho^2 la^2``.
    """
    platform, arms = robot.platform, robot.arms
    m_a, m_b, b = arms.mass, platform.mass, platform.hinge_offset
    half = 0.5 * arms.length
    rho = m_a / body_mass(robot)
    i0 = platform.inertia + 2.0 * arms.inertia
    k0 = 2.0 * m_a * (b**2 + half**2)
    k1 = 4.0 * m_b * rho**2 * half**2 + 8.0 * m_a * half**2 * rho * (rho - 1.0)
    k2 = 2.0 * b * m_a * half
    alpha = np.asarray(alpha, dtype=np.float64)
    return _out(i0 + k0 + k1 * np.cos(alpha) ** 2 + k2 * np.sin(alpha))
