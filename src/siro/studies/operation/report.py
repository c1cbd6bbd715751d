"""The ``siro plan`` report: a verdict per check, the figures, the plan file.

:func:`write_report` writes, into one folder, ``report.html`` (self-contained),
``report.md``, ``plan.json`` (the checks, the numbers and the timed phase
sequence), ``figures/*.png`` and the two descriptions it was made from
(``silo.toml``, ``robot.toml``). The folder is built beside the target and swapped
in at the end, so a failed run leaves the previous report intact.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import pathlib

from siro._files import atomic_folder, claim_folder
from siro.presentation.document import (
    Document,
    Paragraph,
    Section,
    Table,
    to_html,
    to_markdown,
)
from siro.studies.operation import figures as operation_figures
from siro.studies.operation.coverage import CLASSES
from siro.studies.operation.deployment import HoleFit
from siro.studies.operation.gait import INVARIANTS
from siro.studies.operation.plan import Check, Plan

#: How each missed region is filled, or why it is not.
_FILLS: dict[str, str] = {
    "between bands": "the fill passes, offset by a fraction of the step",
    "behind the arm pads": "partly the fill passes (their pads press elsewhere); the rest needs the robot turned",
    "near the roof": "none: the tool on the bottom platform cannot rise higher",
    "near the bottom": "none: the pads cannot grip lower",
    "hopper cone": "none: the cone lies below the lowest grip and the jet blows horizontally",
}


def quantity(value: float, unit: str) -> str:
    """A check's value with its unit, in the precision a designer reads it at (``""``: a share)."""
    if not math.isfinite(value):
        return "impossible" if value > 0 else "n/a"
    if unit == "m":
        return f"{value * 1000:.0f} mm" if abs(value) < 1 else f"{value:.2f} m"
    if unit == "":
        return f"{value:.1%}"
    if unit == "violations":
        return f"{value:.0f} violations"
    return f"{value:.0f} {unit}"


def _verdicts(checks: tuple[Check, ...]) -> Table:
    rows = tuple((c.name, "yes" if c.passed else "no", quantity(c.value, c.unit), quantity(c.limit, c.unit),
                  quantity(c.margin, c.unit), c.advice) for c in checks)
    return Table(("check", "passes", "value", "limit", "margin", "what to change / note"), rows,
                 "A margin is how far inside (positive) or outside (negative) its limit each value lies.")


def _hole_text(fit: HoleFit) -> str:
    """The hole, and for a rectangle the robot's best turn in it."""
    if fit.shape == "circular":
        return f"circular hole of {fit.width:g} m"
    return (f"{fit.width:g} x {fit.length:g} m rectangular hole (turned {math.degrees(fit.turn):.0f} deg about "
            "its axis)")


def _opening_text(plan: Plan) -> Paragraph:
    """How the opening is computed, how close it comes at the plan's swing, and the largest clear swing."""
    silo, opened, swings = plan.silo, plan.unfolding, plan.swing_limit
    beyond = swings.beyond()
    return Paragraph(
        f"The arms open on the full {plan.robot.cable.length:g} m cable below the pivot, "
        f"{silo.lifting_arm.depth:g} m under the roof and {silo.lifting_arm.pivot_offset:g} m off the axis. The "
        "planar engine runs the opening in this silo: the top platform is its body, whose hook, hinges and arm "
        "tips meet the wall as points; the arms are "
        f"{plan.layout.arm_thickness * 1000:.0f} mm thick, so the top platform's clearance is the engine's "
        "smallest gap less that. What the engine does not model is checked by geometry: the bottom platform, "
        "hanging level below the top body's bottom face with its arms opening like the simulated pair, and the "
        "roof, for both platforms' arm tips, each by the arm thickness. An opening is clear when the engine's "
        "run has no wall contact and these clearances are non-negative. From an initial swing of "
        f"{math.degrees(opened.theta0):g} deg the top platform stays {quantity(opened.top_wall_clearance, 'm')} "
        f"from the wall ({opened.wall_contacts} wall hit(s) in the engine), the bottom platform "
        f"{quantity(opened.bottom_wall_clearance, 'm')} (its {opened.bottom_closest[0]}, from the "
        f"{opened.bottom_closest[1].replace('_', ' ')}) and the arm tips "
        f"{quantity(opened.roof_clearance, 'm')} from the roof"
        + (f": {'; '.join(opened.obstacles())}" if opened.obstacles() else "")
        + f". {_sentence(swings.describe())}" + (f". Beyond it, {beyond}." if beyond else "."))


def _sentence(clause: str) -> str:
    """``clause`` with its first letter in capitals (``str.capitalize`` lowers the rest)."""
    return clause[:1].upper() + clause[1:]


def _swing_table(plan: Plan) -> Table:
    """Every initial swing tried: each clearance, the engine's wall hits, the verdict."""
    rows = []
    for opened in plan.swing_limit.openings:
        contact = opened.first_contact
        rows.append((f"{math.degrees(opened.theta0):.2f}", quantity(opened.top_wall_clearance, "m"),
                     quantity(opened.bottom_wall_clearance, "m"), quantity(opened.roof_clearance, "m"),
                     f"{opened.wall_contacts}", "" if contact is None else contact.describe(),
                     "clear" if opened.opens_clear else "not clear"))
    return Table(("initial swing (deg)", "top platform to the wall (engine, less the thickness)",
                  "bottom platform to the wall (geometry)", "arm tips to the roof", "engine wall hits",
                  "first wall hit (top platform)", "opening"), tuple(rows),
                 "The openings of the grid that gives the largest clear swing (planar engine in this silo).")


def _minutes(seconds: float) -> str:
    return f"{seconds / 60.0:.1f} min"


def build_document(plan: Plan, folder: pathlib.Path) -> Document:
    """The report's content; the figures are written into ``folder`` on the way."""
    silo, layout, hold, cover = plan.silo, plan.layout, plan.holding, plan.coverage
    op = layout.operation
    deg = math.degrees
    figures = {name: draw(plan, folder) for name, draw in operation_figures.FIGURES.items()}
    passed = sum(c.passed for c in plan.checks)
    summary = Paragraph(
        f"{passed} of {len(plan.checks)} checks pass. The whole job (first grip, climb to the highest stop, "
        f"{len(cover.stops)} cleaning pass(es), back to the top) takes {_minutes(plan.cleaning_time)} and cleans "
        f"{cover.fraction:.1%} of the inner wall.")
    fit, other = plan.hole, plan.other_hole
    deployment = Section("Deployment", (
        Paragraph(f"Folded, the robot is {2 * fit.folded_radius * 1000:.0f} mm across (arms at the release angle "
                  f"{deg(layout.release_angle):g} deg, pads included). In the silo's {_hole_text(fit)} it has "
                  f"{fit.clearance * 1000:.0f} mm of clearance; in a {_hole_text(other)} it would have "
                  f"{other.clearance * 1000:.0f} mm. The lifting arm reaches {silo.lifting_arm.reach:g} m from the "
                  f"hole, which is {silo.hole.offset:g} m off the axis."),
        _opening_text(plan),
        Paragraph(f"Open at {deg(hold.contact_angle):.0f} deg, each ball screw extends {hold.extension * 1000:.0f} mm "
                  f"of its {op.stroke * 1000:.0f} mm stroke to reach the wall."),
        figures["deployment"], figures["opening"], _swing_table(plan)))
    holding = Section("Holding on the wall", (
        Paragraph(f"One platform's {layout.arm_count} arms press on the wall at {deg(hold.contact_angle):.0f} deg "
                  f"from the vertical (pointing down and out) and must hold the whole robot, {hold.weight:.0f} N "
                  f"with the payload, with a safety factor of {hold.safety:g} on the friction coefficient "
                  f"{hold.friction:g}. The arms form an arch whose keystone is the body: the friction that carries "
                  "the weight also compresses them, and the arm's shoulder stops the pad's reaction leaning past "
                  "the arm (docs/operation.md). Each ball screw must push "
                  f"{quantity(hold.push_force, 'N')} (it has {hold.available_force:.0f} N), each pad presses "
                  f"{quantity(hold.normal_force, 'N')} on the wall and carries {hold.friction_force:.0f} N. "
                  + ("The arch locks by itself here: with more friction the force stays the arch's thrust. "
                     if hold.self_locking else "")
                  + ("Holding is impossible at any friction with this force."
                     if math.isinf(hold.minimum_friction) else
                     f"Below a friction coefficient of {hold.minimum_friction:.2f} the available force is not "
                     "enough and holding is impossible.")),
        figures["holding"]))
    cycle = plan.cycles["down"]
    phase_rows = tuple((f"{start:.0f}", f"{phase.duration:.1f}", phase.describe())
                       for phase, start in zip(cycle.phases, cycle.start))
    crawling = Section("Crawling", (
        Paragraph(f"The gait of the paper's Fig. 2, a step of {layout.step:g} m (the distance of the platforms at "
                  f"a stop). The working range is {plan.reach.lowest:.2f} to {plan.reach.highest:.2f} m (top "
                  "platform's hinges); crawling it takes "
                  f"{_minutes(plan.travel_time['down'])} down and {_minutes(plan.travel_time['up'])} up at cable "
                  f"speeds of {op.suspension_speed:g} m/s (suspension) and {op.crawling_speed:g} m/s (crawling), "
                  f"ball screws at {op.screw_speed * 1000:g} mm/s and {op.load_transfer_time:g} s per load "
                  "transfer."),
        figures["cycles"],
        Table(("start (s)", "duration (s)", "phase"), phase_rows, "One step down, K to K+2."),
        Paragraph("Checked at every sample of the whole job: " + "; ".join(INVARIANTS.values()) + ". "
                  + (f"{len(plan.timeline.violations)} violations found." if plan.timeline.violations else
                     "None is violated."))))
    missed_rows = tuple((name, f"{plan.coverage.first_pass_missed[name]:.1f}", f"{cover.area(name):.1f}",
                         f"{cover.area(name) / cover.total_area:.1%}", _FILLS[name]) for name in CLASSES[2:])
    time_rows = tuple((segment.name, _minutes(
        plan.timeline.start[segment.stop - 1] + plan.timeline.phases[segment.stop - 1].duration
        - plan.timeline.start[segment.first])) for segment in plan.segments)
    stops = sum(len(s) for s in cover.stops)
    coverage = Section("Coverage and cleaning time", (
        Paragraph(f"The jet stands {op.jet_standoff:g} m off the wall, reaches {op.jet_reach:g} m and fans "
                  f"{deg(op.jet_spread):g} deg: it cleans a band {2 * cover.band_half_height:.2f} m high at each "
                  f"stop, against a step of {layout.step:g} m, so {len(cover.stops)} pass(es) close the gaps. "
                  f"The first pass cleans {cover.first_pass_fraction:.1%} of the wall, all passes "
                  f"{cover.fraction:.1%} ({stops} stops of {op.tool_turns:g} turns in "
                  f"{op.tool_turns * op.tool_period:g} s)."),
        figures["coverage"],
        Table(("missed region", "after the first pass (m^2)", "after all passes (m^2)", "share of the wall",
               "filled by"), missed_rows),
        Table(("part of the job", "time"), (("first grip after the opening", _minutes(plan.first_grip_time)),
                                            *time_rows, ("total", _minutes(plan.cleaning_time)))),
        figures["job"]))
    inputs = Section("Inputs", (Paragraph(
        "silo.toml and robot.toml beside this report are the descriptions this plan was made from (every key "
        "resolved); plan.json holds the checks, the numbers and the whole timed phase sequence (SI units, "
        "radians)."),))
    subtitle = (f"A {silo.cylinder.diameter:g} m x {silo.cylinder.height:g} m silo, a {layout.mass:g} kg robot with "
                "its payload; computed by siro.")
    return Document("SIRO in the silo: deployment, holding, crawling and cleaning", subtitle,
                    (Section("Verdicts", (summary, _verdicts(plan.checks))), deployment, holding, crawling,
                     coverage, inputs))


def _robot_toml(plan: Plan) -> str:
    """The robot the plan read, its 3-D sections included (all numbers resolved)."""
    return dataclasses.replace(plan.robot, body3d=plan.body).to_toml()


def write_report(plan: Plan, out: str | os.PathLike, *, force: bool = False) -> pathlib.Path:
    """Write the whole report folder; returns the path of ``report.html``.

    Parameters
    ----------
    plan : Plan
    out : path-like
        The folder, created or replaced whole: replaced when siro wrote it (it holds
        :data:`siro._files.MARKER`) or it is empty.
    force : bool
        Replace any other folder too (never a file or the working directory).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    siro._files.OutputError
        ``out`` may not be replaced (:func:`siro._files.claim_folder`).
    """
    out = pathlib.Path(out)
    claim_folder(out, force=force)
    with atomic_folder(out, command="siro plan") as staging:
        document = build_document(plan, staging)
        (staging / "report.md").write_text(to_markdown(document))
        (staging / "report.html").write_text(to_html(document, staging))
        (staging / "plan.json").write_text(json.dumps(plan.to_dict(), indent=1, allow_nan=False))
        (staging / "silo.toml").write_text(plan.silo.to_toml())
        (staging / "robot.toml").write_text(_robot_toml(plan))
    return out / "report.html"
