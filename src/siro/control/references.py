"""Planned motions for the actuators to follow: the arms' opening and the hanging point's move.

Each is a :data:`Motion`; :func:`reference_table` samples them into the engine's
layout (:data:`~siro.simulation.sampled_law.REFERENCE_COLUMNS`: ``t, alpha, alpha',
x_p, x_p', x_p''``), finely enough (200 rows a second) that the engine's linear
interpolation between rows is the planned motion to well under a milliradian.

* :func:`opening_motion`: both arms together from the release angle to just past the
  stop (so that they arrive on it, at a low speed, and lock there) along the quintic
  ``s(u) = 10 u^3 - 15 u^4 + 6 u^5`` (zero speed and acceleration at both ends; its
  peak speed is ``15/8`` times the mean), optionally shaped (:mod:`siro.control.shaping`).
* :func:`trolley_motion`: the hanging point moved by a distance along a quintic shaped
  for the robot's modes, so that the move itself leaves no swing (a shaper cancels
  the vibration a command causes). It does not calm a swing already there: by
  superposition the robot's motion is its free swing plus the move's response, and a
  shaped move's response ends at rest, so the free swing is left as it was.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from siro.control.shaping import Shaper
from siro.description import Robot
from siro.simulation.sampled_law import REFERENCE_COLUMNS

__all__ = ["Motion", "opening_motion", "quintic_move", "reference_table", "trolley_motion"]

_ROWS_PER_SECOND = 200


#: A planned motion: ``r(t) -> (position, rate, acceleration)``, and how long it lasts (s).
Motion = tuple[Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]], float]


def quintic_move(start: float, end: float, duration: float) -> Callable:
    """``r(t) -> (position, rate, acceleration)`` of the quintic rest-to-rest move, held outside [0, duration]."""
    span = end - start

    def move(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        u = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
        inside = (u > 0.0) & (u < 1.0)
        position = start + span * (10 * u**3 - 15 * u**4 + 6 * u**5)
        rate = np.where(inside, span * (30 * u**2 - 60 * u**3 + 30 * u**4) / duration, 0.0)
        acceleration = np.where(inside, span * (60 * u - 180 * u**2 + 120 * u**3) / duration**2, 0.0)
        return position, rate, acceleration

    return move


def reference_table(arms: Motion | None = None, trolley: Motion | None = None) -> np.ndarray:
    """The engine's reference table of an arm motion and a hanging-point motion.

    Parameters
    ----------
    arms, trolley : Motion, optional
        Each ``(r, duration)``; a motion held at its end after it. Without ``arms``
        the arm columns are zero: a law with arm gains must have an arm motion.

    Returns
    -------
    ndarray, shape (r, 6)
        Rows :data:`REFERENCE_COLUMNS` at 200 per second over the longer motion.
    """
    duration = max(motion[1] for motion in (arms, trolley) if motion is not None)
    t = np.linspace(0.0, duration, max(int(duration * _ROWS_PER_SECOND), 2) + 1)
    table = np.zeros((t.size, len(REFERENCE_COLUMNS)))
    table[:, 0] = t
    if arms is not None:
        table[:, 1], table[:, 2], _ = arms[0](t)
    if trolley is not None:
        table[:, 3], table[:, 4], table[:, 5] = trolley[0](t)
    return table


def opening_motion(robot: Robot, duration: float, *, overshoot: float = math.radians(0.5),
                   shaper: Shaper | None = None) -> Motion:
    """Both arms opened together, ending ``overshoot`` past the stop (rad).

    Parameters
    ----------
    robot : Robot
    duration : float
        Of the unshaped move, s (a shaper adds its own duration).
    overshoot : float
        How far past the stop angle the move aims, rad: the arms reach the stop a
        little before the move ends, at a low speed.
    shaper : Shaper, optional

    Returns
    -------
    Motion

    Raises
    ------
    ValueError
        For a duration that is not positive, or an opening faster than the hinge
        motors' speed limit allows.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration!r}: must be a positive number of seconds")
    arms = robot.arms
    move = quintic_move(arms.release_angle, arms.stop_angle + overshoot, duration)
    peak = 15.0 / 8.0 * (arms.stop_angle + overshoot - arms.release_angle) / duration
    if peak > robot.actuators.hinge_speed:
        raise ValueError(f"duration = {duration:g} s: the opening's peak rate {math.degrees(peak):.4g} deg/s exceeds "
                         f"actuators.hinge_speed = {math.degrees(robot.actuators.hinge_speed):.4g} deg/s")
    if shaper is None:
        return move, duration
    return (lambda t: shaper.apply(move, t)), duration + shaper.duration


def trolley_motion(robot: Robot, distance: float, shaper: Shaper, *, duration: float | None = None) -> Motion:
    """The hanging point moved by ``distance`` (m) along a shaped quintic.

    Parameters
    ----------
    robot : Robot
    distance : float
        How far the hanging point moves, m (positive along +x).
    shaper : Shaper
        For the robot's modes (:func:`siro.control.shaping.robot_shaper`).
    duration : float, optional
        Of the unshaped quintic move, s; by default the shortest the trolley's
        acceleration limit allows (the quintic's peak acceleration is
        ``10 / sqrt(3) d / T^2``).

    Returns
    -------
    Motion

    Raises
    ------
    ValueError
        When the move is longer than the trolley's stroke.
    """
    limits = robot.actuators
    if abs(distance) > limits.trolley_stroke:
        raise ValueError(f"distance = {distance:.4g} m: more than actuators.trolley_stroke = "
                         f"{limits.trolley_stroke:g} m")
    shortest = math.sqrt(10.0 / math.sqrt(3.0) * abs(distance) / limits.trolley_acceleration) if distance else 0.1
    length = shortest if duration is None else duration
    move = quintic_move(0.0, distance, length)
    return (lambda t: shaper.apply(move, t)), length + shaper.duration
