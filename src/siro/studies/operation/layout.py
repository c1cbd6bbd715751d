"""The robot as operation in the silo sees it: two platforms of arms that grip the wall.

Everything here is read from the two descriptions, never stored a second time: the
planar :class:`~siro.description.robot.Robot` (its arms, its ``[operation]``
section) and the 3-D :class:`~siro.description.body3d.Body3D` (two platforms, three
arms each at 120 deg, the crawling step, the tool). A platform's height ``z`` is
the height of its arm hinges; its top face, where its cable holds it, is
``hinge_depth`` above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from siro.description.body3d import ARM_COUNT, Body3D
from siro.description.robot import Operation, Robot


@dataclass(frozen=True)
class Layout:
    """What operation needs of the robot, SI units and radians.

    Attributes
    ----------
    arm_count : int
        Arms per platform, evenly spaced in azimuth.
    arm_azimuth : float
        Azimuth of each platform's first arm, rad (both platforms alike).
    hinge_radius : float
        Distance of the arm hinges from the platform axis, m.
    hinge_depth : float
        Depth of the hinges below the platform's top face, m.
    arm_length : float
        Hinge to tip with the ball screw retracted, m.
    arm_thickness : float
        Radius of an arm's cross-section (its collision capsule), m.
    release_angle, stop_angle : float
        Opening angle of the folded arms and of the open arms on their shoulders, rad
        (from the platform axis pointing up).
    body_radius, body_height : float
        Each platform's central body, a cylinder, m.
    step : float
        The crawling step: the distance between the platforms at a stop, m.
    tool_depth : float
        Depth of the cleaning tool's nozzle plane below the bottom platform's top face, m.
    top_mass, bottom_mass : float
        Each platform with its arms; the bottom one also carries the tool and the
        payload, kg.
    gravity : float
        m/s^2.
    operation : Operation
        Ball screws, pads, winches, the jet.
    """

    arm_count: int
    arm_azimuth: float
    hinge_radius: float
    hinge_depth: float
    arm_length: float
    arm_thickness: float
    release_angle: float
    stop_angle: float
    body_radius: float
    body_height: float
    step: float
    tool_depth: float
    top_mass: float
    bottom_mass: float
    gravity: float
    operation: Operation

    @property
    def mass(self) -> float:
        """The whole robot with its payload, kg."""
        return self.top_mass + self.bottom_mass

    @property
    def weight(self) -> float:
        """The whole robot's weight, N."""
        return self.mass * self.gravity

    @property
    def tool_below_hinge(self) -> float:
        """Depth of the nozzle plane below the bottom platform's hinges, m (negative: above)."""
        return self.tool_depth - self.hinge_depth

    def arm_azimuths(self) -> tuple[float, ...]:
        """Azimuth of every arm of a platform, rad."""
        spacing = 2.0 * math.pi / self.arm_count
        return tuple(self.arm_azimuth + k * spacing for k in range(self.arm_count))


def layout_of(robot: Robot, body: Body3D) -> Layout:
    """Read the :class:`Layout` from the planar and the 3-D description.

    Parameters
    ----------
    robot : Robot
        The planar description with its ``[operation]`` section.
    body : Body3D
        The 3-D description (:func:`~siro.description.body3d.default_body3d` gives
        the one a planar file stands for).

    Returns
    -------
    Layout
    """
    arms = body.arms
    per_platform_arms = ARM_COUNT * arms.mass
    return Layout(
        arm_count=ARM_COUNT,
        arm_azimuth=arms.azimuth,
        hinge_radius=arms.hinge_radius,
        hinge_depth=arms.hinge_depth,
        arm_length=arms.length,
        arm_thickness=arms.thickness,
        release_angle=arms.release_angle,
        stop_angle=arms.stop_angle,
        body_radius=body.radius,
        body_height=body.height,
        step=body.step,
        tool_depth=body.tool.depth,
        top_mass=body.top.mass + per_platform_arms,
        bottom_mass=body.bottom.mass + per_platform_arms + body.tool.mass + robot.operation.payload,
        gravity=robot.gravity,
        operation=robot.operation,
    )
