"""What the robot carries besides its planar bodies: the tools of the operation and the actuators.

Two optional sections of a robot file, each key declared once with its rule, unit and
default (documented in ``default_robot.toml``): ``[operation]`` (what ``siro plan``
needs to work in a silo) and ``[actuators]`` (the limits of what ``siro control`` may
use to stabilise the swing).
"""

from __future__ import annotations

from dataclasses import dataclass

from siro.description.keys import key
from siro.description.rules import NON_NEGATIVE, OPEN_ANGLE, POSITIVE

__all__ = ["Actuators", "Operation"]


@dataclass(frozen=True)
class Operation:
    """What working in a silo needs beyond the unfolding (``siro plan``).

    Every key is optional; the defaults are documented in ``default_robot.toml``.

    Attributes
    ----------
    stroke : float
        Stroke of the ball screw that extends each arm along its own axis, m.
    max_push_force : float
        Largest axial force one arm's ball screw produces (or holds), N.
    screw_speed : float
        Extension rate of the ball screws, m/s.
    grip_clearance : float
        How far a pad is pulled back along the arm to release the wall, m.
    pad_width, pad_height : float
        The contact pad at each arm tip: width along the wall's circumference and
        height, m.
    suspension_speed, crawling_speed : float
        Cable speeds of the suspension winch (top platform) and the crawling winch
        (between the platforms), m/s.
    load_transfer_time : float
        Time to take a platform's weight on a cable or to hand it back to the
        grip, s.
    payload : float
        What the robot carries besides its own mass (hose, air jets), on the
        bottom platform, kg.
    jet_reach : float
        Largest distance from the nozzle at which the air jet still cleans, m.
    jet_spread : float
        Full opening angle of the jet's fan in the vertical plane, rad.
    jet_standoff : float
        Horizontal distance from the nozzle to the wall; the tool's telescopic arm
        keeps it, m.
    tool_period : float
        Time of one revolution of the cleaning tool about the platform axis, s.
    tool_turns : float
        Revolutions of the tool at each stop, dimensionless.
    """

    # Every default here is documented in default_robot.toml.
    stroke: float = key(POSITIVE, unit="m", default=0.4)
    max_push_force: float = key(POSITIVE, unit="N", default=3000.0)
    screw_speed: float = key(POSITIVE, unit="m/s", default=0.01)
    grip_clearance: float = key(POSITIVE, unit="m", default=0.02)
    pad_width: float = key(POSITIVE, unit="m", default=0.15)
    pad_height: float = key(POSITIVE, unit="m", default=0.15)
    suspension_speed: float = key(POSITIVE, unit="m/s", default=0.1)
    crawling_speed: float = key(POSITIVE, unit="m/s", default=0.1)
    load_transfer_time: float = key(NON_NEGATIVE, unit="s", default=2.0)
    payload: float = key(NON_NEGATIVE, unit="kg", default=20.0)
    jet_reach: float = key(POSITIVE, unit="m", default=1.5)
    jet_spread: float = key(OPEN_ANGLE, unit="deg", default=80.0, angle=True)
    jet_standoff: float = key(POSITIVE, unit="m", default=0.8)
    tool_period: float = key(POSITIVE, unit="s", default=12.0)
    tool_turns: float = key(POSITIVE, default=2.0)


@dataclass(frozen=True)
class Actuators:
    """The limits of the actuators that can stabilise the swing (``siro control``).

    Every key is optional; the defaults are documented in ``default_robot.toml``. The
    suspension winch's speed limit is ``operation.suspension_speed``.

    Attributes
    ----------
    hinge_torque : float
        Largest torque of each arm's hinge motor, N m.
    hinge_speed : float
        Largest opening rate a hinge motor drives, rad/s.
    brake_torque : float
        Largest torque of each hinge's controllable brake, N m (it can only resist the
        motion: ``torque * alpha' <= 0``).
    winch_acceleration : float
        Largest acceleration of the suspension cable's length, m/s^2.
    trolley_stroke : float
        How far the lifting arm moves the cable's hanging point each way from its
        centre, m.
    trolley_speed, trolley_acceleration : float
        The hanging point's largest speed (m/s) and acceleration (m/s^2).
    hook_lock_torque : float
        Largest torque the locked hook joint holds, N m.
    """

    # Every default here is documented in default_robot.toml.
    hinge_torque: float = key(POSITIVE, unit="N m", default=150.0)
    hinge_speed: float = key(POSITIVE, unit="deg/s", default=60.0, angle=True)
    brake_torque: float = key(POSITIVE, unit="N m", default=150.0)
    winch_acceleration: float = key(POSITIVE, unit="m/s^2", default=0.5)
    trolley_stroke: float = key(POSITIVE, unit="m", default=0.25)
    trolley_speed: float = key(POSITIVE, unit="m/s", default=0.5)
    trolley_acceleration: float = key(POSITIVE, unit="m/s^2", default=1.0)
    hook_lock_torque: float = key(POSITIVE, unit="N m", default=2000.0)
