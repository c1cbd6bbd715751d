"""Getting the robot in: through the inspection hole, to the axis, and open without touching.

* The folded robot seen from above is the body's disc and, for each arm, a capsule
  from its hinge to its tip and the tip's pad, all as circles; it passes the hole if
  every circle lies inside it (exact for the convex hole and capsules). A circular
  hole is best met centred; a rectangular one is met centred at the best turn of
  the robot about its axis.
* The lifting arm carries the robot from the hole to the axis if it reaches the
  hole's offset.
* The unfolding is the planar dynamic simulation (:func:`siro.simulation.simulate`)
  from a given initial swing: every arm tip of both platforms must stay inside the
  wall and below the roof. The top platform moves as the simulated body; the bottom
  one hangs level on its crawling cables straight below the top body's bottom face
  (quasi-static: its own swing on the cables is the 3-D model's business). Both
  platforms' arms open as the simulated pair, which lies in the plane of the swing,
  the worst case for three arms at 120 deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.description.robot import Robot
from siro.description.silo import Silo
from siro.model.kinematics import ArmGeometry, arm_points, body_axes, hook_position
from siro.simulation import simulate
from siro.studies.operation.layout import Layout

#: Turns of the robot about its axis tried against a rectangular hole, per arm spacing.
_TURNS = 1201


def folded_circles(layout: Layout, turn: float = 0.0) -> np.ndarray:
    """The folded robot's outline from above as circles, the body disc first.

    Parameters
    ----------
    layout : Layout
    turn : float
        Turn of the robot about its axis, rad.

    Returns
    -------
    ndarray, shape (1 + 4 * arm_count, 3)
        ``x, y`` of each centre and its radius, m: the body disc, then per arm its
        hinge end, its tip end and the two ends of its pad (a plate as wide as
        ``pad_width`` across the arm, as thick as the arm).
    """
    rho = layout.arm_thickness
    tip = layout.hinge_radius + layout.arm_length * math.sin(layout.release_angle)
    half_pad = max(0.0, layout.operation.pad_width / 2.0 - rho)
    # radial and tangential position of each circle of one arm
    local = np.array([[layout.hinge_radius, 0.0], [tip, 0.0], [tip, half_pad], [tip, -half_pad]])
    circles = [np.array([[0.0, 0.0, layout.body_radius]])]
    for azimuth in layout.arm_azimuths():
        phi = azimuth + turn
        x = local[:, 0] * math.cos(phi) - local[:, 1] * math.sin(phi)
        y = local[:, 0] * math.sin(phi) + local[:, 1] * math.cos(phi)
        circles.append(np.column_stack([x, y, np.full(len(local), rho)]))
    return np.concatenate(circles)


@dataclass(frozen=True)
class HoleFit:
    """How the folded robot passes a hole.

    Attributes
    ----------
    shape : str
        ``"circular"`` or ``"rectangular"``.
    width, length : float
        The hole's sides (both the diameter of a circular hole), m.
    clearance : float
        Smallest gap between the robot and the hole's edge, m; negative when it
        does not pass (by that much).
    turn : float
        The robot's turn about its axis that gives this clearance, rad.
    folded_radius : float
        Largest distance of the folded robot's outline from its axis, m.
    """

    shape: str
    width: float
    length: float
    clearance: float
    turn: float
    folded_radius: float


def hole_fit(layout: Layout, shape: str, width: float, length: float) -> HoleFit:
    """The clearance of the folded robot, centred, in a hole of ``shape``.

    Parameters
    ----------
    layout : Layout
    shape : {"circular", "rectangular"}
    width, length : float
        The hole's sides, m (for a circle both are its diameter).

    Returns
    -------
    HoleFit
    """
    circles = folded_circles(layout)
    folded_radius = float(np.max(np.hypot(circles[:, 0], circles[:, 1]) + circles[:, 2]))
    if shape == "circular":
        return HoleFit(shape, width, length, width / 2.0 - folded_radius, 0.0, folded_radius)
    turns = np.linspace(0.0, 2.0 * math.pi / layout.arm_count, _TURNS)
    gaps = np.array([_rectangle_gap(folded_circles(layout, turn), width, length) for turn in turns])
    best = int(np.argmax(gaps))
    return HoleFit(shape, width, length, float(gaps[best]), float(turns[best]), folded_radius)


def _rectangle_gap(circles: np.ndarray, width: float, length: float) -> float:
    """Smallest gap between centred circles and the sides of a ``width`` x ``length`` rectangle."""
    gap_x = width / 2.0 - np.abs(circles[:, 0]) - circles[:, 2]
    gap_y = length / 2.0 - np.abs(circles[:, 1]) - circles[:, 2]
    return float(min(gap_x.min(), gap_y.min()))


def other_hole(silo: Silo) -> tuple[str, float, float]:
    """The other standard hole of the same size: a square for a circle, a circle for a rectangle.

    Returns
    -------
    (shape, width, length)
    """
    hole = silo.hole
    if hole.shape == "circular":
        return "rectangular", hole.width, hole.width
    side = min(hole.width, hole.length)
    return "circular", side, side


@dataclass(frozen=True)
class Unfolding:
    """The opening of the arms at the top of the silo, from an initial swing.

    Attributes
    ----------
    theta0 : float
        Initial cable angle, rad.
    time : ndarray, shape (n,)
        s.
    tips : ndarray, shape (n, 4, 2)
        Horizontal distance from the axis and height above the cylinder's bottom of
        each arm tip (top platform's arms 1 and 2, then the bottom platform's), m.
    wall_clearance : float
        Smallest gap between an arm and the wall over the run, m (negative: it hits).
    roof_clearance : float
        Smallest gap between an arm and the roof, m.
    pivot_height : float
        Height of the suspension pivot (the lifting arm's tip), m.
    """

    theta0: float
    time: np.ndarray
    tips: np.ndarray
    wall_clearance: float
    roof_clearance: float
    pivot_height: float


def unfolding(robot: Robot, layout: Layout, silo: Silo, theta0: float, *, duration: float = 10.0,
              sample_rate: float = 200.0) -> Unfolding:
    """Simulate the opening from the initial swing ``theta0`` and measure the clearances.

    Parameters
    ----------
    robot : Robot
        The planar description the simulation runs on.
    layout : Layout
    silo : Silo
    theta0 : float
        Initial cable angle, rad; the body starts upright (``psi0 = 0``), as in the
        paper's Figs 4-5.
    duration : float
        Simulated time, s: the opening and the swing after it.
    sample_rate : float
        Hz.

    Returns
    -------
    Unfolding
    """
    run = simulate(robot, theta0=theta0, psi0=0.0, duration=duration, sample_rate=sample_rate)
    hook = hook_position(robot.cable.length, run["theta"])
    down, side = body_axes(run["psi"])
    # the bottom platform hangs level on its crawling cables, straight below the top body's bottom face
    bottom_face = hook + layout.body_height * down + np.array([0.0, layout.body_height - layout.step])
    upright = (np.broadcast_to([0.0, -1.0], down.shape), np.broadcast_to([1.0, 0.0], side.shape))
    geometry = ArmGeometry(layout.hinge_depth, layout.hinge_radius, layout.arm_length)
    tips = []
    for top_face, (axis, across) in ((hook, (down, side)), (bottom_face, upright)):
        points = arm_points(top_face, axis, across, run["alpha1"], run["alpha2"], geometry)
        tips += [points["tip1"], points["tip2"]]
    pivot_height = silo.cylinder.height - silo.lifting_arm.depth
    world = np.stack(tips, axis=1) + np.array([0.0, pivot_height])
    radial = np.abs(world[..., 0])
    rho = layout.arm_thickness
    return Unfolding(
        theta0=theta0, time=run.time, tips=world,
        wall_clearance=float(silo.radius - radial.max() - rho),
        roof_clearance=float(np.min(silo.roof_height(radial) - world[..., 1]) - rho),
        pivot_height=pivot_height,
    )


def largest_safe_swing(robot: Robot, layout: Layout, silo: Silo, *, limit: float = math.radians(5.0),
                       samples: int = 21, duration: float = 10.0) -> float:
    """The largest initial swing below which every sampled opening clears the wall and the roof.

    The swing after the opening is not monotonic in ``theta0`` (paper section 4:
    it turns chaotic), so the answer is read from a grid, not a bisection.

    Parameters
    ----------
    robot, layout, silo
    limit : float
        Largest initial swing tried, rad.
    samples : int
        Grid points from 0 to ``limit``.
    duration : float
        Simulated time of each run, s.

    Returns
    -------
    float
        rad; NaN when even the opening without swing touches, ``limit`` when all clear.
    """
    safe = math.nan
    for theta0 in np.linspace(0.0, limit, samples):
        run = unfolding(robot, layout, silo, float(theta0), duration=duration)
        if min(run.wall_clearance, run.roof_clearance) < 0.0:
            break
        safe = float(theta0)
    return safe
