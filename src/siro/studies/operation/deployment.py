"""Getting the robot in: through the inspection hole and to the axis.

* The folded robot seen from above is the body's disc and, for each arm, a capsule
  from its hinge to its tip and the tip's pad, all as circles; it passes the hole if
  every circle lies inside it (exact for the convex hole and capsules). A circular
  hole is best met centred; a rectangular one is met centred at the best turn of
  the robot about its axis.
* The lifting arm carries the robot from the hole to the axis if it reaches the
  hole's offset.

The arms opening at the top, clear of the wall and the roof, is
:mod:`siro.studies.operation.opening`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.description.silo import Silo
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
