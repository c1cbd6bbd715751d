"""Holding on the wall: the push force each ball screw needs so that friction carries the robot.

The mechanics (free-body diagrams in ``docs/operation.md``). A platform presses
``n`` arms on the wall; each arm leaves its hinge at the opening angle ``alpha``
(from the platform axis pointing up, so ``alpha > 90 deg`` points down and out) and
its ball screw pushes the pad along the arm with the axial force ``F``. The wall
acts on each pad with a normal force ``N`` and a friction force ``T`` (up); the
weight ``W`` to hold is shared, ``T = W / n``. Along the arm the screw balances
the pad's reaction::

    F = N sin(alpha) - T cos(alpha)                                  (1)

With ``alpha > 90 deg`` the friction that carries the weight also compresses the
arm: the arms form an arch whose keystone is the central body. The arm rests on
its shoulder, which can only push it closed, so the pad's reaction may lean from
the arm's axis towards the wall normal but not beyond the axis::

    N >= T |tan(alpha)|                                              (2)

(at equality the arm is a strut loaded along its axis alone, a self-locking wedge).
Friction with the safety factor ``S`` asks ``mu N >= S T``. The smallest normal
force that satisfies both, put into (1), gives the push force::

    N = T max(S / mu, |tan(alpha)|),   F = N sin(alpha) + T |cos(alpha)|   (3)

When ``S / mu <= |tan(alpha)|`` the arch alone holds (the wedge self-locks) and the
screw only has to carry the arch's thrust ``T / |cos(alpha)|``; otherwise the screw
must press harder the lower the friction. With ``alpha <= 90 deg`` nothing stops
the arm folding up under the load: holding is impossible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.description.silo import Silo
from siro.studies.operation.layout import Layout


def force_per_load(friction: np.ndarray | float, angle: np.ndarray | float,
                   safety: float) -> np.ndarray | float:
    """Push force per newton of friction load on one pad, eq. (3) divided by ``T``.

    Parameters
    ----------
    friction : float or ndarray
        Pad-wall friction coefficient ``mu``.
    angle : float or ndarray
        Arm angle at contact ``alpha``, rad.
    safety : float
        Safety factor ``S`` on friction (>= 1).

    Returns
    -------
    float or ndarray
        ``F / T``, dimensionless; ``inf`` where ``alpha <= 90 deg``.
    """
    friction, angle = np.asarray(friction, dtype=float), np.asarray(angle, dtype=float)
    holds = angle > math.pi / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        lean = np.maximum(safety / friction, np.abs(np.tan(angle)))
        ratio = np.where(holds, lean * np.sin(angle) + np.abs(np.cos(angle)), np.inf)
    return _plain(ratio)


def _plain(value: np.ndarray) -> np.ndarray | float:
    """A float for a 0-d result, so that scalars in give scalars out."""
    return value if np.ndim(value) else float(value)


def required_push_force(weight: np.ndarray | float, friction: np.ndarray | float,
                        angle: np.ndarray | float, safety: float, arm_count: int) -> np.ndarray | float:
    """Axial force each ball screw must produce so that ``arm_count`` pads hold ``weight``.

    Parameters
    ----------
    weight : float or ndarray
        Weight the platform holds, N.
    friction, angle, safety
        As in :func:`force_per_load`.
    arm_count : int
        Arms pressing on the wall.

    Returns
    -------
    float or ndarray
        N per arm; ``inf`` where holding is impossible.
    """
    return _plain(np.asarray(weight, dtype=float) / arm_count * force_per_load(friction, angle, safety))


def holding_capacity(push_force: np.ndarray | float, friction: float, angle: float, safety: float,
                     arm_count: int) -> np.ndarray | float:
    """The largest weight a platform holds with the safety factor when each screw pushes ``push_force``.

    Parameters
    ----------
    push_force : float or ndarray
        Axial force of each ball screw, N (0: the platform does not grip).
    friction, angle, safety, arm_count
        As in :func:`required_push_force`.

    Returns
    -------
    float or ndarray
        N; 0 where holding is impossible.
    """
    return _plain(arm_count * np.asarray(push_force, dtype=float) / force_per_load(friction, angle, safety))


def arm_extension(layout: Layout, radius: float | np.ndarray,
                  angle: float | np.ndarray | None = None) -> float | np.ndarray:
    """Ball screw extension that brings the pad to a wall at ``radius``.

    Parameters
    ----------
    layout : Layout
    radius : float or ndarray
        Distance of the wall from the platform axis, m.
    angle : float or ndarray, optional
        Arm angle, rad; the stop angle (the arm on its shoulder) by default.

    Returns
    -------
    float or ndarray
        m along the arm; negative when the retracted arm already reaches past the wall.
    """
    alpha = layout.stop_angle if angle is None else angle
    return (radius - layout.hinge_radius) / np.sin(alpha) - layout.arm_length


def contact_angle(layout: Layout, radius: float) -> float:
    """Angle of the arm when its pad meets a wall at ``radius``.

    The arms open onto their shoulders and extend there; only an arm too long for
    the silo meets the wall on its way down, before the horizontal, where it jams.

    Returns
    -------
    float
        The stop angle, or ``asin((radius - hinge_radius) / arm_length)`` < 90 deg
        for an arm that jams, rad.
    """
    if arm_extension(layout, radius) >= 0.0:
        return layout.stop_angle
    return math.asin(min(1.0, (radius - layout.hinge_radius) / layout.arm_length))


def minimum_friction(weight: float, push_force: float, angle: float, safety: float, arm_count: int) -> float:
    """The smallest friction coefficient at which ``push_force`` per arm holds ``weight``.

    Inverts eq. (3) on its friction branch; ``inf`` when even the self-locking arch
    needs more than ``push_force`` (or ``alpha <= 90 deg``).
    """
    if angle <= math.pi / 2:
        return math.inf
    share = weight / arm_count
    if share / abs(math.cos(angle)) > push_force:
        return math.inf
    return safety * math.sin(angle) / (push_force / share - abs(math.cos(angle)))


@dataclass(frozen=True)
class Holding:
    """One platform holding the whole robot in a silo.

    Attributes
    ----------
    weight : float
        The robot with its payload, N.
    friction : float
        Pad-wall friction coefficient.
    safety : float
        Safety factor on friction.
    contact_angle : float
        Arm angle at the wall, rad.
    extension : float
        Ball screw extension that reaches the wall with the arm on its shoulder, m;
        negative when the arm meets the wall before it opens fully (and jams).
    push_force : float
        Required axial force per ball screw, N (``inf``: impossible).
    available_force : float
        The ball screw's largest force, N.
    normal_force, friction_force : float
        Per pad at the required push force, N.
    self_locking : bool
        The arch holds by itself (``S / mu <= |tan alpha|``).
    minimum_friction : float
        Lowest friction coefficient the available force holds the robot on.
    """

    weight: float
    friction: float
    safety: float
    contact_angle: float
    extension: float
    push_force: float
    available_force: float
    normal_force: float
    friction_force: float
    self_locking: bool
    minimum_friction: float

    @property
    def possible(self) -> bool:
        """The available force holds the robot with the safety factor."""
        return self.push_force <= self.available_force


def holding(layout: Layout, silo: Silo, safety: float) -> Holding:
    """How one platform of ``layout`` holds the whole robot on the wall of ``silo``.

    Parameters
    ----------
    layout : Layout
    silo : Silo
    safety : float
        Safety factor on friction (>= 1).

    Returns
    -------
    Holding
    """
    mu, n = silo.cylinder.wall_friction, layout.arm_count
    alpha = contact_angle(layout, silo.radius)
    weight = layout.weight
    force = required_push_force(weight, mu, alpha, safety, n)
    share = weight / n
    finite = math.isfinite(force)
    return Holding(
        weight=weight, friction=mu, safety=safety, contact_angle=alpha,
        extension=float(arm_extension(layout, silo.radius)), push_force=force,
        available_force=layout.operation.max_push_force,
        normal_force=share * max(safety / mu, abs(math.tan(alpha))) if finite else math.inf,
        friction_force=share, self_locking=finite and safety / mu <= abs(math.tan(alpha)),
        minimum_friction=minimum_friction(weight, layout.operation.max_push_force, alpha, safety, n),
    )


@dataclass(frozen=True)
class HoldingSweep:
    """The required push force along one design variable, the others at the design point.

    Attributes
    ----------
    name : str
        ``"friction"``, ``"angle"``, ``"mass"`` or ``"diameter"``.
    label : str
        Axis label with its unit (degrees for the angle).
    values : ndarray
        The variable in the label's unit.
    push_force : ndarray
        N per arm; ``inf`` where holding is impossible.
    reachable : ndarray of bool
        The arms reach the wall within the ball screw's stroke (and do not jam).
    design : float
        The design point, in the label's unit.
    """

    name: str
    label: str
    values: np.ndarray
    push_force: np.ndarray
    reachable: np.ndarray
    design: float


def holding_sweeps(layout: Layout, silo: Silo, safety: float, points: int = 200) -> tuple[HoldingSweep, ...]:
    """The required push force against friction, arm angle, robot mass and silo diameter.

    Parameters
    ----------
    layout : Layout
    silo : Silo
    safety : float
    points : int
        Samples along each variable.

    Returns
    -------
    tuple of HoldingSweep
    """
    mu, n, g = silo.cylinder.wall_friction, layout.arm_count, layout.gravity
    alpha = contact_angle(layout, silo.radius)
    weight, stroke = layout.weight, layout.operation.stroke

    def reach_ok(extension: np.ndarray) -> np.ndarray:
        return (extension >= 0.0) & (extension <= stroke)

    friction = np.linspace(0.05, 1.2, points)
    angles = np.linspace(math.radians(90.5), math.radians(150.0), points)
    masses = np.linspace(0.25, 3.0, points) * layout.mass
    diameters = np.linspace(0.5, 2.5, points) * silo.cylinder.diameter
    contact = np.array([contact_angle(layout, d / 2.0) for d in diameters])
    extension = np.full(points, float(arm_extension(layout, silo.radius, alpha)))
    return (
        HoldingSweep("friction", "pad-wall friction coefficient", friction,
                     required_push_force(weight, friction, alpha, safety, n), reach_ok(extension), mu),
        HoldingSweep("angle", "arm angle at contact (deg)", np.degrees(angles),
                     required_push_force(weight, mu, angles, safety, n),
                     reach_ok(arm_extension(layout, silo.radius, angles)), math.degrees(alpha)),
        HoldingSweep("mass", "robot mass with payload (kg)", masses,
                     required_push_force(masses * g, mu, alpha, safety, n), reach_ok(extension), layout.mass),
        HoldingSweep("diameter", "silo diameter (m)", diameters,
                     required_push_force(weight, mu, contact, safety, n),
                     reach_ok(arm_extension(layout, diameters / 2.0, contact)), silo.cylinder.diameter),
    )
