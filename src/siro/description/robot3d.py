"""The 3-D description of SIRO: two platforms, six arms, the tool, the cable attachment.

The planar description (:mod:`siro.description.robot`) lumps the robot into one
platform with two arms (paper section 3). The 3-D model (paper section 2, Fig. 1)
needs more, given in optional TOML sections beside the planar ones::

    [platforms]    # step, height, radius (m); top_/bottom_ mass (kg), inertia, yaw_inertia (kg m^2)
    [arms3d]       # three arms per platform at 120 deg: mass, length, inertia, angles, azimuth, thickness
    [tool]         # mass (kg), depth (m): the cleaning tool, on the bottom platform's axis
    [attachment]   # x, y (m): where the suspension cable holds the top platform

Every key is optional; an omitted key takes the value :func:`default_body3d`
derives from the planar robot (documented there), so a planar file alone describes
a 3-D robot too. SI units, angles in degrees in the file and radians here.

Geometry, in each platform's frame (origin at the centre of its top face, ``up`` its
axis): the body is a cylinder of ``radius`` from the top face down to ``height``;
the arms are hinged on a circle of the planar ``hinge_offset`` at the planar
``hinge_depth`` below the top face, at azimuths ``azimuth + k * 120 deg``; the
platform's own centre of mass is at the planar ``cm_depth``. The suspension cable
holds the top platform at ``(x, y)`` of its top face (the planar hook O1 when
``x = y = 0``). The bottom platform's top face hangs ``step`` (the crawling step,
paper section 2) below the top platform's, on three crawling cables from the top
platform's bottom face. The robot starts on the silo axis with the cable pivot at
the centre of the silo's roof; the silo itself is its own description
(:mod:`siro.description.silo`), and :func:`check_fits` says whether the robot fits it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Final

from siro.description.robot import _SECTIONS, _TOP_LEVEL, Robot, load_robot
from siro.description.rules import (
    ANGLE,
    NON_NEGATIVE,
    POSITIVE,
    Failure,
    Field,
    Rule,
    check_names,
    constant,
    exact_degrees,
    fail,
    format_value,
    validate_section,
)
from siro.description.silo import Silo

__all__ = [
    "ARM_COUNT",
    "ARM_SPACING",
    "Arms3D",
    "Attachment",
    "Body3D",
    "PlatformBody",
    "Tool",
    "body3d_from_dict",
    "body3d_of",
    "check_fits",
    "default_body3d",
    "load_robot3d",
]

#: Arms per platform (paper section 2: "three arms of ... the top/bottom platforms").
ARM_COUNT: Final[int] = 3
#: Azimuth between neighbouring arms, rad.
ARM_SPACING: Final[float] = 2.0 * math.pi / ARM_COUNT

#: Share of the planar platform mass given to the top platform, the bottom platform and the tool.
MASS_SHARES: Final[dict[str, float]] = {"top": 0.4, "bottom": 0.4, "tool": 0.2}


@dataclass(frozen=True)
class PlatformBody:
    """One platform's central body (without its arms).

    Attributes
    ----------
    mass : float
        kg.
    inertia : float
        About a horizontal axis through its own centre of mass, kg m^2.
    yaw_inertia : float
        About its own axis, kg m^2.
    cm_depth : float
        Depth of its centre of mass below its top face, m.
    """

    mass: float
    inertia: float
    yaw_inertia: float
    cm_depth: float


@dataclass(frozen=True)
class Arms3D:
    """The arms, identical, three per platform at 120 deg.

    Attributes
    ----------
    mass, length, inertia : float
        One arm: kg, m (hinge to tip, centre of mass at mid-length), kg m^2 about a
        transverse axis through its centre of mass.
    fold_angle, release_angle, stop_angle : float
        As in the planar :class:`~siro.description.robot.Arms`, rad.
    azimuth : float
        Azimuth of each platform's first arm from the plane of the initial swing
        (the x-z plane), rad; the others follow at +120 and +240 deg.
    thickness : float
        Radius of the arm's collision capsule, m.
    hinge_depth, hinge_radius : float
        Where the hinges are: depth below the platform's top face and distance from
        its axis, m (the planar ``hinge_depth`` and ``hinge_offset``).
    """

    mass: float
    length: float
    inertia: float
    fold_angle: float
    release_angle: float
    stop_angle: float
    azimuth: float
    thickness: float
    hinge_depth: float
    hinge_radius: float

    def azimuths(self) -> tuple[float, ...]:
        """Azimuth of each arm of a platform from the swing plane, rad, shape (3,)."""
        return tuple(self.azimuth + k * ARM_SPACING for k in range(ARM_COUNT))

    def reach(self) -> float:
        """Largest distance of an arm's outer surface from the platform axis over [fold, stop], m."""
        # sin peaks at 90 deg; else at whichever end of [fold, stop] is nearer to it
        if self.fold_angle <= math.pi / 2 <= self.stop_angle:
            widest = 1.0
        else:
            widest = max(math.sin(self.fold_angle), math.sin(self.stop_angle))
        return self.hinge_radius + self.length * widest + self.thickness


@dataclass(frozen=True)
class Tool:
    """The cleaning tool, a point mass on the bottom platform's axis.

    Attributes
    ----------
    mass : float
        kg (0: no tool).
    depth : float
        Below the bottom platform's top face, m.
    """

    mass: float
    depth: float


@dataclass(frozen=True)
class Attachment:
    """Where the suspension cable holds the top platform: ``(x, y)`` of its top face, m."""

    x: float
    y: float


@dataclass(frozen=True)
class Body3D:
    """What the 3-D model needs beyond the planar :class:`~siro.description.robot.Robot`.

    Attributes
    ----------
    top, bottom : PlatformBody
        The two platforms.
    arms : Arms3D
        The same arms on both platforms.
    step : float
        The crawling step: distance from the top platform's top face to the bottom
        platform's top face, m.
    height, radius : float
        Height and radius of each platform's body cylinder, m.
    tool : Tool
    attachment : Attachment
    """

    top: PlatformBody
    bottom: PlatformBody
    arms: Arms3D
    step: float
    height: float
    radius: float
    tool: Tool
    attachment: Attachment

    def crawl_cable_length(self) -> float:
        """Length of each crawling cable, top platform's bottom face to bottom platform's top face, m."""
        return self.step - self.height

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The 3-D sections as TOML-shaped data (degrees), every key present.

        Returns
        -------
        dict
            ``{"platforms": {...}, "arms3d": {...}, ...}``; with the planar robot's
            :meth:`~siro.description.robot.Robot.to_dict` it rebuilds an equal
            :class:`Body3D` through :func:`body3d_from_dict`.
        """
        values = {
            "platforms": {"step": self.step, "height": self.height, "radius": self.radius,
                          **{f"{name}_{key}": getattr(getattr(self, name), key)
                             for name in ("top", "bottom") for key in ("mass", "inertia", "yaw_inertia")}},
            "arms3d": {key: getattr(self.arms, key) for key in _ARM_KEYS},
            "tool": {"mass": self.tool.mass, "depth": self.tool.depth},
            "attachment": {"x": self.attachment.x, "y": self.attachment.y},
        }
        for key in _ANGLE_KEYS:
            values["arms3d"][key] = exact_degrees(values["arms3d"][key])
        return values


_ARM_KEYS: Final[tuple[str, ...]] = (
    "mass", "length", "inertia", "fold_angle", "release_angle", "stop_angle", "azimuth", "thickness")
_ANGLE_KEYS: Final[tuple[str, ...]] = ("fold_angle", "release_angle", "stop_angle", "azimuth")
_AZIMUTH = Rule(lambda v: math.isfinite(v) and -360.0 <= v <= 360.0,
                "must be a finite number of degrees in [-360, 360]")


def _fields(planar: Robot) -> dict[str, dict[str, Field]]:
    """The rules of the 3-D sections, with defaults derived from ``planar`` (TOML units).

    The mapping, written out in :func:`default_body3d`, keeps the whole robot's mass:
    the planar platform mass is shared between the top platform, the bottom platform
    and the tool (:data:`MASS_SHARES`), and the planar pair of arms, which stands for
    all six (paper section 3), is shared between the six.
    """
    platform, arms = planar.platform, planar.arms
    share = MASS_SHARES
    height = 2.0 * platform.hinge_depth  # hinges half-way down the body
    per_arm = 2.0 / (2 * ARM_COUNT)  # the planar pair of arms stands for six
    platforms: dict[str, Field] = {
        # the bottom platform's folded arms must clear the top platform (see _check_platforms)
        "step": Field(POSITIVE, default=constant(
            height + max(0.0, arms.length - platform.hinge_depth) + 0.4)),
        "height": Field(POSITIVE, default=constant(height)),
        "radius": Field(POSITIVE, default=constant(platform.hinge_offset)),
    }
    for name in ("top", "bottom"):
        platforms[f"{name}_mass"] = Field(POSITIVE, default=constant(share[name] * platform.mass))
        platforms[f"{name}_inertia"] = Field(POSITIVE, default=constant(share[name] * platform.inertia))
        # a solid cylinder of the body radius about its axis
        platforms[f"{name}_yaw_inertia"] = Field(
            POSITIVE, default=lambda v, name=name: 0.5 * v[f"{name}_mass"] * v["radius"] ** 2)
    return {
        "platforms": platforms,
        "arms3d": {
            "mass": Field(POSITIVE, default=constant(per_arm * arms.mass)),
            "length": Field(POSITIVE, default=constant(arms.length)),
            "inertia": Field(POSITIVE, default=lambda v: arms.inertia * v["mass"] / arms.mass
                             * (v["length"] / arms.length) ** 2),
            "fold_angle": Field(ANGLE, default=constant(math.degrees(arms.fold_angle)), angle=True),
            "release_angle": Field(ANGLE, default=constant(math.degrees(arms.release_angle)), angle=True),
            "stop_angle": Field(ANGLE, default=constant(math.degrees(arms.stop_angle)), angle=True),
            "azimuth": Field(_AZIMUTH, default=constant(0.0), angle=True),
            "thickness": Field(POSITIVE, default=constant(0.04)),
        },
        "tool": {
            "mass": Field(NON_NEGATIVE, default=constant(share["tool"] * platform.mass)),
            "depth": Field(NON_NEGATIVE, default=constant(height)),
        },
        "attachment": {
            "x": Field(_FINITE, default=constant(0.0)),
            "y": Field(_FINITE, default=constant(0.0)),
        },
    }


_FINITE = Rule(math.isfinite, "must be a finite number")


def _check_attachment(body: Body3D, planar: Robot) -> Failure | None:
    offset = math.hypot(body.attachment.x, body.attachment.y)
    if offset <= body.radius:
        return None
    return ("attachment.x", f"{format_value(body.attachment.x)} (y = {format_value(body.attachment.y)})",
            f"the cable is attached outside the body: {offset:.6g} m from the axis, "
            f"more than the platform radius {body.radius:.6g} m")


def _check_platforms(body: Body3D, planar: Robot) -> Failure | None:
    arms = body.arms
    # highest point of a bottom arm between the fold and the release angle, below the bottom top face
    tip_depth = body.step + arms.hinge_depth - arms.length * math.cos(arms.fold_angle)
    if body.step > body.height and tip_depth >= body.height:
        return None
    return ("platforms.step", f"{format_value(body.step)} m",
            "the platforms intersect: the bottom platform (its top face at the step, its folded arm tips "
            f"at {tip_depth:.6g} m) must stay below the top platform's bottom face at {body.height:.6g} m")


_CROSS_CHECKS: Final = (_check_attachment, _check_platforms)


def check_fits(body: Body3D, planar: Robot, silo: Silo, *, source: str = "<silo>") -> None:
    """Require the 3-D robot to fit in ``silo``: arms inside the wall, the whole robot above the floor.

    Raises
    ------
    DescriptionError
        One line naming the key that does not fit, its value and the rule.
    """
    reach = max(body.arms.reach(), body.radius, abs(body.attachment.x) + body.radius)
    radius = silo.cylinder.diameter / 2.0
    if reach >= radius:
        raise fail(source, "arms3d.length", f"{format_value(body.arms.length)} m",
                   f"the arms do not fit inside the silo: they reach {reach:.6g} m from the axis, "
                   f"the silo radius is {radius:.6g} m")
    lowest = planar.cable.length + body.step + max(body.height, body.tool.depth)
    if lowest >= silo.cylinder.height:
        raise fail(source, "cylinder.height", f"{format_value(silo.cylinder.height)} m",
                   f"the robot does not fit in the silo: it hangs down to {lowest:.6g} m below the roof")


def body3d_from_dict(data: Mapping[str, Any], planar: Robot, *, source: str = "<dict>") -> Body3D:
    """Validate the 3-D sections of a TOML-shaped mapping and build a :class:`Body3D`.

    Parameters
    ----------
    data : Mapping
        The parsed robot file; the planar keys and sections are skipped (they
        belong to :func:`~siro.description.robot.robot_from_dict`), the optional
        sections ``platforms``, ``arms3d``, ``tool`` and ``attachment`` are read;
        anything else is an error. SI units, angles in degrees.
    planar : Robot
        The planar robot the defaults are derived from (:func:`default_body3d`).
    source : str, optional
        Where ``data`` came from, put at the start of error messages.

    Returns
    -------
    Body3D

    Raises
    ------
    DescriptionError
        One line ``source: key = value: rule`` for an unknown key or section, a
        value of the wrong type or out of range, angles not ordered
        ``fold_angle <= release_angle < stop_angle``, a cable attached outside the
        body, or platforms that intersect (whether it fits a silo is
        :func:`check_fits`).
    """
    fields = _fields(planar)
    # the planar names are robot_from_dict's to check; every other name must be a 3-D section
    planar_names = set(_TOP_LEVEL) | set(_SECTIONS)
    own = {name: value for name, value in data.items() if name not in planar_names}
    check_names(source, own, {}, fields, what="robot")
    values = {section: validate_section(source, section, data.get(section, {}), section_fields)
              for section, section_fields in fields.items()}
    arms = values["arms3d"]
    if not arms["fold_angle"] <= arms["release_angle"] < arms["stop_angle"]:
        raise fail(source, "arms3d.release_angle", f"{format_value(arms['release_angle'])} deg",
                   "angles must satisfy fold_angle <= release_angle < stop_angle "
                   f"(fold {format_value(arms['fold_angle'])}, stop {format_value(arms['stop_angle'])})")
    body = _build(values, planar)
    for check in _CROSS_CHECKS:
        failure = check(body, planar)
        if failure is not None:
            raise fail(source, *failure)
    return body


def _build(values: Mapping[str, Mapping[str, Any]], planar: Robot) -> Body3D:
    """Dataclasses from validated values (TOML units)."""
    p, a = values["platforms"], values["arms3d"]
    platforms = {
        name: PlatformBody(mass=p[f"{name}_mass"], inertia=p[f"{name}_inertia"],
                           yaw_inertia=p[f"{name}_yaw_inertia"], cm_depth=planar.platform.cm_depth)
        for name in ("top", "bottom")
    }
    arms = Arms3D(**{key: math.radians(a[key]) if key in _ANGLE_KEYS else a[key] for key in _ARM_KEYS},
                  hinge_depth=planar.platform.hinge_depth, hinge_radius=planar.platform.hinge_offset)
    return Body3D(top=platforms["top"], bottom=platforms["bottom"], arms=arms, step=p["step"],
                  height=p["height"], radius=p["radius"], tool=Tool(**values["tool"]),
                  attachment=Attachment(**values["attachment"]))


def default_body3d(planar: Robot) -> Body3D:
    """The 3-D robot that a planar description stands for, with every 3-D key at its default.

    The mapping (paper section 3 lumps "the central block with six uniformly
    distributed arms" into one platform with two arms) keeps the robot's total mass
    and its arms:

    * the planar platform mass and inertia are shared 40 % top platform, 40 % bottom
      platform, 20 % cleaning tool (:data:`MASS_SHARES`); each platform's yaw inertia
      is that of a solid cylinder of the body radius;
    * the two planar arms become six, each a third of a planar arm's mass and
      inertia, with its length, fold, release and stop angles, hinged at the planar
      ``hinge_depth`` and ``hinge_offset``; the first arm of each platform lies in
      the plane of the initial swing (azimuth 0);
    * each body is a cylinder of radius ``hinge_offset`` and height
      ``2 * hinge_depth``; the crawling step is that height plus the folded arm's
      rise above its hinge plus 0.4 m of clearance (2.5 m for the default robot);
    * the tool hangs on the bottom platform's axis one body height below its top
      face; the cable holds the top platform on its axis (the planar hook O1).

    Parameters
    ----------
    planar : Robot

    Returns
    -------
    Body3D
    """
    return body3d_from_dict({}, planar, source="default_body3d()")


def body3d_of(planar: Robot) -> Body3D:
    """The robot's 3-D description: its own 3-D sections, or the default derived from it."""
    return planar.body3d if planar.body3d is not None else default_body3d(planar)


def load_robot3d(path: str | os.PathLike[str] | None = None) -> tuple[Robot, Body3D]:
    """Load a robot file and its 3-D description (:func:`body3d_of`).

    Raises
    ------
    DescriptionError
        As :func:`~siro.description.robot.load_robot`.
    """
    robot = load_robot(path)
    return robot, body3d_of(robot)
