"""The arms opening at the top of the silo, from an initial swing, clear of the wall and the roof.

The opening is the planar engine's run in the plan's silo
(:func:`siro.simulation.simulate` with ``silo=``): the top platform is the simulated
body, and its five points (the hook, both hinges, both arm tips) meet the two wall
lines of the swing plane, with the lifting arm's ``pivot_offset``. Its wall clearance
and contacts are the engine's swing metrics (:func:`siro.analysis.metrics.swing_metrics`):
``min_wall_clearance``, ``first_wall_contact``, ``wall_contacts`` and
``peak_wall_impact_speed``.

The engine's points have no thickness; an arm is a capsule of radius
``arm_thickness`` around its axis, so the top platform's clearance is the engine's
less that radius (the nearest point of a capsule to a straight wall lies on the
circle about the axis' nearest end; the hook and the hinges get the same margin,
which only errs on the safe side). The top platform's arms are the planar
description's, which the engine runs; the bottom platform's are the 3-D
description's (one length unless a robot file sets ``arms3d.length`` apart).
Geometry checks only what the engine does not model:

* the bottom platform, which hangs level on its crawling cables straight below the
  top body's bottom face (quasi-static: its own swing on those cables is the 3-D
  model's business) and opens its arms like the simulated pair; its arm tips, the
  ends of its arms farthest from the axis, must stay inside the wall by the thickness;
* the roof, which every arm tip of both platforms must stay below by the thickness.

Both platforms' arms open in the swing plane, the worst case for three arms at 120
deg. An opening is clear when the engine's run has no wall contact and these
clearances (the top platform's less the thickness, the bottom platform's, the roof's)
are all non-negative. A run the engine cannot finish (arms wedged between the walls
of a silo narrower than the open robot) does not open clear: the clearances are those
of the run up to where it stopped, NaN where nothing of it came back, and the reason
is the engine's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.analysis.metrics import swing_metrics
from siro.description.errors import DescriptionError
from siro.description.robot import Robot
from siro.description.silo import Silo
from siro.model.kinematics import ArmGeometry, arm_points, body_axes, robot_points
from siro.simulation import SimulationError, SimulationResult, simulate
from siro.studies.operation.layout import Layout

#: The arm tips of :attr:`Unfolding.tips`, in its order.
TIP_NAMES: tuple[str, ...] = ("top platform, arm 1", "top platform, arm 2", "bottom platform, arm 1",
                              "bottom platform, arm 2")


@dataclass(frozen=True)
class WallContact:
    """The top platform's first contact with the wall in the engine's run.

    Attributes
    ----------
    time : float
        s (the run's ``first_wall_contact``).
    point : str
        The engine's point on the wall: ``"hook"``, ``"hinge1"``, ``"hinge2"``,
        ``"tip1"`` or ``"tip2"``.
    wall : str
        ``"right_wall"`` (towards ``+x``) or ``"left_wall"``.
    normal_speed : float
        The point's speed into the wall, m/s.
    position : ndarray, shape (2,)
        Where it touches: distance from the silo axis in the swing plane and height
        above the cylinder's bottom, m.
    """

    time: float
    point: str
    wall: str
    normal_speed: float
    position: np.ndarray

    def describe(self) -> str:
        """One clause: which point hits which wall, when and how fast."""
        return (f"{self.point} hits the {self.wall.replace('_', ' ')} at {self.time:.2f} s, "
                f"{self.normal_speed:.2f} m/s")


@dataclass(frozen=True)
class Unfolding:
    """The opening of the arms from an initial swing, and how close it comes to the silo.

    Attributes
    ----------
    theta0 : float
        Initial cable angle, rad.
    time : ndarray, shape (n,)
        s.
    tips : ndarray, shape (n, 4, 2)
        Distance from the silo axis in the swing plane (``+x`` towards the right wall)
        and height above the cylinder's bottom of each arm tip, in :data:`TIP_NAMES`
        order, m.
    pivot : ndarray, shape (2,)
        The suspension pivot (the lifting arm's tip), in the same coordinates, m.
    top_wall_clearance : float
        The engine's ``min_wall_clearance`` less the arm thickness, m: the top
        platform's smallest gap to the wall (negative: it touches).
    bottom_wall_clearance : float
        The bottom platform's arm tips' smallest gap to the wall, by geometry, less the
        arm thickness, m.
    bottom_closest : tuple of (str, str)
        Which of its arms comes closest to which wall: ``("arm 2", "left_wall")``.
    roof_clearance : float
        Smallest gap between an arm tip of either platform and the roof, less the arm
        thickness, m.
    wall_contacts : int
        The engine's ``wall_contacts``: wall hits of the top platform's points.
    peak_wall_impact_speed : float
        The engine's ``peak_wall_impact_speed``, m/s (0 without a contact).
    first_contact : WallContact or None
        The first of them; ``None`` without one.
    engine_failure : str
        Why the engine stopped before ``duration``; ``""`` when the run finished.
    """

    theta0: float
    time: np.ndarray
    tips: np.ndarray
    pivot: np.ndarray
    top_wall_clearance: float
    bottom_wall_clearance: float
    bottom_closest: tuple[str, str]
    roof_clearance: float
    wall_contacts: int
    peak_wall_impact_speed: float
    first_contact: WallContact | None
    engine_failure: str = ""

    @property
    def wall_clearance(self) -> float:
        """The smaller of the two platforms' wall clearances, m (NaN when the engine returned no run)."""
        return float(np.fmin(self.top_wall_clearance, self.bottom_wall_clearance))

    @property
    def opens_clear(self) -> bool:
        """No wall contact in the engine's run, and every clearance non-negative."""
        return not self.obstacles()

    def obstacles(self) -> tuple[str, ...]:
        """Why the opening is not clear, one clause per reason; empty when it is."""
        roof = (f"an arm comes {-self.roof_clearance * 1000.0:.0f} mm into the roof",) if self.roof_clearance < 0.0 else ()
        return self.wall_obstacles() + roof

    def wall_obstacles(self) -> tuple[str, ...]:
        """Why the opening is not clear of the wall, one clause per reason; empty when it is."""
        reasons = [f"the planar engine stopped: {self.engine_failure}"] if self.engine_failure else []
        mm = 1000.0
        if self.first_contact is not None:
            reasons.append(f"the top platform's {self.first_contact.describe()} (planar engine, "
                           f"{self.wall_contacts} wall hit(s))")
        elif self.top_wall_clearance < 0.0:
            reasons.append(f"the top platform's arms come {-self.top_wall_clearance * mm:.0f} mm into the wall "
                           "with their thickness (the engine's points stay clear)")
        if self.bottom_wall_clearance < 0.0:
            arm, wall = self.bottom_closest
            reasons.append(f"the bottom platform's {arm} comes {-self.bottom_wall_clearance * mm:.0f} mm into the "
                           f"{wall.replace('_', ' ')} (geometry)")
        return tuple(reasons)

    def summary(self) -> dict[str, object]:
        """The numbers of the opening for ``plan.json`` (SI, rad; no time series)."""
        contact = self.first_contact
        return {
            "theta0": self.theta0, "opens_clear": self.opens_clear, "obstacles": list(self.obstacles()),
            "wall_clearance": self.wall_clearance, "top_wall_clearance": self.top_wall_clearance,
            "bottom_wall_clearance": self.bottom_wall_clearance, "bottom_closest": list(self.bottom_closest),
            "roof_clearance": self.roof_clearance, "wall_contacts": self.wall_contacts,
            "engine_failure": self.engine_failure,
            "peak_wall_impact_speed": self.peak_wall_impact_speed,
            "first_wall_contact": None if contact is None else {
                "time": contact.time, "point": contact.point, "wall": contact.wall,
                "normal_speed": contact.normal_speed, "position": list(contact.position)},
        }


def unfolding(robot: Robot, layout: Layout, silo: Silo, theta0: float, *, duration: float = 10.0,
              sample_rate: float = 200.0) -> Unfolding:
    """Simulate the opening from the initial swing ``theta0`` in ``silo`` and measure the clearances.

    The top platform's wall clearance and contacts are the engine's swing metrics,
    the clearance less the arm thickness; geometry adds only the bottom platform and
    the roof, which the engine does not model (see the module's docstring).

    Parameters
    ----------
    robot : Robot
        The planar description the simulation runs on (the top platform).
    layout : Layout
        The arm thickness and the bottom platform.
    silo : Silo
        Its wall for the engine, its roof and lifting arm for the geometry.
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
    pivot = np.array([silo.lifting_arm.pivot_offset, silo.cylinder.height - silo.lifting_arm.depth])
    run, failure = _engine_run(robot, silo, theta0, duration, sample_rate)
    if run is None:
        nothing = np.empty((0, len(TIP_NAMES), 2))
        return Unfolding(theta0=theta0, time=nothing[:, 0, 0], tips=nothing, pivot=pivot, top_wall_clearance=math.nan,
                         bottom_wall_clearance=math.nan, bottom_closest=("", ""), roof_clearance=math.nan,
                         wall_contacts=0, peak_wall_impact_speed=math.nan, first_contact=None,
                         engine_failure=failure)
    metrics = swing_metrics(run)
    top = robot_points(robot, run.states)  # the engine's geometry: its points are these
    down, _ = body_axes(run["psi"])
    # the bottom platform hangs level on its crawling cables, straight below the top body's bottom face
    bottom_face = top["hook"] + layout.body_height * down + np.array([0.0, layout.body_height - layout.step])
    upright = (np.broadcast_to([0.0, -1.0], down.shape), np.broadcast_to([1.0, 0.0], down.shape))
    geometry = ArmGeometry(layout.hinge_depth, layout.hinge_radius, layout.arm_length)
    bottom = arm_points(bottom_face, *upright, run["alpha1"], run["alpha2"], geometry)
    tips = np.stack([top["tip1"], top["tip2"], bottom["tip1"], bottom["tip2"]], axis=1) + pivot
    rho = layout.arm_thickness
    bottom_clearance, bottom_closest = _bottom_gap(tips[:, 2:, 0], silo.radius)
    radial = np.abs(tips[..., 0])
    return Unfolding(
        theta0=theta0, time=run.time, tips=tips, pivot=pivot,
        top_wall_clearance=metrics.min_wall_clearance - rho,
        bottom_wall_clearance=bottom_clearance - rho, bottom_closest=bottom_closest,
        roof_clearance=float(np.min(silo.roof_height(radial) - tips[..., 1]) - rho),
        wall_contacts=metrics.wall_contacts, peak_wall_impact_speed=metrics.peak_wall_impact_speed,
        first_contact=_first_contact(run, metrics.first_wall_contact, pivot), engine_failure=failure,
    )


def _engine_run(robot: Robot, silo: Silo, theta0: float, duration: float,
                sample_rate: float) -> tuple[SimulationResult | None, str]:
    """The engine's run of the opening and ``""``, or what of it came back and why it stopped."""
    try:
        return simulate(robot, theta0=theta0, psi0=0.0, duration=duration, sample_rate=sample_rate, silo=silo), ""
    except SimulationError as error:  # e.g. chattering against the wall: the run up to where it stopped
        return (error.result if error.result.time.size else None), str(error)
    except DescriptionError as error:
        if error.key != "theta0":
            raise
        return None, str(error)  # the swing starts the folded robot in the wall
    except (ArithmeticError, np.linalg.LinAlgError) as error:
        # seen with the arms pressed on both walls of a silo narrower than the open robot: the rigid wall
        # contact's solve breaks down (the engine's to fix: it should stop with a status and the run so far)
        return None, f"the engine failed with the arms on the wall ({type(error).__name__}: {error})"


def _bottom_gap(x: np.ndarray, radius: float) -> tuple[float, tuple[str, str]]:
    """The smallest gap of the bottom platform's tips (``x`` from the axis, shape (n, 2)) to the wall, m."""
    gaps = np.stack([radius - x, radius + x])  # to the right wall, to the left wall
    wall, _, arm = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
    return float(gaps.min()), (f"arm {arm + 1}", ("right_wall", "left_wall")[wall])


def _first_contact(run: SimulationResult, time: float, pivot: np.ndarray) -> WallContact | None:
    """The engine's first ``wall_hit`` (at the run's ``first_wall_contact``), or ``None``."""
    if math.isnan(time):
        return None
    hit = next(e for e in run.events if e.kind == "wall_hit")
    state = np.array(list(hit.state_before.values()))
    position = robot_points(run.robot, state)[hit.point] + pivot
    return WallContact(time=time, point=hit.point, wall=hit.stop, normal_speed=float(hit.normal_speed),
                       position=position)


@dataclass(frozen=True)
class SwingLimit:
    """The openings from a grid of initial swings, and the largest below which all open clear.

    Attributes
    ----------
    openings : tuple of Unfolding
        From ``theta0 = 0`` to the largest swing tried, increasing.
    """

    openings: tuple[Unfolding, ...]

    @property
    def theta0(self) -> np.ndarray:
        """The swings tried, rad."""
        return np.array([opening.theta0 for opening in self.openings])

    @property
    def first_not_clear(self) -> Unfolding | None:
        """The smallest swing tried that does not open clear; ``None`` when all do."""
        return next((opening for opening in self.openings if not opening.opens_clear), None)

    @property
    def largest_clear(self) -> float:
        """The largest swing below which every swing tried opens clear, rad.

        NaN when even the smallest does not; the largest swing tried when all do.
        """
        first = self.first_not_clear
        if first is None:
            return self.openings[-1].theta0
        below = [opening.theta0 for opening in self.openings if opening.theta0 < first.theta0]
        return below[-1] if below else math.nan

    @property
    def first_contact(self) -> Unfolding | None:
        """The smallest swing tried at which the engine's points hit the wall; ``None`` if none does."""
        return next((opening for opening in self.openings if opening.first_contact is not None), None)

    def describe(self) -> str:
        """The largest swing that opens clear, in words (degrees, the user's unit)."""
        grid = (f"of {len(self.openings)} swings from 0 to {math.degrees(self.openings[-1].theta0):g} deg")
        if self.first_not_clear is None:
            return f"every initial swing tried opens clear ({grid})"
        if math.isnan(self.largest_clear):
            return f"no initial swing opens clear ({grid})"
        return f"the largest initial swing that opens clear is {math.degrees(self.largest_clear):.2f} deg ({grid})"

    def beyond(self) -> str:
        """What happens beyond the largest clear swing, in words ("" when every swing opens clear).

        The first swing that does not open clear and why, and the first at which the
        engine's points hit the wall: which point, which wall, when and how fast.
        """
        first, contact = self.first_not_clear, self.first_contact
        if first is None:
            return ""
        deg = math.degrees
        text = f"at {deg(first.theta0):.2f} deg " + "; ".join(first.obstacles())
        touch = next((opening for opening in self.openings if opening.top_wall_clearance < 0.0), None)
        if touch is not None and touch is not first and touch is not contact:
            text += f"; the top platform's arms, with their thickness, first touch the wall at {deg(touch.theta0):.2f} deg"
        if contact is None:
            return text + "; the engine's points never hit the wall on this grid"
        if contact is not first:
            text += (f"; the engine's points first hit the wall at {deg(contact.theta0):.2f} deg: "
                     f"the top platform's {contact.first_contact.describe()}")
        return text

    def summary(self) -> dict[str, object]:
        """The grid's numbers for ``plan.json`` (rad, m)."""
        first, contact = self.first_not_clear, self.first_contact
        return {"largest_clear": self.largest_clear,
                "first_not_clear": None if first is None else first.theta0,
                "first_contact": None if contact is None else contact.theta0,
                "openings": [opening.summary() for opening in self.openings]}


def swing_limit(robot: Robot, layout: Layout, silo: Silo, *, limit: float = math.radians(5.0),
                samples: int = 21, duration: float = 10.0) -> SwingLimit:
    """The openings from ``samples`` initial swings from 0 to ``limit``.

    The swing after the opening is not monotonic in ``theta0`` (paper section 4:
    it turns chaotic), so the answer is read from a grid, not a bisection; every
    swing of the grid runs, so that what happens beyond the largest clear one is
    known too.

    Parameters
    ----------
    robot, layout, silo
        As for :func:`unfolding`.
    limit : float
        Largest initial swing tried, rad.
    samples : int
        Grid points from 0 to ``limit``.
    duration : float
        Simulated time of each run, s.

    Returns
    -------
    SwingLimit
    """
    return SwingLimit(tuple(unfolding(robot, layout, silo, float(theta0), duration=duration)
                            for theta0 in np.linspace(0.0, limit, samples)))
