"""The figures of the ``siro plan`` report, each drawn from a :class:`~siro.studies.operation.plan.Plan`.

Every function writes one PNG into ``folder/figures`` and returns the
:class:`~siro.presentation.document.Figure` that links it; the numbers behind the
figures are in the plan's ``plan.json``.
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Callable

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure as MplFigure
from matplotlib.patches import Circle, Patch, Rectangle

from siro.presentation.canvas import subplots
from siro.presentation.document import Figure
from siro.studies.operation.coverage import CLASSES
from siro.studies.operation.deployment import folded_circles
from siro.studies.operation.gait import ACTIONS, PLATFORMS, Timeline
from siro.studies.operation.opening import TIP_NAMES
from siro.studies.operation.plan import Plan

DPI = 110
_ACTION_COLOURS = dict(zip(ACTIONS, ("tab:blue", "lightsteelblue", "tab:orange", "navajowhite", "tab:green",
                                     "tab:purple")))
_PLATFORM_COLOURS = {"top": "tab:red", "bottom": "tab:blue"}
_CLASS_COLOURS = ("#4caf50", "#9ccc65", "#ff9800", "#e53935", "#8e24aa", "#6d4c41", "#9e9e9e")


def _save(figure: MplFigure, folder: pathlib.Path, name: str, caption: str) -> Figure:
    """Write ``figure`` as ``folder/figures/name.png``, close it, and link it with ``caption``."""
    (folder / "figures").mkdir(exist_ok=True)
    figure.savefig(folder / "figures" / f"{name}.png", dpi=DPI)
    return Figure(path=f"figures/{name}.png", caption=caption)


def deployment_figure(plan: Plan, folder: pathlib.Path) -> Figure:
    """The folded robot in the hole, seen from above, and the arm tips' paths while the arms open."""
    figure, (top, side) = subplots(1, 2, figsize=(13, 7),
                                       gridspec_kw={"width_ratios": (1, 1.3)})
    hole, fit = plan.silo.hole, plan.hole
    if hole.shape == "circular":
        top.add_patch(Circle((0, 0), hole.width / 2, fill=False, color="black", linewidth=2, label="hole"))
    else:
        top.add_patch(Rectangle((-hole.width / 2, -hole.length / 2), hole.width, hole.length, fill=False,
                                color="black", linewidth=2, label="hole"))
    for k, (x, y, radius) in enumerate(folded_circles(plan.layout, fit.turn)):
        top.add_patch(Circle((x, y), radius, color="tab:grey" if k == 0 else "tab:blue", alpha=0.5,
                             label="body" if k == 0 else ("arms and pads" if k == 1 else None)))
    extent = 0.6 * max(hole.width, hole.length)
    top.set(xlim=(-extent, extent), ylim=(-extent, extent), aspect="equal", xlabel="x (m)", ylabel="y (m)",
            title=f"folded robot in the {hole.shape} hole: clearance {fit.clearance * 1000:.0f} mm")
    top.legend(loc="lower left", fontsize=8)
    unfold = plan.unfolding
    radius, roof = plan.silo.radius, plan.silo.cylinder.height
    for k, name in enumerate(TIP_NAMES):
        side.plot(unfold.tips[:, k, 0], unfold.tips[:, k, 1], linewidth=0.9, label=name)
    # the robot hanging still before the release: cable, both bodies, folded arms
    layout, (pivot_x, pivot_z) = plan.layout, unfold.pivot
    hook = pivot_z - plan.robot.cable.length
    side.plot([pivot_x, pivot_x], [pivot_z, hook], color="black", linewidth=0.8, label="cable (before release)")
    for face in (hook, hook - layout.step):
        side.add_patch(Rectangle((pivot_x - layout.body_radius, face - layout.body_height), 2 * layout.body_radius,
                                 layout.body_height, color="tab:grey", alpha=0.5))
        hinge = face - layout.hinge_depth  # one column per folded arm, standing up from its hinge
        side.plot([[pivot_x - layout.hinge_radius, pivot_x + layout.hinge_radius]] * 2,
                  [[hinge, hinge], [hinge + layout.arm_length] * 2], color="tab:grey", linewidth=1.5)
    side.axvline(radius, color="black", linewidth=2)
    side.axvline(-radius, color="black", linewidth=2, label="wall")
    r = np.linspace(-radius, radius, 50)
    side.plot(r, plan.silo.roof_height(r), color="black", linewidth=2, linestyle="--", label="roof")
    side.plot([pivot_x], [pivot_z], "kv", label="cable pivot (lifting arm)")
    contact = unfold.first_contact
    if contact is not None:
        side.plot(*contact.position, "r*", markersize=12,
                  label=f"first wall hit ({contact.point}, {contact.time:.2f} s)")
    # the bottom body's underside bounds the view when the engine returned no run (no tips)
    lowest = np.min(unfold.tips[..., 1], initial=hook - layout.step - layout.body_height)
    if unfold.engine_failure:
        outcome = "the planar engine stopped (see the report)"
    else:
        outcome = (f"to the wall: top platform {unfold.top_wall_clearance * 1000:.0f} mm (engine), bottom "
                   f"{unfold.bottom_wall_clearance * 1000:.0f} mm (geometry)")
    side.set(xlim=(-1.15 * radius, 1.15 * radius), ylim=(float(lowest) - 0.8, roof + 0.3), aspect="equal",
             xlabel="distance from the axis in the swing plane (m)", ylabel="height (m)",
             title=f"arm tips while opening from a {math.degrees(unfold.theta0):g} deg swing;\n{outcome}")
    side.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    figure.suptitle("Deployment: through the inspection hole, then the arms open at the top of the silo",
                    fontsize=11)
    return _save(figure, folder, "deployment",
                 "Left: the folded robot seen from above, centred in the hole at its best turn. Right: the paths of "
                 "the arm tips of both platforms in the swing plane while the arms open: the top platform's from the "
                 "planar engine run in this silo, the bottom platform's hanging level below it; the clearances in the "
                 "title are the arms' surfaces', their thickness included.")


def opening_figure(plan: Plan, folder: pathlib.Path) -> Figure:
    """Each platform's clearance to the wall against the initial swing, the engine's wall hits marked."""
    figure, axis = subplots(figsize=(10, 6.5))
    swings = plan.swing_limit
    degrees = np.degrees(swings.theta0)
    top = np.array([opening.top_wall_clearance for opening in swings.openings]) * 1000.0
    bottom = np.array([opening.bottom_wall_clearance for opening in swings.openings]) * 1000.0
    axis.plot(degrees, top, "o-", color=_PLATFORM_COLOURS["top"],
              label="top platform (planar engine's smallest gap less the arm thickness)")
    axis.plot(degrees, bottom, "s-", color=_PLATFORM_COLOURS["bottom"],
              label="bottom platform (geometry, arm thickness included)")
    hit = np.array([opening.first_contact is not None for opening in swings.openings])
    axis.plot(degrees[hit], top[hit], "kx", markersize=10, markeredgewidth=2,
              label="the engine's points hit the wall")
    stopped = np.array([bool(opening.engine_failure) for opening in swings.openings])
    if stopped.any():
        axis.plot(degrees[stopped], np.zeros(stopped.sum()), "|", color="tab:grey", markersize=25,
                  markeredgewidth=2, label="the planar engine stopped early (clearances of the run so far, or none)")
    axis.axhline(0.0, color="black", linewidth=1)
    if swings.first_not_clear is not None:
        largest = swings.largest_clear
        axis.axvspan(0.0 if math.isnan(largest) else math.degrees(largest), degrees[-1], color="tab:red",
                     alpha=0.08, label="beyond the largest swing that opens clear")
    axis.axvline(math.degrees(plan.settings.theta0), color="grey", linestyle="--",
                 label="the plan's initial swing")
    roofs = [opening.roof_clearance for opening in swings.openings if math.isfinite(opening.roof_clearance)]
    roof = f"roof clearance at least {min(roofs):.2f} m at every swing run" if roofs else "no run, no roof clearance"
    axis.set(xlabel="initial cable swing theta0 (deg)", ylabel="smallest clearance to the wall (mm)",
             title=f"Opening clear of the wall: {swings.describe()}\n({roof})")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    return _save(figure, folder, "opening",
                 "The smallest clearance of each platform's arms to the wall over the 10 s after the release, "
                 "against the initial swing: the top platform from the planar engine run in this silo (its points "
                 "less the arm thickness), the bottom platform by geometry; below zero the arm touches the wall.")


def holding_figure(plan: Plan, folder: pathlib.Path) -> Figure:
    """The push force each ball screw needs against friction, arm angle, robot mass and silo diameter."""
    figure, axes = subplots(2, 2, figsize=(12, 8))
    available = plan.layout.operation.max_push_force
    for axis, sweep in zip(axes.flat, plan.sweeps):
        force = np.where(np.isfinite(sweep.push_force), sweep.push_force, np.nan)
        axis.plot(sweep.values, force, color="tab:blue", label="required push force")
        axis.axhline(available, color="tab:red", linestyle="--", label="largest force of the ball screw")
        impossible = ~np.isfinite(sweep.push_force) | (sweep.push_force > available) | ~sweep.reachable
        axis.fill_between(sweep.values, 0, 1, where=impossible, transform=axis.get_xaxis_transform(),
                          color="tab:red", alpha=0.1, label="holding impossible")
        design = np.interp(sweep.design, sweep.values, force)
        if np.isfinite(design) and sweep.values[0] <= sweep.design <= sweep.values[-1]:
            axis.plot([sweep.design], [design], "ko", label="this design")
        possible = force[np.isfinite(force)]  # empty where the arms jam at every value
        axis.set(xlabel=sweep.label, ylabel="push force per arm (N)",
                 ylim=(0, 2.5 * max(available, possible.min() if possible.size else 0.0)))
        axis.grid(alpha=0.3)
    hold = plan.holding
    if hold.contact_angle > math.pi / 2:  # holding.py eq. (3): the arch locks itself for S / mu <= |tan alpha|
        axes[0, 0].axvline(hold.safety / abs(math.tan(hold.contact_angle)), color="grey", linestyle=":",
                           label="the arch locks by itself beyond")
    axes[0, 0].legend(fontsize=8)
    figure.suptitle(f"Holding: push force each of the {plan.layout.arm_count} ball screws of one platform needs "
                    f"to hold the whole robot ({hold.weight:.0f} N) with safety factor {hold.safety:g}", fontsize=11)
    return _save(figure, folder, "holding",
                 "Required axial push force per arm against each design variable, the others at the design point; "
                 "shaded where the ball screw cannot provide it, the arms cannot reach the wall within their stroke, "
                 "or they meet it above the horizontal.")


def _phase_strip(axis: Axes, timeline: Timeline) -> None:
    """Colour each phase's span by its action; label the moves with platform and distance."""
    for phase, start in zip(timeline.phases, timeline.start):
        axis.axvspan(start, start + phase.duration, color=_ACTION_COLOURS[phase.action], alpha=0.9, linewidth=0)
        if phase.action == "move":
            axis.text(start + phase.duration / 2, 0.5, f"{phase.platform}\n{phase.distance:+.1f} m",
                      ha="center", va="center", fontsize=7)
    axis.set_yticks([])


def cycles_figure(plan: Plan, folder: pathlib.Path) -> Figure:
    """One crawling cycle down and one up, K to K+2: phases, heights, cable tensions, push forces."""
    figure, axes = subplots(4, 2, figsize=(13, 9.5), sharex="col",
                                gridspec_kw={"height_ratios": (0.5, 1.4, 1, 1)})
    required = plan.holding.push_force
    for column, (direction, timeline) in enumerate(plan.cycles.items()):
        strip, heights, tensions, forces = axes[:, column]
        _phase_strip(strip, timeline)
        strip.set_title(f"one step {direction}", fontsize=10)
        for k, name in enumerate(PLATFORMS):
            colour = _PLATFORM_COLOURS[name]
            heights.plot(timeline.time, timeline.height[:, k], color=colour, label=f"{name} platform")
            forces.plot(timeline.time, timeline.push_force[:, k], color=colour, label=f"{name} platform")
        for k, sample in enumerate(timeline.positions()):
            heights.axvline(timeline.time[sample], color="grey", linewidth=0.6)
            heights.annotate("K" if k == 0 else f"K+{k}", (timeline.time[sample], timeline.height[sample].max()),
                             textcoords="offset points", xytext=(3, 4), fontsize=9)
        tensions.plot(timeline.time, timeline.tension[:, 0], color="tab:red", label="suspension cable")
        tensions.plot(timeline.time, timeline.tension[:, 1], color="tab:blue", label="crawling cable")
        if math.isfinite(required):
            forces.axhline(required, color="black", linestyle="--", linewidth=0.8,
                           label="needed to hold the whole robot")
        heights.set_ylabel("hinge height (m)")
        tensions.set_ylabel("cable tension (N)")
        forces.set_ylabel("push force per arm (N)")
        forces.set_xlabel("time (s)")
        for axis in (heights, tensions, forces):
            axis.grid(alpha=0.3)
            axis.margins(x=0.05, y=0.12)
            if column == 1:
                axis.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        strip.margins(x=0.05)
    handles = [Patch(color=_ACTION_COLOURS[a], label=a) for a in ACTIONS if a != "clean"]
    figure.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, title="phase")
    figure.suptitle("The crawling gait (paper Fig. 2): each platform in turn hangs on its cable, moves a step "
                    "and grips again", fontsize=11)
    return _save(figure, folder, "gait_cycles",
                 "One step down and one up through positions K, K+1, K+2 (both platforms gripping): the phases (a "
                 "cable takes the platform's load, the arms retract, the cable moves the platform, the arms "
                 "extend, the cable hands the load back), the hinge heights of both platforms, the cable tensions "
                 "and the push force of each platform's ball screws.")


def job_figure(plan: Plan, folder: pathlib.Path) -> Figure:
    """The whole job: both platforms' heights over time, the passes shaded, the cleaning stops marked."""
    figure, axis = subplots(figsize=(13, 4.8))
    timeline, offset = plan.timeline, plan.first_grip_time
    roof = plan.silo.cylinder.height
    minutes = (offset + timeline.time) / 60.0
    for k, name in enumerate(PLATFORMS):
        axis.plot(minutes, timeline.height[:, k], color=_PLATFORM_COLOURS[name], label=f"{name} platform")
    cleaning = [i for i, phase in enumerate(timeline.phases) if phase.action == "clean"]
    stop_times = (offset + timeline.start[cleaning]) / 60.0
    tool = timeline.height[np.searchsorted(timeline.phase_index, cleaning), 1] - plan.layout.tool_below_hinge
    axis.plot(stop_times, tool, "k.", label="cleaning stop (tool height)")
    colours = matplotlib.colormaps["Pastel1"]
    for k, segment in enumerate(plan.segments):
        first = offset + timeline.start[segment.first]
        last = offset + timeline.start[segment.stop - 1] + timeline.phases[segment.stop - 1].duration
        axis.axvspan(first / 60.0, last / 60.0, color=colours(k % 9), alpha=0.6, linewidth=0)
        # the names alternate between two lines above the roof so that short segments stay legible
        axis.text((first + last) / 120.0, roof + (1.0 if k % 2 else 2.0), segment.name, ha="center",
                  va="center", fontsize=7)
    axis.axhline(roof, color="black", linewidth=1.5, label="roof")
    axis.axhline(0.0, color="black", linestyle="--", linewidth=1, label="bottom of the cylinder")
    axis.set(xlabel="time from the opening (min)", ylabel="height (m)", ylim=(-1.0, roof + 2.8),
             title=f"The whole job: {plan.cleaning_time / 60.0:.1f} min of crawling and cleaning")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8, loc="lower right")
    return _save(figure, folder, "job", "Hinge heights of both platforms over the whole job, from the first grip "
                 "after the opening to the end of the last pass; each dot is a stop where the tool turns.")


def coverage_figure(plan: Plan, folder: pathlib.Path) -> Figure:
    """The unrolled inner wall, azimuth x height, coloured by what cleans each part or why it is missed."""
    cover = plan.coverage
    grid = cover.grid
    figure, axis = subplots(figsize=(10, 9))
    colours = ListedColormap(_CLASS_COLOURS)
    edges = np.arange(len(CLASSES) + 1) - 0.5
    top = grid.height[-1] + (grid.height[-1] - grid.height[-2]) / 2
    bottom = grid.height[0] - (grid.height[1] - grid.height[0]) / 2
    axis.imshow(cover.classes, origin="lower", aspect="auto", cmap=colours, norm=BoundaryNorm(edges, colours.N),
                extent=(0.0, 360.0, bottom, top), interpolation="nearest")
    if plan.silo.hopper is not None:
        axis.axhline(0.0, color="black", linewidth=0.8)
        axis.text(2, 0.1, "top of the hopper cone", fontsize=8, va="bottom")
    total = cover.total_area
    handles = [Patch(color=colour, label=f"{name}: {cover.area(name):.1f} m^2 ({cover.area(name) / total:.1%})")
               for name, colour in zip(CLASSES, _CLASS_COLOURS)]
    axis.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.07), ncol=2, fontsize=8)
    axis.set(xlabel="azimuth around the wall (deg)", ylabel="height (m); below 0 on the hopper cone",
             xticks=np.arange(0, 361, 60),
             title=f"Unrolled inner wall: {len(cover.stops)} pass(es), {cover.fraction:.1%} of "
                   f"{total:.0f} m^2 cleaned (the first pass {cover.first_pass_fraction:.1%})")
    return _save(figure, folder, "coverage",
                 "The inner wall unrolled (azimuth x height; the hopper cone below 0, each cell weighted by its "
                 "area in the shares): the band the jet cleans at each stop of the first pass, what the fill "
                 "passes add, and the missed regions by cause.")


#: Every figure of the report, by the name the report refers to it with, in report order.
FIGURES: dict[str, Callable[[Plan, pathlib.Path], Figure]] = {
    "deployment": deployment_figure,
    "opening": opening_figure,
    "holding": holding_figure,
    "cycles": cycles_figure,
    "job": job_figure,
    "coverage": coverage_figure,
}
