"""The silo description: frozen dataclasses, validated from TOML like the robot.

A silo is a TOML document with three sections and two optional ones::

    [cylinder]      # diameter, height (m), wall_friction (pads on the wall)
    [hopper]        # optional conical bottom: angle (deg), outlet_diameter (m)
    [roof]          # optional: angle (deg) of a conical roof, 0 = flat (the default)
    [hole]          # the inspection hole on the roof: shape, diameter or width and
                    # length (m), offset (m) of its centre from the silo axis
    [lifting_arm]   # the support unit's arm: reach, depth, pivot_offset (m)
    [wall]          # optional: how the robot's points meet the wall (restitution,
                    # Hunt-Crossley stiffness, exponent, damping)

Everything is SI except angles, which the file gives in degrees and the dataclasses
hold in radians. Each key is declared once, as a field of its section's dataclass
(:func:`siro.description.keys.key`); the rules and the one-line errors are those of
the robot (``source: key = value: rule``), read by the same validation code
(:mod:`siro.description.rules`); :func:`silo_from_dict` is the only way in.

Geometry: ``z`` is height above the bottom of the cylindrical wall (the top of the
hopper, or the floor when there is none); the roof meets the wall at ``z = height``
and rises towards the axis by its angle; the hopper narrows from the cylinder's
diameter at ``z = 0`` to its outlet below. In the swing plane the planar engine sees
the cylinder as two vertical lines, ``radius - pivot_offset`` to the right of the cable
pivot and ``radius + pivot_offset`` to its left (:meth:`Silo.wall_distances`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from importlib.resources.abc import Traversable
from typing import Any, Final

import numpy as np

from siro.description.errors import DescriptionError, fail, format_value
from siro.description.keys import (
    build,
    key,
    keys_of,
    section,
    sections_of,
    tables_of,
    to_tables,
)
from siro.description.rules import (
    AT_LEAST_ONE,
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    UNIT_INTERVAL,
    Failure,
    Field,
    Rule,
    check_names,
    validate_field,
    validate_section,
)
from siro.description.toml_files import load_description, toml_value

__all__ = [
    "DEFAULT_SILO_PATH",
    "HOLE_SHAPES",
    "Cylinder",
    "Hole",
    "Hopper",
    "LiftingArm",
    "Roof",
    "Silo",
    "Wall",
    "default_silo",
    "load_silo",
    "silo_from_dict",
]

#: The built-in default silo, shipped as package data.
DEFAULT_SILO_PATH: Final[Traversable] = files("siro") / "data" / "default_silo.toml"

#: Shapes of the inspection hole (paper section 1: circular, or rectangular 80 x 80 cm).
HOLE_SHAPES: Final[tuple[str, ...]] = ("circular", "rectangular")

_STEEP_ANGLE = Rule(lambda v: math.isfinite(v) and 0.0 < v < 90.0, "must be a finite angle in (0, 90) deg")
_SLOPE_ANGLE = Rule(lambda v: math.isfinite(v) and 0.0 <= v < 90.0, "must be a finite angle in [0, 90) deg")


@dataclass(frozen=True)
class Cylinder:
    """The silo's cylindrical wall.

    Attributes
    ----------
    diameter : float
        Inner diameter, m.
    height : float
        From the bottom of the cylindrical wall (the top of the hopper or the floor)
        to where the roof meets the wall, m.
    wall_friction : float
        Static friction coefficient between the robot's arm pads and the wall,
        dimensionless.
    """

    diameter: float = key(POSITIVE, unit="m")
    height: float = key(POSITIVE, unit="m")
    wall_friction: float = key(POSITIVE)


@dataclass(frozen=True)
class Hopper:
    """A conical hopper below the cylinder.

    Attributes
    ----------
    angle : float
        Angle of the cone's wall from the horizontal, rad, in (0, pi/2).
    outlet_diameter : float
        Diameter of the outlet at the cone's lower end, m (0: a pointed cone).
    """

    angle: float = key(_STEEP_ANGLE, unit="deg", angle=True)
    outlet_diameter: float = key(NON_NEGATIVE, unit="m")


@dataclass(frozen=True)
class Roof:
    """The roof.

    Attributes
    ----------
    angle : float
        Slope of a conical roof from the horizontal, rising towards the axis, rad
        (0: flat).
    """

    angle: float = key(_SLOPE_ANGLE, unit="deg", angle=True, default=0.0)


@dataclass(frozen=True)
class Hole:
    """The inspection hole on the roof, through which the folded robot enters.

    Attributes
    ----------
    shape : str
        ``"circular"`` or ``"rectangular"``.
    width, length : float
        The sides of a rectangular hole, m; both equal the diameter of a circular one.
    offset : float
        Distance of the hole's centre from the silo axis, m.
    """

    # The size keys depend on the shape: see _HOLE_SIZES.
    shape: str = key(choices=HOLE_SHAPES)
    width: float = key(POSITIVE, unit="m")
    length: float = key(POSITIVE, unit="m")
    offset: float = key(NON_NEGATIVE, unit="m")


@dataclass(frozen=True)
class LiftingArm:
    """The support unit's lifting arm, which carries the robot from the hole to the axis.

    Attributes
    ----------
    reach : float
        Horizontal distance the arm's tip travels inside the silo from the hole's
        centre, m.
    depth : float
        Depth of the arm's tip (the suspension cable's pivot) below the roof when it
        holds the robot on the axis, m.
    pivot_offset : float
        Where the arm holds the cable's pivot during the swing, from the silo axis
        along the swing plane's ``x`` (towards the wall on the right), m; 0, the
        default, is on the axis, where the lifting arm puts it.
    """

    reach: float = key(NON_NEGATIVE, unit="m")
    depth: float = key(NON_NEGATIVE, unit="m")
    pivot_offset: float = key(FINITE, unit="m", default=0.0)


@dataclass(frozen=True)
class Wall:
    """How the robot's points meet the silo wall (the same two laws as the arm stops).

    The robot's ``contact.model`` chooses the law: ``"rigid"`` takes Newton's
    restitution and Coulomb friction (``cylinder.wall_friction``) at each impact,
    then holds a point that comes to rest on the wall, sticking or sliding;
    ``"compliant"`` takes the Hunt-Crossley normal force ``k d^n + c d^n d'`` on a
    penetration ``d`` and regularised Coulomb friction.

    Attributes
    ----------
    restitution : float
        Rigid: Newton's coefficient of the normal speed, in [0, 1].
    stiffness : float
        Compliant: ``k``, N / m^exponent.
    exponent : float
        Compliant: ``n`` (>= 1).
    damping : float
        Compliant: Hunt-Crossley ``c``, N s / m^(exponent + 1).
    """

    restitution: float = key(UNIT_INTERVAL, default=0.3)
    stiffness: float = key(POSITIVE, unit="N / m^exponent", default=1.0e7)
    exponent: float = key(AT_LEAST_ONE, default=1.5)
    damping: float = key(NON_NEGATIVE, unit="N s / m^(exponent + 1)", default=2.0e7)


@dataclass(frozen=True)
class Silo:
    """A complete, validated silo description (SI units, angles in radians).

    Build one with :func:`silo_from_dict`, :func:`load_silo` or :func:`default_silo`.

    Attributes
    ----------
    cylinder : Cylinder
    hopper : Hopper or None
        ``None``: a flat floor at ``z = 0``.
    roof : Roof
    hole : Hole
    lifting_arm : LiftingArm
    wall : Wall
    """

    cylinder: Cylinder = section(Cylinder)
    hopper: Hopper | None = section(Hopper, optional=True)  # None: a flat floor
    roof: Roof = section(Roof, optional=True)  # absent: every key at its default
    hole: Hole = section(Hole)
    lifting_arm: LiftingArm = section(LiftingArm)
    wall: Wall = section(Wall, optional=True)  # absent: every key at its default

    @property
    def radius(self) -> float:
        """Inner radius of the cylinder, m."""
        return self.cylinder.diameter / 2.0

    @property
    def hopper_depth(self) -> float:
        """Vertical depth of the hopper below the cylinder, m (0 without one)."""
        if self.hopper is None:
            return 0.0
        return (self.radius - self.hopper.outlet_diameter / 2.0) * math.tan(self.hopper.angle)

    def wall_distances(self) -> tuple[float, float]:
        """``(right, left)``: how far the wall lies from the cable pivot along ``+x`` and ``-x``, m."""
        offset = self.lifting_arm.pivot_offset
        return self.radius - offset, self.radius + offset

    def wall_radius(self, z: np.ndarray) -> np.ndarray:
        """Distance of the wall from the axis at heights ``z``, m.

        Parameters
        ----------
        z : ndarray
            Heights, m, from ``-hopper_depth`` to ``cylinder.height``.

        Returns
        -------
        ndarray
            The cylinder's radius for ``z >= 0``, the hopper cone's below.
        """
        z = np.asarray(z, dtype=float)
        if self.hopper is None:
            return np.full_like(z, self.radius)
        cone = self.radius + np.minimum(z, 0.0) / math.tan(self.hopper.angle)
        return np.where(z >= 0.0, self.radius, cone)

    def roof_height(self, r: np.ndarray) -> np.ndarray:
        """Height of the roof's underside at distances ``r`` from the axis, m."""
        r = np.minimum(np.abs(np.asarray(r, dtype=float)), self.radius)
        return self.cylinder.height + (self.radius - r) * math.tan(self.roof.angle)

    def to_dict(self) -> dict[str, Any]:
        """Return the description as a TOML-shaped nested dict (angles in degrees).

        Every key is present and resolved, the hole's with the keys of its shape;
        ``silo_from_dict(silo.to_dict()) == silo``.
        """
        data = to_tables(self)
        hole = data["hole"]
        data["hole"] = {name: hole["width"] if name == _DIAMETER else hole[name]
                        for name in _hole_fields(self.hole.shape)}
        return data

    def to_toml(self) -> str:
        """Return the description as TOML text that :func:`load_silo` reads back equal."""
        data = self.to_dict()
        lines = ["# siro silo description: SI units, angles in degrees"]
        for part, table in data.items():
            lines += ["", f"[{part}]"]
            lines += [f"{name} = {toml_value(value)}" for name, value in table.items()]
        return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------
# The rules
# ----------------------------------------------------------------------------

#: The key that sizes a circular hole; it fills both the width and the length.
_DIAMETER: Final[str] = "diameter"

_HOLE_KEYS: Final[dict[str, Field]] = keys_of(Hole)
#: The size keys of each shape; the rectangle's are Hole's own width and length.
_HOLE_SIZES: Final[dict[str, dict[str, Field]]] = {
    "circular": {_DIAMETER: Field(rules=(POSITIVE,), unit="m")},
    "rectangular": {name: spec for name, spec in _HOLE_KEYS.items() if spec.unit == "m" and spec.rules == (POSITIVE,)},
}


def _hole_fields(shape: str) -> dict[str, Field]:
    """The keys of a hole of ``shape``, in the order they are written: shape, sizes, the rest."""
    first, *rest = (name for name in _HOLE_KEYS if name not in _HOLE_SIZES["rectangular"])
    return {first: _HOLE_KEYS[first], **_HOLE_SIZES[shape], **{name: _HOLE_KEYS[name] for name in rest}}


def _check_hole_in_roof(silo: Silo) -> Failure | None:
    """The hole must lie on the roof: its farthest point inside the silo's radius."""
    hole = silo.hole
    half = hole.width / 2.0 if hole.shape == "circular" else math.hypot(hole.width, hole.length) / 2.0
    edge = hole.offset + half
    if edge <= silo.radius:
        return None
    return ("hole.offset", f"{format_value(hole.offset)} m",
            f"the hole must lie on the roof: its far edge is {edge:.6g} m from the axis, "
            f"beyond the silo radius {silo.radius:.6g} m")


def _check_pivot_inside(silo: Silo) -> Failure | None:
    """The cable's pivot hangs inside the cylinder."""
    offset = silo.lifting_arm.pivot_offset
    if abs(offset) < silo.radius:
        return None
    return ("lifting_arm.pivot_offset", f"{format_value(offset)} m",
            f"the pivot must lie inside the silo: |offset| below the radius {silo.radius:.6g} m")


def _check_outlet(silo: Silo) -> Failure | None:
    """A hopper narrows: its outlet is smaller than the cylinder."""
    if silo.hopper is None or silo.hopper.outlet_diameter < silo.cylinder.diameter:
        return None
    return ("hopper.outlet_diameter", f"{format_value(silo.hopper.outlet_diameter)} m",
            f"must be smaller than the cylinder's diameter {silo.cylinder.diameter:.6g} m")


_CROSS_CHECKS: Final = (_check_hole_in_roof, _check_pivot_inside, _check_outlet)

_SECTIONS: Final[dict[str, dict[str, Field]]] = tables_of(Silo)
#: Sections a file may leave out: no hopper means a flat floor, no roof a flat roof.
_OPTIONAL_SECTIONS: Final[frozenset[str]] = frozenset(
    name for name, part in sections_of(Silo).items() if part.optional)


# ----------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------


def _validate_hole(source: str, table: Any) -> dict[str, Any]:
    """Validate ``[hole]``: its shape first, then the size keys that shape takes."""
    if not isinstance(table, Mapping):
        return validate_section(source, "hole", table, _SECTIONS["hole"])  # says it must be a table
    shape_key = next(iter(_HOLE_KEYS))
    if shape_key not in table:  # before the size keys, which only the shape makes known
        raise DescriptionError(f"{source}: hole.{shape_key}: missing required key", key=f"hole.{shape_key}",
                               source=source)
    shape = validate_field(source, f"hole.{shape_key}", _HOLE_KEYS[shape_key], table[shape_key])
    sizes = _HOLE_SIZES[shape]
    for other in HOLE_SHAPES:
        for name in _HOLE_SIZES[other].keys() - sizes.keys():
            if name in table:
                raise fail(source, f"hole.{name}", format_value(table[name]),
                           f"a {shape} hole is sized by {' and '.join(sizes)}, not {name}")
    values = validate_section(source, "hole", table, _hole_fields(shape))
    if _DIAMETER in values:
        diameter = values.pop(_DIAMETER)
        values.update(dict.fromkeys(_HOLE_SIZES["rectangular"], diameter))
    return values


def _required_keys(fields: Mapping[str, Field]) -> bool:
    """Whether a section has a key without a default: left out, it is absent (``None``)."""
    return any(spec.required for spec in fields.values())


def silo_from_dict(data: Mapping[str, Any], *, source: str = "<dict>") -> Silo:
    """Validate a TOML-shaped mapping and build a :class:`Silo`.

    Parameters
    ----------
    data : Mapping
        As parsed from the TOML file: the sections ``cylinder``, ``hole``,
        ``lifting_arm`` and optionally ``hopper`` and ``roof``; SI units, angles in
        degrees.
    source : str, optional
        Where ``data`` came from, put at the start of error messages.

    Returns
    -------
    Silo

    Raises
    ------
    DescriptionError
        On the first broken rule, one line ``source: key = value: rule``: a missing
        or unknown key or section, a value of the wrong type, NaN or infinity, a
        diameter, height, friction coefficient or hole size that is not positive,
        a negative offset, reach or depth, a hopper angle outside (0, 90) degrees or
        a roof angle outside [0, 90), a hole of unknown shape or with the size keys
        of the other shape (``diameter`` for a circle, ``width`` and ``length`` for
        a rectangle), a hole that does not lie on the roof, a cable pivot outside
        the cylinder, a wall restitution outside [0, 1], or a hopper outlet as wide
        as the cylinder.
    """
    check_names(source, data, {}, _SECTIONS, what="silo")
    values: dict[str, dict[str, Any] | None] = {}
    for part, fields in _SECTIONS.items():
        if part not in data:
            if part not in _OPTIONAL_SECTIONS:
                raise DescriptionError(
                    f"{source}: [{part}]: missing required section", key=part, source=source)
            # an absent hopper is a flat floor; an absent roof takes its defaults
            values[part] = None if _required_keys(fields) else validate_section(source, part, {}, fields)
        elif part == "hole":
            values[part] = _validate_hole(source, data[part])
        else:
            values[part] = validate_section(source, part, data[part], fields)
    silo = build(Silo, values)
    for check in _CROSS_CHECKS:
        failure = check(silo)
        if failure is not None:
            raise fail(source, *failure)
    return silo


# ----------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------


@lru_cache(maxsize=1)
def default_silo() -> Silo:
    """Return the built-in default silo (``siro/data/default_silo.toml``), parsed once."""
    return load_description(DEFAULT_SILO_PATH, "silo", silo_from_dict)


def load_silo(path: str | os.PathLike[str] | Traversable | None = None) -> Silo:
    """Load and validate a silo description from a TOML file, as :func:`~siro.description.robot.load_robot`.

    ``None`` gives :func:`default_silo`; a broken rule raises
    :class:`~siro.description.errors.DescriptionError`, its message starting with the path.
    """
    return default_silo() if path is None else load_description(path, "silo", silo_from_dict)
