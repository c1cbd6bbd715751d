"""The robot description: frozen dataclasses, validated from TOML.

A description is a TOML document with one top-level key, five sections and one
optional section::

    gravity = 9.81            # m/s^2
    [cable]                   # length (m), hook_mass (kg)
    [platform]                # mass (kg), inertia (kg m^2), hinge_depth, hinge_offset, cm_depth (m)
    [arms]                    # mass (kg), length (m), inertia (kg m^2), *_angle (deg)
    [contact]                 # model, restitution, stiffness, exponent, damping
    [damping]                 # pivot, hook, arms (N m s/rad)
    [operation]               # optional: ball screws, pads, winches, payload, cleaning jet
    [actuators]               # optional: limits of the hinge drives, winch, trolley, hook lock

A file that starts with ``base = "default"`` (the built-in robot) or ``base =
"other.toml"`` (a robot file, its path relative to this one) lists only what differs
from its base: each section it gives is laid key by key over the base's. A file
without ``base`` is complete.

A key left out takes its default, and a derived default follows its inputs: the arm
inertia ``mass * length**2 / 12`` when ``arms.mass`` or ``arms.length`` changes,
``platform.cm_depth`` with ``hinge_depth``, the 3-D keys with the planar ones. That
holds through ``base`` and :meth:`Robot.replace` too, because a robot records which
keys its description left out (:attr:`Robot.omitted`); a key given explicitly keeps
its value.

Everything is SI except angles, which the file gives in degrees and the
dataclasses hold in radians. Every key is declared once, as a field of its
section's dataclass with its rule, unit and default (:func:`siro.description.keys.key`);
the cross-key checks are in :data:`_CROSS_CHECKS`. :func:`robot_from_dict` is the only way in, so a
:class:`Robot` built by it is always valid. Constructing the dataclasses by hand
skips validation and is meant for code that already holds validated numbers.

Geometry (body frame, origin at the hook O1, ``up`` along the body axis away from
the body, which hangs along ``-up``):

* ``hinge_depth`` *a*: distance from O1 down the body axis to the arm hinges.
* ``hinge_offset`` *b*: lateral distance of each hinge from the body axis.
* ``cm_depth``: depth of the platform's own centre of mass below O1.
* An arm's centre of mass is at mid-length.
* The opening angle alpha is measured from ``up``: alpha = 0 means the arm
  points straight up along the body; it grows as the arm falls outward.
  ``fold_angle`` is the inner stop (arm resting against the body),
  ``stop_angle`` the outer stop (the shoulder), ``release_angle`` where the arm
  starts.
"""

from __future__ import annotations

import dataclasses
import os
import pathlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache, lru_cache
from importlib.resources import files
from importlib.resources.abc import Traversable
from typing import Any, Final

from siro.description.bases import BASE_DEFAULT, omitted_keys, over_base
from siro.description.body3d import SECTIONS_3D, Body3D, body3d_from_dict
from siro.description.equipment import Actuators, Operation
from siro.description.errors import DescriptionError, fail, format_value
from siro.description.keys import build, key, section, sections_of, tables_of, to_tables
from siro.description.rules import (
    ANGLE,
    AT_LEAST_ONE,
    NON_NEGATIVE,
    POSITIVE,
    UNIT_INTERVAL,
    Failure,
    check_names,
    validate_section,
    validate_table,
)
from siro.description.toml_files import load_description, read_description, toml_value

__all__ = [
    "BASE_DEFAULT",
    "CONTACT_MODELS",
    "DEFAULT_ROBOT_PATH",
    "SECTIONS_3D",
    "Actuators",
    "Arms",
    "Cable",
    "Contact",
    "Damping",
    "Operation",
    "Platform",
    "Robot",
    "default_robot",
    "load_robot",
    "robot_from_dict",
]

#: The built-in default robot, shipped as package data.
DEFAULT_ROBOT_PATH: Final[Traversable] = files("siro") / "data" / "default_robot.toml"

#: Contact models understood by the simulation.
CONTACT_MODELS: Final[tuple[str, ...]] = ("rigid", "compliant")


# ----------------------------------------------------------------------------
# The dataclasses
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Cable:
    """The cable and the hook at its lower end.

    Attributes
    ----------
    length : float
        Cable length from the suspension pivot to the hook O1, m.
    hook_mass : float
        Mass of the hook, kg. It is the bob of the first pendulum and is *not*
        part of the robot body.
    """

    length: float = key(POSITIVE, unit="m")
    hook_mass: float = key(POSITIVE, unit="kg")


@dataclass(frozen=True)
class Platform:
    """The robot's central body, hanging from the hook O1.

    Attributes
    ----------
    mass : float
        Platform mass without the arms, kg.
    inertia : float
        Planar moment of inertia about the platform's own centre of mass, kg m^2.
    hinge_depth : float
        Distance *a* from O1 down the body axis to the arm hinges, m. May be 0
        (hinges level with the hook).
    hinge_offset : float
        Lateral distance *b* of each hinge from the body axis, m.
    cm_depth : float
        Depth of the platform's own centre of mass below O1, m (resolved: equal
        to ``hinge_depth`` when the file omits it). May be 0.
    """

    mass: float = key(POSITIVE, unit="kg")
    inertia: float = key(POSITIVE, unit="kg m^2")
    hinge_depth: float = key(NON_NEGATIVE, unit="m")
    hinge_offset: float = key(NON_NEGATIVE, unit="m")
    cm_depth: float = key(NON_NEGATIVE, unit="m", derive=lambda v, _: v["hinge_depth"])


@dataclass(frozen=True)
class Arms:
    """The two identical arms, each a rod hinged to the platform.

    Attributes
    ----------
    mass : float
        Mass of one arm, kg.
    length : float
        Length of one arm from hinge to tip, m; its centre of mass is at
        mid-length.
    inertia : float
        Planar moment of inertia of one arm about its own centre of mass, kg m^2
        (resolved: ``mass * length**2 / 12``, a thin rod, when the file omits it).
    fold_angle : float
        Opening angle at which the arm rests against the body (inner stop), rad.
    release_angle : float
        Opening angle at which the arm starts, rad.
    stop_angle : float
        Opening angle at which the shoulder stops the arm (outer stop), rad.
    """

    mass: float = key(POSITIVE, unit="kg")
    length: float = key(POSITIVE, unit="m")
    # A thin uniform rod about its centre.
    inertia: float = key(POSITIVE, unit="kg m^2", derive=lambda v, _: v["mass"] * v["length"] ** 2 / 12.0)
    fold_angle: float = key(ANGLE, unit="deg", angle=True)
    release_angle: float = key(ANGLE, unit="deg", angle=True)
    stop_angle: float = key(ANGLE, unit="deg", angle=True)


@dataclass(frozen=True)
class Contact:
    """How an arm meets its stops.

    Attributes
    ----------
    model : str
        ``"rigid"`` (instantaneous impact with restitution) or ``"compliant"``
        (Hunt-Crossley torque ``k d**n + c d**n * d_dot`` for penetration ``d``).
    restitution : float
        Coefficient of restitution of the rigid model, in [0, 1], dimensionless.
    stiffness : float
        Compliant stiffness ``k``, N m / rad**exponent.
    exponent : float
        Compliant exponent ``n`` (>= 1), dimensionless.
    damping : float
        Hunt-Crossley damping coefficient ``c``, N m s / rad**(exponent + 1).
    """

    model: str = key(choices=CONTACT_MODELS)
    restitution: float = key(UNIT_INTERVAL)
    stiffness: float = key(POSITIVE, unit="N m / rad^exponent", default=1.0e8)
    exponent: float = key(AT_LEAST_ONE, default=1.5)
    damping: float = key(NON_NEGATIVE, unit="N m s / rad^(exponent + 1)", default=3.0e8)


@dataclass(frozen=True)
class Damping:
    """Viscous joint damping.

    Attributes
    ----------
    pivot : float
        At the cable's suspension pivot, N m s/rad.
    hook : float
        At the hook O1, between cable and body, N m s/rad.
    arms : float
        At each arm hinge, N m s/rad.
    """

    pivot: float = key(NON_NEGATIVE, unit="N m s/rad")
    hook: float = key(NON_NEGATIVE, unit="N m s/rad")
    arms: float = key(NON_NEGATIVE, unit="N m s/rad")


@dataclass(frozen=True)
class Robot:
    """A complete, validated robot description (SI units, angles in radians).

    Build one with :func:`robot_from_dict`, :func:`load_robot` or
    :func:`default_robot`; derive variants with :meth:`replace`.

    Attributes
    ----------
    gravity : float
        Gravitational acceleration, m/s^2.
    cable : Cable
    platform : Platform
    arms : Arms
    contact : Contact
    damping : Damping
    operation : Operation
        Resolved: every key at its default when the file has no ``[operation]``.
    actuators : Actuators
        Resolved: every key at its default when the file has no ``[actuators]``.
    body3d : Body3D or None
        The 3-D sections (:data:`SECTIONS_3D`, :mod:`siro.description.body3d`) when
        the file has any, else ``None`` (the 3-D model then derives its default from
        the planar description: :func:`siro.description.body3d.body3d_of`).
    omitted : frozenset of str
        The dotted keys the description left out, each resolved by its default; a
        derived one (``arms.inertia``) is derived again when :meth:`replace` or a file
        naming this robot as its ``base`` changes what it is derived from. Not part of
        equality: two robots with the same values are equal.
    """

    # Order matters twice: a default may read only keys declared before it, and
    # the order is the order of to_dict / to_toml.
    gravity: float = key(POSITIVE, unit="m/s^2")
    cable: Cable = section(Cable)
    platform: Platform = section(Platform)
    arms: Arms = section(Arms)
    contact: Contact = section(Contact)
    damping: Damping = section(Damping)
    operation: Operation = section(Operation, optional=True)
    actuators: Actuators = section(Actuators, optional=True)
    body3d: Body3D | None = None
    omitted: frozenset[str] = field(default=frozenset(), compare=False, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """Return the description as a TOML-shaped nested dict.

        Every key is present, defaults resolved, angles in degrees, so that
        ``robot_from_dict(robot.to_dict()) == robot``. The optional
        ``[operation]`` section is left out while every key in it has its
        default, so that a file without it reads and writes unchanged.

        Returns
        -------
        dict
            ``{"gravity": ..., "cable": {...}, ..., "damping": {...}}`` in the
            units of the TOML file.
        """
        tables = to_tables(self)
        data: dict[str, Any] = tables.pop("")
        for name, table in tables.items():
            if name not in _OPTIONAL_SECTIONS or table != _section_defaults(name):
                data[name] = table
        if self.body3d is not None:
            data.update(self.body3d.to_dict())
        return data

    def to_toml(self) -> str:
        """Return the description as TOML text, the same content as :meth:`to_dict`.

        Returns
        -------
        str
            A document that :func:`load_robot` reads back to an equal robot.
        """
        data = self.to_dict()
        lines = ["# siro robot description: SI units, angles in degrees", ""]
        tables = tables_of(Robot)
        lines += [f"{name} = {toml_value(data[name])}" for name in tables[""]]
        for part in (name for name in (*tables, *SECTIONS_3D) if name and name in data):
            lines += ["", f"[{part}]"]
            lines += [f"{name} = {toml_value(value)}" for name, value in data[part].items()]
        return "\n".join(lines) + "\n"

    def given(self) -> dict[str, Any]:
        """The description as it was given: :meth:`to_dict` without the :attr:`omitted` keys.

        Read back by :func:`robot_from_dict`, it is this robot again, with its derived
        keys derived again; what :meth:`replace` and a file's ``base`` build on.

        Returns
        -------
        dict
            TOML-shaped, as :meth:`to_dict`; a section whose every key was left out is
            an empty table.
        """
        data = self.to_dict()
        for dotted in self.omitted:
            table, _, name = dotted.rpartition(".")
            part = data.get(table, {}) if table else data
            part.pop(name, None)
        return data

    def replace(self, **changes: Any) -> Robot:
        """Return a copy with some values changed, re-validated.

        Parameters
        ----------
        **changes
            Dotted TOML keys and new values in TOML units (degrees for angles),
            e.g. ``robot.replace(**{"cable.length": 3.0, "arms.release_angle": 5.0})``.
            A value of ``None`` removes the key, so an optional key falls back to
            its default (``platform.cm_depth`` to ``hinge_depth``,
            ``arms.inertia`` to the thin rod, ...). A value given sets the key
            explicitly: it keeps its value through later changes.

        Returns
        -------
        Robot
            The new description.

        Raises
        ------
        DescriptionError
            If a key is unknown or a new value breaks a rule.

        Notes
        -----
        A key the description left out (:attr:`omitted`) is resolved again, so
        changing ``arms.length`` changes a derived ``arms.inertia`` with it; an
        inertia the description gives stays as it is unless it is changed (or set to
        ``None``) too.
        """
        data = self.given()
        for dotted, value in changes.items():
            section, _, key = dotted.rpartition(".")
            # An unknown section becomes a table here so that robot_from_dict
            # reports it with the usual message.
            table = data.setdefault(section, {}) if section else data
            if not isinstance(table, dict):
                table = data[section] = {}
            if value is None:
                table.pop(key, None)
            else:
                table[key] = value
        return robot_from_dict(data, source="replace()")


# ----------------------------------------------------------------------------
# The cross-key rules, read by robot_from_dict after every key
# ----------------------------------------------------------------------------

#: Sections a file may leave out; every key in them has a default.
_OPTIONAL_SECTIONS: Final[frozenset[str]] = frozenset(
    part.name or name for name, part in sections_of(Robot).items() if part.optional)


def _check_angle_order(values: Mapping[str, Mapping[str, Any]]) -> Failure | None:
    """Require fold_angle <= release_angle < stop_angle (degrees).

    Any violation shows up at ``release_angle``, so that is the key named.
    """
    arms = values["arms"]
    fold, release, stop = arms["fold_angle"], arms["release_angle"], arms["stop_angle"]
    if fold <= release < stop:
        return None
    return (
        "arms.release_angle",
        f"{format_value(release)} deg",
        "angles must satisfy fold_angle <= release_angle < stop_angle "
        f"(fold {format_value(fold)}, stop {format_value(stop)})",
    )


_CROSS_CHECKS: Final[tuple[Callable[[Mapping[str, Mapping[str, Any]]], Failure | None], ...]] = (
    _check_angle_order,
)


# ----------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------


@cache
def _section_defaults(section: str) -> dict[str, Any]:
    """The values an optional section takes when the file leaves it out (TOML units)."""
    return validate_table("<defaults>", f"{section}.", {}, tables_of(Robot)[section])


def robot_from_dict(data: Mapping[str, Any], *, source: str = "<dict>",
                    directory: str | os.PathLike[str] | None = None) -> Robot:
    """Validate a TOML-shaped mapping and build a :class:`Robot`.

    Parameters
    ----------
    data : Mapping
        As parsed from the TOML file: ``gravity`` and the sections ``cable``,
        ``platform``, ``arms``, ``contact``, ``damping`` and optionally
        ``operation``; SI units, angles in degrees. Integers are accepted
        wherever a float is. With ``base = "default"`` or ``base = "FILE.toml"``
        only what differs from that robot (section by section, key by key).
    source : str, optional
        Where ``data`` came from, put at the start of error messages.
    directory : str or os.PathLike, optional
        What a relative ``base`` path is relative to (the file's folder); the
        working directory when not given.

    Returns
    -------
    Robot
        The validated description, angles converted to radians and optional
        keys resolved.

    Raises
    ------
    DescriptionError
        On the first broken rule, with a one-line message naming the dotted key,
        the value and the rule: a missing or unknown key or section, a value of
        the wrong type (booleans and strings are not numbers), NaN or infinity,
        a mass, length, inertia, gravity or stiffness that is not positive, a
        geometric distance or damping that is negative, ``exponent < 1``,
        ``restitution`` outside [0, 1], an unknown contact model, an angle
        outside [0, 180) degrees, angles not ordered
        ``fold_angle <= release_angle < stop_angle``, or an operation value
        that is not positive (``payload`` and ``load_transfer_time`` may be 0;
        ``jet_spread`` lies in (0, 180) degrees), an actuator limit that is not
        positive; a ``base`` that is not
        ``"default"`` or a readable, valid robot file, or a cycle of bases.
    """
    return _robot_from_dict(data, source, directory, ())


def _robot_from_dict(data: Any, source: str, directory: str | os.PathLike[str] | None,
                     chain: tuple[pathlib.Path, ...]) -> Robot:
    """:func:`robot_from_dict`, ``chain`` the files already read on the way to this one (their bases)."""
    if isinstance(data, Mapping) and "base" in data:
        data = over_base(data, source, directory, chain, build=_robot_from_dict, default=default_robot)
    tables = tables_of(Robot)
    sections = {name: fields for name, fields in tables.items() if name}
    check_names(source, data, tables[""], {**sections, **dict.fromkeys(SECTIONS_3D)}, what="robot")
    values: dict[str, Any] = {"": validate_table(source, "", data, tables[""])}
    for name, fields in sections.items():
        if name not in data and name not in _OPTIONAL_SECTIONS:
            raise DescriptionError(
                f"{source}: [{name}]: missing required section", key=name, source=source
            )
        values[name] = validate_section(source, name, data.get(name, {}), fields)

    for check in _CROSS_CHECKS:
        failure = check(values)
        if failure is not None:
            raise fail(source, *failure)

    robot = build(Robot, values)
    if any(name in data for name in SECTIONS_3D):
        robot = dataclasses.replace(robot, body3d=body3d_from_dict(data, robot, source=source))
        tables = {**tables, **tables_of(Body3D, "platforms")}
    return dataclasses.replace(robot, omitted=omitted_keys(data, tables))


# ----------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------


@lru_cache(maxsize=1)
def default_robot() -> Robot:
    """Return the built-in default robot (``siro/data/default_robot.toml``).

    Returns
    -------
    Robot
        Parsed once and cached; safe to share because it is immutable.
    """
    return load_description(DEFAULT_ROBOT_PATH, "robot", robot_from_dict)


def load_robot(path: str | os.PathLike[str] | Traversable | None = None) -> Robot:
    """Load and validate a robot description from a TOML file.

    Parameters
    ----------
    path : str, os.PathLike, Traversable or None, optional
        The file; ``None`` gives :func:`default_robot`.

    Returns
    -------
    Robot
        The validated description.

    Raises
    ------
    DescriptionError
        If the file cannot be read, is not TOML, or breaks a rule (its ``base``'s
        too); the message starts with the path.
    """
    if path is None:
        return default_robot()
    data, source = read_description(path, "robot")
    if isinstance(path, str | os.PathLike):  # a relative base is relative to the file
        here = pathlib.Path(path)
        return _robot_from_dict(data, source, here.parent, (here.resolve(),))
    return _robot_from_dict(data, source, None, ())
