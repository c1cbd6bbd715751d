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

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Final

from siro.description.errors import fail, format_value
from siro.description.keys import build, computed, key, section, tables_of, to_tables
from siro.description.rules import (
    ANGLE,
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    Derive,
    Failure,
    Field,
    Rule,
    check_names,
    validate_section,
)

if TYPE_CHECKING:  # the planar robot holds a Body3D: this module reads its values only
    from siro.description.robot import Robot
    from siro.description.silo import Silo

__all__ = [
    "ARM_COUNT",
    "ARM_SPACING",
    "MASS_SHARES",
    "SECTIONS_3D",
    "Arms3D",
    "Attachment",
    "Body3D",
    "PlatformBody",
    "Tool",
    "body3d_from_dict",
    "body3d_of",
    "check_fits",
    "default_body3d",
]

#: Arms per platform (paper section 2: "three arms of ... the top/bottom platforms").
ARM_COUNT: Final[int] = 3
#: Azimuth between neighbouring arms, rad.
ARM_SPACING: Final[float] = 2.0 * math.pi / ARM_COUNT

#: Share of the planar platform mass given to the top platform, the bottom platform and the tool.
MASS_SHARES: Final[dict[str, float]] = {"top": 0.4, "bottom": 0.4, "tool": 0.2}


# The defaults below are derived from the planar robot (the context of every
# 3-D key), as default_body3d writes out. A platform key reads its own
# platform's values, ``v["mass"]`` for ``top_mass``, through _Platform.


class _Platform(Mapping[str, Any]):
    """The ``[platforms]`` values seen from one platform: ``mass`` is ``<name>_mass``."""

    def __init__(self, values: Mapping[str, Any], name: str) -> None:
        self.values, self.name = values, name

    def __getitem__(self, name: str) -> Any:
        prefixed = f"{self.name}_{name}"
        return self.values[prefixed] if prefixed in self.values else self.values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.values)

    def __len__(self) -> int:
        return len(self.values)


def _per_platform(derive: Derive, name: str) -> Derive:
    return lambda values, planar: derive(_Platform(values, name), planar)


def _platform_share(quantity: str) -> Derive:
    """This platform's share (:data:`MASS_SHARES`) of the planar platform's ``quantity``."""
    return lambda v, planar: MASS_SHARES[v.name] * getattr(planar.platform, quantity)


def _height(planar: Robot) -> float:
    return 2.0 * planar.platform.hinge_depth  # hinges half-way down the body


def _planar_angle(name: str) -> Derive:
    return lambda _v, planar: math.degrees(getattr(planar.arms, name))


#: The planar pair of arms stands for six: each 3-D arm's share of a planar arm.
_PER_ARM: Final[float] = 2.0 / (2 * ARM_COUNT)
_AZIMUTH = Rule(lambda v: math.isfinite(v) and -360.0 <= v <= 360.0,
                "must be a finite number of degrees in [-360, 360]")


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

    mass: float = key(POSITIVE, unit="kg", derive=_platform_share("mass"))
    inertia: float = key(POSITIVE, unit="kg m^2", derive=_platform_share("inertia"))
    # a solid cylinder of the body radius about its axis
    yaw_inertia: float = key(POSITIVE, unit="kg m^2", derive=lambda v, _: 0.5 * v["mass"] * v["radius"] ** 2)
    cm_depth: float = computed(lambda planar: planar.platform.cm_depth)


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

    mass: float = key(POSITIVE, unit="kg", derive=lambda _v, planar: _PER_ARM * planar.arms.mass)
    length: float = key(POSITIVE, unit="m", derive=lambda _v, planar: planar.arms.length)
    inertia: float = key(POSITIVE, unit="kg m^2", derive=lambda v, planar: (
        planar.arms.inertia * v["mass"] / planar.arms.mass * (v["length"] / planar.arms.length) ** 2))
    fold_angle: float = key(ANGLE, unit="deg", angle=True, derive=_planar_angle("fold_angle"))
    release_angle: float = key(ANGLE, unit="deg", angle=True, derive=_planar_angle("release_angle"))
    stop_angle: float = key(ANGLE, unit="deg", angle=True, derive=_planar_angle("stop_angle"))
    azimuth: float = key(_AZIMUTH, unit="deg", angle=True, default=0.0)
    thickness: float = key(POSITIVE, unit="m", default=0.04)
    hinge_depth: float = computed(lambda planar: planar.platform.hinge_depth)
    hinge_radius: float = computed(lambda planar: planar.platform.hinge_offset)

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

    mass: float = key(NON_NEGATIVE, unit="kg",
                      derive=lambda _v, planar: MASS_SHARES["tool"] * planar.platform.mass)
    depth: float = key(NON_NEGATIVE, unit="m", derive=lambda _v, planar: _height(planar))


@dataclass(frozen=True)
class Attachment:
    """Where the suspension cable holds the top platform: ``(x, y)`` of its top face, m."""

    x: float = key(FINITE, unit="m", default=0.0)
    y: float = key(FINITE, unit="m", default=0.0)


@dataclass(frozen=True)
class Body3D:
    """What the 3-D model needs beyond the planar :class:`~siro.description.robot.Robot`.

    Attributes
    ----------
    step : float
        The crawling step: distance from the top platform's top face to the bottom
        platform's top face, m.
    height, radius : float
        Height and radius of each platform's body cylinder, m.
    top, bottom : PlatformBody
        The two platforms.
    arms : Arms3D
        The same arms on both platforms.
    tool : Tool
    attachment : Attachment
    """

    # Body3D's own keys are in [platforms], before the platforms' own, which read
    # radius. The bottom platform's folded arms must clear the top platform
    # (_check_platforms): hence the step's default.
    step: float = key(POSITIVE, unit="m", derive=lambda _v, planar: (
        _height(planar) + max(0.0, planar.arms.length - planar.platform.hinge_depth) + 0.4))
    height: float = key(POSITIVE, unit="m", derive=lambda _v, planar: _height(planar))
    radius: float = key(POSITIVE, unit="m", derive=lambda _v, planar: planar.platform.hinge_offset)
    top: PlatformBody = section(PlatformBody, name="platforms", prefix="top_")
    bottom: PlatformBody = section(PlatformBody, name="platforms", prefix="bottom_")
    arms: Arms3D = section(Arms3D, name="arms3d")
    tool: Tool = section(Tool)
    attachment: Attachment = section(Attachment)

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
        return to_tables(self, _OWN)


#: Where Body3D's own keys are.
_OWN: Final[str] = "platforms"


def _tables() -> dict[str, dict[str, Field]]:
    """The 3-D sections and their keys; a platform key derives from its own platform."""
    tables = tables_of(Body3D, _OWN)
    platforms = dict(tables[_OWN])
    for name, spec in platforms.items():
        owner = name.partition("_")[0]
        if owner in MASS_SHARES and spec.derive is not None:
            platforms[name] = dataclasses.replace(spec, derive=_per_platform(spec.derive, owner))
    return {**tables, _OWN: platforms}


_TABLES: Final[dict[str, dict[str, Field]]] = _tables()

#: The optional 3-D sections of a robot file, in file order.
SECTIONS_3D: Final[tuple[str, ...]] = tuple(_TABLES)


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
    # from the silo axis: the cable's pivot hangs pivot_offset from it
    reach = max(body.arms.reach(), body.radius, abs(body.attachment.x) + body.radius) \
        + abs(silo.lifting_arm.pivot_offset)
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
    # the planar names are robot_from_dict's to check; every other name must be a 3-D section
    planar_tables = tables_of(type(planar))
    planar_names = set(planar_tables[""]) | set(planar_tables)
    own = {name: value for name, value in data.items() if name not in planar_names}
    check_names(source, own, {}, _TABLES, what="robot")
    values = {name: validate_section(source, name, data.get(name, {}), table, planar)
              for name, table in _TABLES.items()}
    arms = values["arms3d"]
    if not arms["fold_angle"] <= arms["release_angle"] < arms["stop_angle"]:
        raise fail(source, "arms3d.release_angle", f"{format_value(arms['release_angle'])} deg",
                   "angles must satisfy fold_angle <= release_angle < stop_angle "
                   f"(fold {format_value(arms['fold_angle'])}, stop {format_value(arms['stop_angle'])})")
    body = build(Body3D, values, planar, own=_OWN)
    for check in _CROSS_CHECKS:
        failure = check(body, planar)
        if failure is not None:
            raise fail(source, *failure)
    return body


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
