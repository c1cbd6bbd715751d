"""The whole operation in a silo: every check with its verdict, the timed phases, the coverage.

:func:`make_plan` runs the four parts (deployment, holding, crawling, coverage)
on a silo and a robot and gathers a :class:`Plan`: the numbers, a :class:`Check`
per requirement (pass, or fail with its margin and what to change), and the
phase sequence of the whole job with its times. The job is: grip where the robot
opened, climb to the highest stop, clean down the silo stopping every step (the
first pass), then as many passes offset by a fraction of the step as the gaps
between bands need, alternately up and down, and end at the highest stop.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from siro.description.body3d import Body3D
from siro.description.keys import setting, validate_settings
from siro.description.robot import Robot
from siro.description.rules import AT_LEAST_ONE, Rule
from siro.description.silo import Silo
from siro.studies.operation import deployment, holding, opening, schedule
from siro.studies.operation.coverage import (
    CLASSES,
    Coverage,
    band_half_height,
    coverage,
)
from siro.studies.operation.gait import INVARIANTS, Gait, Timeline, gait_of
from siro.studies.operation.layout import Layout, layout_of

_SWING = Rule(lambda v: 0.0 <= v < 90.0, "must lie in [0, 90) deg")
_SHARE = Rule(lambda v: 0.0 < v <= 1.0, "must lie in (0, 1]")


@dataclass(frozen=True)
class PlanSettings:
    """What the plan is asked to meet.

    Attributes
    ----------
    safety_factor : float
        On the friction that holds the robot (>= 1).
    theta0 : float
        Initial swing of the cable when the arms are released, rad.
    coverage_target : float
        Share of the wall's area the cleaning must reach, in (0, 1].
    """

    safety_factor: float = setting(2.0, AT_LEAST_ONE)
    # held in rad, checked and shown in degrees, as the user gives it
    theta0: float = setting(math.radians(0.5), _SWING, unit="deg", angle=True)
    coverage_target: float = setting(0.9, _SHARE)

    def __post_init__(self) -> None:
        validate_settings(self)


@dataclass(frozen=True)
class Check:
    """One requirement and its verdict.

    Attributes
    ----------
    name : str
    passed : bool
    value, limit : float
        What was found and what it is compared with, in ``unit``.
    margin : float
        How far inside (positive) or outside (negative) the limit, in ``unit``.
    unit : str
    advice : str
        What to change when it fails; a note when it passes.
    """

    name: str
    passed: bool
    value: float
    limit: float
    margin: float
    unit: str
    advice: str


@dataclass(frozen=True)
class Segment:
    """A named stretch of the job's phases: ``phases[first:stop]`` of the timeline."""

    name: str
    first: int
    stop: int


@dataclass(frozen=True)
class Plan:
    """Everything :func:`make_plan` found.

    Attributes
    ----------
    silo, robot, body, layout, settings
        What it was made from.
    hole, other_hole : deployment.HoleFit
        The folded robot in the silo's hole, and in the other standard shape of
        the same size.
    unfolding : opening.Unfolding
        The opening from ``settings.theta0``, in the planar engine with the silo's wall.
    swing_limit : opening.SwingLimit
        The openings from a grid of initial swings: the largest that opens clear, and
        what happens beyond it.
    holding : holding.Holding
    sweeps : tuple of holding.HoldingSweep
    gait : Gait
    reach : schedule.WorkingRange
    cycles : dict of str to Timeline
        One crawling cycle down from the highest stop and one up to it (positions
        K, K+1, K+2 of the paper's Fig. 2).
    travel_time : dict of str to float
        Time to crawl the working range down and up without cleaning, s.
    timeline : Timeline
        The whole job.
    segments : tuple of Segment
    first_grip_time : float
        Time from the opening to the first grip (arms extended, cables slack), s.
    coverage : Coverage
    checks : tuple of Check
        Every requirement with its verdict (filled in by :func:`make_plan` from the rest).
    """

    silo: Silo
    robot: Robot
    body: Body3D
    layout: Layout
    settings: PlanSettings
    hole: deployment.HoleFit
    other_hole: deployment.HoleFit
    unfolding: opening.Unfolding
    swing_limit: opening.SwingLimit
    holding: holding.Holding
    sweeps: tuple[holding.HoldingSweep, ...]
    gait: Gait
    reach: schedule.WorkingRange
    cycles: dict[str, Timeline]
    travel_time: dict[str, float]
    timeline: Timeline
    segments: tuple[Segment, ...]
    first_grip_time: float
    coverage: Coverage
    checks: tuple[Check, ...] = ()

    @property
    def cleaning_time(self) -> float:
        """From the opening to the end of the last pass, crawling and cleaning, s."""
        return self.first_grip_time + self.timeline.duration

    @property
    def passed(self) -> bool:
        """Every check passes."""
        return all(check.passed for check in self.checks)

    def to_dict(self) -> dict[str, object]:
        """The plan as JSON-ready data: settings, checks, the numbers and the timed phases (SI, rad)."""
        cover = self.coverage
        segment_of = {i: s.name for s in self.segments for i in range(s.first, s.stop)}
        phases = self.timeline.to_records()
        for record in phases:
            record["segment"] = segment_of[record["index"]]
            record["start"] += self.first_grip_time
        return _json_ready({
            "settings": {"safety_factor": self.settings.safety_factor, "theta0": self.settings.theta0,
                         "coverage_target": self.settings.coverage_target},
            "silo": self.silo.to_dict(),
            "robot": self.robot.to_dict(),
            "body3d": self.body.to_dict(),
            "checks": [check.__dict__ for check in self.checks],
            "deployment": {"hole": self.hole.__dict__, "other_hole": self.other_hole.__dict__,
                           "opening": self.unfolding.summary(), "swing_limit": self.swing_limit.summary()},
            "holding": dict(self.holding.__dict__),
            "working_range": self.reach.__dict__,
            "travel_time": self.travel_time,
            "coverage": {
                "fraction": cover.fraction, "first_pass_fraction": cover.first_pass_fraction,
                "band_height": 2.0 * cover.band_half_height, "wall_area": cover.total_area,
                "area": {name: cover.area(name) for name in CLASSES},
                "first_pass_missed": cover.first_pass_missed, "stops": [list(s) for s in cover.stops],
            },
            "first_grip_time": self.first_grip_time,
            "cleaning_time": self.cleaning_time,
            "violations": [v.__dict__ for v in self.timeline.violations],
            "phases": phases,
        })


def _json_ready(value: object) -> object:
    """Plain JSON values: numpy scalars as floats, infinities and NaN as ``None``."""
    if isinstance(value, dict):
        return {key: _json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(item) for item in value]
    if isinstance(value, bool | str | int) or value is None:
        return value
    number = float(value)
    return number if math.isfinite(number) else None


def make_plan(silo: Silo, robot: Robot, body: Body3D, settings: PlanSettings = PlanSettings()) -> Plan:
    """Plan the deployment, holding, crawling and cleaning of ``robot`` in ``silo``.

    Parameters
    ----------
    silo : Silo
    robot : Robot
        The planar description, with its ``[operation]`` section.
    body : Body3D
        The 3-D description (two platforms, three arms each, the step, the tool).
    settings : PlanSettings

    Returns
    -------
    Plan
        A robot that does not fit is a plan with failed checks, never an error.
    """
    layout = layout_of(robot, body)
    op = layout.operation
    hole = silo.hole
    fit = deployment.hole_fit(layout, hole.shape, hole.width, hole.length)
    other = deployment.hole_fit(layout, *deployment.other_hole(silo))
    opened = opening.unfolding(robot, layout, silo, settings.theta0)
    swings = opening.swing_limit(robot, layout, silo)
    hold = holding.holding(layout, silo, settings.safety_factor)
    gait = gait_of(layout, silo, settings.safety_factor)
    reach = schedule.working_range(robot, layout, silo, hold.contact_angle)
    band = 2.0 * band_half_height(op.jet_standoff, op.jet_reach, op.jet_spread)
    stops = schedule.pass_stops(reach, layout.step, schedule.passes_needed(band, layout.step))

    segments, phases = [], []

    def add(name: str, part: list) -> None:
        if part:
            segments.append(Segment(name, len(phases), len(phases) + len(part)))
            phases.extend(part)

    here = reach.unfolding
    add("climb to the highest stop", gait.travel([here, reach.highest], clean=False))
    here = reach.highest
    for j, pass_stops in enumerate(stops):
        if not pass_stops:
            continue
        add(f"to the start of pass {j + 1}", gait.travel([here, pass_stops[0]], clean=False))
        direction = "down" if pass_stops[-1] < pass_stops[0] else "up"
        add(f"pass {j + 1} ({'main' if j == 0 else 'fill'}, {direction})", gait.travel(pass_stops, clean=True))
        here = pass_stops[-1]
    add("back to the highest stop", gait.travel([here, reach.highest], clean=False))
    timeline = gait.simulate(phases, reach.unfolding)

    cycles = {"down": gait.simulate(gait.cycle(-layout.step), reach.highest),
              "up": gait.simulate(gait.cycle(layout.step), reach.highest - layout.step)}
    travel_time = {direction: sum(phase.duration for phase in gait.travel(path, clean=False))
                   for direction, path in (("down", [reach.highest, reach.lowest]),
                                           ("up", [reach.lowest, reach.highest]))}
    # from the opening: each screw runs out its whole grip extension, then both cables hand over
    first_grip = max(gait.grip_extension, 0.0) / op.screw_speed + 2.0 * op.load_transfer_time
    cover = coverage(layout, silo, stops, hold.contact_angle)
    plan = Plan(silo=silo, robot=robot, body=body, layout=layout, settings=settings, hole=fit, other_hole=other,
                unfolding=opened, swing_limit=swings, holding=hold,
                sweeps=holding.holding_sweeps(layout, silo, settings.safety_factor), gait=gait, reach=reach,
                cycles=cycles, travel_time=travel_time, timeline=timeline, segments=tuple(segments),
                first_grip_time=first_grip, coverage=cover)
    return dataclasses.replace(plan, checks=_checks(plan))


def _check(name: str, value: float, limit: float, margin: float, unit: str, fail: str, note: str = "") -> Check:
    """A :class:`Check` that passes when ``margin >= 0``, with ``fail`` or ``note`` as its advice."""
    passed = bool(margin >= 0.0)
    return Check(name, passed, float(value), float(limit), float(margin), unit, note if passed else fail)


def _checks(plan: Plan) -> tuple[Check, ...]:
    """Every requirement of a plan with its verdict, margin and advice."""
    settings, layout, silo, fit, opened = plan.settings, plan.layout, plan.silo, plan.hole, plan.unfolding
    hold, reach, timeline, cover = plan.holding, plan.reach, plan.timeline, plan.coverage
    op = layout.operation
    deg = math.degrees
    swing = plan.swing_limit.describe()
    # an engine contact leaves the top platform at minus the thickness: the margin fails with it
    wall_note = (f"top platform {opened.top_wall_clearance * 1000:.0f} mm (planar engine, no wall contact, less "
                 f"the arm thickness), bottom platform {opened.bottom_wall_clearance * 1000:.0f} mm (geometry); "
                 f"{swing}")
    roof_fail = ("not known: the planar engine returned no run of the opening (see the wall check)"
                 if math.isnan(opened.roof_clearance) else
                 "lower the robot further (a longer cable or a deeper lifting arm) before releasing the arms")
    wall_fail = (f"{'; '.join(opened.wall_obstacles())}; {swing}: damp the swing before releasing the arms, a "
                 "shorter cable or shorter arms")
    stroke_margin = op.stroke - hold.extension if hold.extension >= 0.0 else hold.extension
    stroke_fail = (f"the arms are {-hold.extension:.3f} m too long for this silo: they meet the wall above the "
                   "horizontal, where nothing holds them; shorter arms or a wider silo"
                   if hold.extension < 0.0 else
                   f"a stroke of at least {hold.extension:.3f} m, or arms {hold.extension - op.stroke:.3f} m longer")
    if math.isinf(hold.push_force):
        force_fail = "arms at or above the horizontal cannot hold: the shoulder does not stop them folding up"
    else:
        force_fail = (f"each screw must push {hold.push_force:.0f} N: a stronger screw, pads that grip better "
                      + (f"(friction >= {hold.minimum_friction:.2f})" if math.isfinite(hold.minimum_friction)
                         else "(no friction is enough: the arch thrust alone exceeds the screw)")
                      + ", a larger stop angle (arms further below the horizontal) or a lighter payload")
    violations = timeline.violations
    gait_fail = "; ".join(f"{v.invariant} at {v.time:.0f} s: {v.detail}" for v in violations[:3])
    if len(violations) > 3:
        gait_fail += f" (and {len(violations) - 3} more)"
    missed = {name: cover.area(name) for name in CLASSES[2:]}
    worst = max(missed, key=missed.get)
    coverage_fail = (f"most missed: {worst}, {missed[worst]:.1f} m^2 ({missed[worst] / cover.total_area:.1%}); "
                     + _COVERAGE_ADVICE[worst])
    highest_span = reach.highest - reach.lowest
    return (
        _check(f"folded robot passes the {silo.hole.shape} hole", fit.clearance, 0.0, fit.clearance, "m",
               f"the folded robot (radius {fit.folded_radius:.3f} m) is {-fit.clearance * 1000:.0f} mm too big: "
               "a smaller hinge radius, thinner arms or pads, or a smaller release angle",
               f"{fit.clearance * 1000:.0f} mm all round at its best turn"),
        _check("lifting arm carries the robot to the axis", silo.lifting_arm.reach, silo.hole.offset,
               silo.lifting_arm.reach - silo.hole.offset, "m",
               f"a lifting arm reaching {silo.hole.offset:.2f} m, or a hole nearer the axis"),
        _check(f"arms open clear of the wall (initial swing {deg(settings.theta0):g} deg)", opened.wall_clearance,
               0.0, opened.wall_clearance, "m", wall_fail, wall_note),
        _check("arms open clear of the roof", opened.roof_clearance, 0.0, opened.roof_clearance, "m", roof_fail),
        _check("arms reach the wall within the ball screw stroke", hold.extension, op.stroke, stroke_margin, "m",
               stroke_fail),
        _check(f"one platform holds the robot (friction {hold.friction:g}, safety factor {hold.safety:g})",
               hold.push_force, hold.available_force, hold.available_force - hold.push_force, "N", force_fail,
               ("the arch locks by itself; " if hold.self_locking else "")
               + f"holds down to a friction of {hold.minimum_friction:.2f}"),
        _check("the robot has room to crawl", highest_span, 0.0, min(highest_span, reach.unfolding - reach.lowest),
               "m", "the silo is too short for the robot on this cable: a shorter cable or step"),
        _check("gait invariants hold at every instant", len(violations), 0.0, 0.0 - len(violations), "violations",
               gait_fail, f"holding reserve {timeline.holding_reserve:.0f} N over the robot's weight; "
               + ", ".join(INVARIANTS)),
        _check("the jet reaches the wall", op.jet_standoff, op.jet_reach, op.jet_reach - op.jet_standoff, "m",
               "a nozzle nearer the wall or a jet that reaches farther"),
        _check(f"covered share of the wall (target {settings.coverage_target:.0%})", cover.fraction,
               settings.coverage_target, cover.fraction - settings.coverage_target, "", coverage_fail),
    )


#: What fills each missed region, for the advice of a failed coverage check.
_COVERAGE_ADVICE: dict[str, str] = {
    "between bands": "a wider jet fan, a nozzle farther from the wall, or a shorter step",
    "behind the arm pads": "a pass with the robot turned by half the arm spacing about its axis",
    "near the roof": "the tool cannot rise higher: a shallower lifting arm, the bottom platform drawn up to the "
                     "top one at the highest stop, or a jet tilted upwards",
    "near the bottom": "let the bottom platform go lower (pads nearer the hopper) or tilt the jet down",
    "hopper cone": "the cone is below the lowest grip: a jet tilted down by the hopper angle at the lowest stop, "
                   "or cleaning it by hand from the outlet",
}
