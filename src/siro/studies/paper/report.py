"""The ``siro paper`` report: the study's figures, tables and claims in Markdown and HTML.

:func:`write_report` writes, into one folder, ``report.html`` (self-contained),
``report.md``, ``figures/*.png``, ``data/*.nc`` (the data behind each figure) and the
animation of the theta0 = 2.5 deg case. The folder is built beside the target and
swapped in at the end, so a failed run leaves the previous report intact.
"""

from __future__ import annotations

import math
import os
import pathlib
from collections.abc import Callable

import numpy as np

from siro._files import atomic_folder, claim_folder
from siro.description import mass_properties
from siro.model.errata import ERRATA
from siro.presentation.animation import animate
from siro.presentation.document import (
    Document,
    Figure,
    Paragraph,
    Section,
    Table,
    to_html,
    to_markdown,
)
from siro.studies.paper import figures as paper_figures
from siro.studies.paper import silo_figures
from siro.studies.paper.claim_numbers import claim_numbers
from siro.studies.paper.claims import (
    CLEAR_EXPONENT,
    PAPER_VARIANT,
    ClaimCheck,
    Part,
    chaos_onset,
    check_claims,
    clearly_positive,
    variant_name,
)
from siro.studies.paper.study import (
    ARM_MODES,
    DEG,
    FIGURE_THETA0,
    MAP_AXES,
    VARIANTS,
    Case,
    PaperStudy,
    design_unit,
    is_safe,
    safe_range,
    silo_words,
)
from siro.studies.paper.summary import (
    SummaryNumbers,
    summary_numbers,
    summary_sentences,
)


def _deg(value: float, digits: int = 1) -> str:
    return "n/a" if not math.isfinite(value) else f"{value / DEG:.{digits}f}"


def _in_the_silo(study: PaperStudy, case: Case) -> str:
    """When the figure case, run again in the silo, first touches the wall, and where."""
    if case not in study.silo_runs:
        return "not run: the paper modelled no wall"
    hit = next((e for e in study.silo_runs[case].events if e.kind == "wall_hit"), None)
    if hit is None:
        return "no contact"
    return f"{hit.time:.2f} s, {hit.point} on the {hit.stop.replace('_', ' ')} at {hit.normal_speed:.2f} m/s"


def _run_table(study: PaperStudy) -> Table:
    rows = []
    for case, metrics in study.run_metrics.items():
        def opening(value: float) -> str:
            return "fixed" if case.arms == "fixed" else "never" if math.isnan(value) else f"{value:.3f}"

        rows.append((
            case.label, opening(metrics.opening_time_arm1), opening(metrics.opening_time_arm2),
            _deg(metrics.peak_psi_after_opening), _deg(metrics.peak_theta_after_opening),
            _deg(metrics.psi_dot_before_impact, 2), _deg(metrics.psi_dot_after_impact, 2),
            f"{metrics.energy_lost:.1f}", _in_the_silo(study, case),
        ))
    return Table(("case", "arm 1 opens (s)", "arm 2 opens (s)", "max |psi| after (deg)", "max |theta| after (deg)",
                  "psi_dot before 1st shoulder hit (deg/s)", "after (deg/s)", "energy lost (J)",
                  "in the silo: first wall contact"), tuple(rows),
                 "Every time-history case in free space: opening times, swing after the opening, psi_dot across "
                 f"the first shoulder impact; the last column runs the same case in {silo_words(study.silo)}.")


def _cell(part: Part) -> str:
    """A number with whether it meets its criterion, or why there is none."""
    return part.value if part.holds is None else f"{part.value} ({'yes' if part.holds else 'no'})"


def _claims_table(claims: list[ClaimCheck]) -> Table:
    rows = []
    for claim in claims:
        # one part: the verdict says whether it holds; several: each number says it
        computed = claim.parts[0].value if len(claim.parts) == 1 else "; ".join(map(_cell, claim.parts))
        rows.append((claim.claim, "; ".join(part.criterion for part in claim.parts), claim.run, computed,
                     claim.verdict, claim.reason))
    return Table(("paper (§4)", "criterion", "siro's run", "siro", "verdict", "physical reason"), tuple(rows),
                 f"The claims on Figs 4, 5 and 7 are judged on {variant_name(*PAPER_VARIANT)}, the closest to the "
                 "paper's ADAMS model (a revolute joint per arm, a contact force at the shoulders); the next table "
                 "gives them on every variant. A claim is partly reproduced when some of its parts hold.")


def _variants_table(claims: list[ClaimCheck]) -> Table:
    names = [variant_name(*variant) for variant in VARIANTS]
    rows = tuple((claim.claim, part.criterion, *(_cell(claim.variants[name][index]) for name in names))
                 for claim in claims if claim.variants for index, part in enumerate(claim.parts))
    return Table(("paper (§4)", "criterion", *names), rows, "The figure claims on each arm mode and stop model.")


def _errata_section(study: PaperStudy, figure: Figure) -> Section:
    robot = study.robot
    theta_rows = []
    for theta0 in FIGURE_THETA0:
        for model in ("rigid-body", "paper"):
            case = Case(theta0, "symmetric", "rigid", model)
            metrics, run = study.run_metrics[case], study.runs[case]
            hit = next((e for e in run.events if e.kind == "stop_hit" and e.stop == "shoulder"), None)
            theta_rows.append((
                f"{theta0 / DEG:g}", model, f"{metrics.opening_time:.3f}",
                "n/a" if hit is None else _deg(hit.state_before["alpha1_dot"]),
                _deg(metrics.psi_dot_before_impact, 2), _deg(metrics.psi_dot_after_impact, 2),
                _deg(metrics.peak_psi_after_opening, 2), _deg(metrics.peak_theta_after_opening, 2),
            ))
    stop = robot.arms.stop_angle
    correct_inertia = mass_properties.inertia_about_centre_of_mass(robot, stop, stop)
    paper_inertia = mass_properties.paper_inertia_eq5(robot, stop)
    body_mass = mass_properties.body_mass(robot)
    r = mass_properties.hook_to_centre_of_mass(robot, stop)
    a, g = robot.platform.hinge_depth, robot.gravity
    # the body's own pendulum frequency with the cable held still, as eq (11) prints it and as it should be
    printed = math.sqrt(body_mass * g * a / (paper_inertia + body_mass * a)) / (2 * math.pi)
    correct = math.sqrt(body_mass * g * r / (correct_inertia + body_mass * r**2)) / (2 * math.pi)
    paper_open = study.run_metrics[Case(FIGURE_THETA0[0], "symmetric", "rigid", "paper")].opening_time
    true_open = study.run_metrics[Case(FIGURE_THETA0[0], "symmetric", "rigid")].opening_time
    effects = {
        "(5)": f"I_CM at the stop angle: {paper_inertia:.2f} kg m^2 printed, {correct_inertia:.2f} kg m^2 correct "
               f"({(correct_inertia - paper_inertia) / correct_inertia:.0%} short)",
        "(6)": f"opening time {paper_open:.2f} s with eq (6), {true_open:.2f} s with the rigid bodies "
               f"(theta0 = {FIGURE_THETA0[0] / DEG:g} deg, symmetric arms)",
        "(11)": f"body pendulum frequency (cable held) {printed:.3f} Hz as printed, {correct:.3f} Hz correct",
    }
    errata_rows = tuple((e.equation, e.verdict, e.printed, e.corrected, e.consequence,
                         effects.get(e.equation, "")) for e in ERRATA)
    return Section("Errata: the paper's eq (6) against the rigid-body model", (
        Paragraph("The paper's printed equations (1)-(11) contain errors (docs/model.md lists each with its "
                  "derivation). siro keeps eq (6) as printed as a selectable model (--model paper, symmetric or "
                  "fixed arms) so that their effect can be measured on the same robot:"),
        Table(("theta0 (deg)", "model", "opening time (s)", "arm rate at the shoulder (deg/s)",
               "psi_dot before (deg/s)", "psi_dot after (deg/s)", "max |psi| after (deg)", "max |theta| after (deg)"),
              tuple(theta_rows), "Symmetric arms, rigid plastic stops."),
        figure,
        Table(("eq.", "verdict", "printed", "corrected", "consequence", "effect on this robot"), errata_rows,
              "Every discrepancy between the printed equations and the derivation."),
    ))


def _first_chaotic(study: PaperStudy) -> str:
    data = study.lyapunov
    theta0, exponent, spread = data.theta0.values, data.exponent.values, data.spread.values
    positive = clearly_positive(exponent, spread)
    clear = f"clearly above zero (above {CLEAR_EXPONENT:g} 1/s and twice its spread)"
    if not positive.any():
        return f"No theta0 in the range gives an exponent {clear}: no chaos is detected."
    onset = chaos_onset(theta0, exponent, spread)
    where = (f"the split that misplaces the fewest points puts the onset at theta0 = {onset / DEG:.2f} deg"
             if math.isfinite(onset) else "too few for any theta0 to split chaotic from regular motion")
    return f"{int(positive.sum())} of {theta0.size} exponents are {clear}; {where}."


def _why_unsafe(point, limit: float) -> str:
    """Why a run of a map is not safe: its tilt, its wall contacts, or its failure."""
    if point.error.item():
        return "the run failed"
    reasons = []
    if not float(point.peak_psi_after_opening) < limit:
        reasons.append(f"tilt {_deg(float(point.peak_psi_after_opening))} deg")
    if int(point.wall_contacts) > 0:
        reasons.append(f"wall hit at {float(point.peak_wall_impact_speed):.2f} m/s")
    return " and ".join(reasons)


def _map_table(study: PaperStudy) -> Table:
    rows = []
    limit = study.settings.tilt_limit
    for key, data in study.maps.items():
        label, _ = MAP_AXES[key]
        unit = design_unit(key)
        values = data[key].values
        section, _, name = key.rpartition(".")
        own = study.robot.to_dict()[section][name]
        for value in np.union1d(values[:: max(1, values.size // 6)], [own]):
            cut = data.sel({key: value})
            largest_safe, first_unsafe = safe_range(cut.theta0.values, is_safe(cut, limit).values)
            why = "" if math.isinf(first_unsafe) else _why_unsafe(cut.sel(theta0=first_unsafe), limit)
            rows.append((f"{label} = {value:.3g}" + (f" {unit}" if unit else "") + (" (this robot)" if value == own
                                                                                   else ""),
                         _deg(largest_safe, 2), "none in range" if math.isinf(first_unsafe) else _deg(first_unsafe, 2),
                         why))
    return Table(("design", "largest safe theta0 (deg)", "first unsafe theta0 (deg)", "there"), tuple(rows),
                 f"Initial cable angles for which the tilt after opening stays below {limit / DEG:g} deg and the "
                 "robot does not touch the wall (independent arms, in the silo).")


def _wall_law(study: PaperStudy) -> str:
    """The law by which the robot's points meet the wall, in words with its numbers."""
    wall, friction = study.silo.wall, study.silo.cylinder.wall_friction
    if study.robot.contact.model == "rigid":
        return (f"rigid impacts with restitution {wall.restitution:g} (wall.restitution) and Coulomb friction "
                f"{friction:g} (cylinder.wall_friction); a point that comes to rest is held on the wall, sticking "
                "or sliding")
    return (f"the Hunt-Crossley force k d^n + c d^n d' with k = {wall.stiffness:.3g} N/m^{wall.exponent:g}, "
            f"n = {wall.exponent:g} and c = {wall.damping:.3g} N s/m^{wall.exponent + 1:g}, and regularised "
            f"Coulomb friction {friction:g}")


def _silo_text(study: PaperStudy) -> str:
    silo = study.silo
    right, left = silo.wall_distances()
    return (f"The robot swings in {silo_words(silo)} (cylinder.diameter = {silo.cylinder.diameter:g} m, "
            f"lifting_arm.pivot_offset = {silo.lifting_arm.pivot_offset:g} m): the wall lines of the swing plane "
            f"are {right:g} m to the right of the pivot and {left:g} m to its left (siro paper --silo SILO.toml "
            "for another; the report folder keeps this one as silo.toml). Five points can touch them "
            f"(the hook, both hinges and both arm tips), by the robot's contact model ({study.robot.contact.model}): "
            f"{_wall_law(study)}. The summary, the wall, the sweeps and the maps are computed in this silo. The "
            "paper's own figures, its claims, its eq (6), the chaos and the damping sections are computed in free "
            "space, as the paper: its ADAMS model had no wall, and its claims are judged like against like.")


def _wall_text(study: PaperStudy, numbers: SummaryNumbers) -> tuple[Paragraph, ...]:
    """The wall section's numbers, a paragraph per arm mode: its margin at rest, first contact and hardest impact."""
    sweep = study.theta_sweep
    parts = []
    for arms in ARM_MODES:
        verdict, cut = numbers.arms[arms], sweep.sel(arms=arms)
        margin = float(cut.min_wall_clearance.isel(theta0=int(np.argmin(cut.theta0.values))))
        text = (f"{arms.capitalize()} arms keep {margin * 100:.1f} cm from the wall at theta0 = "
                f"{_deg(numbers.theta0_low, 2)} deg")
        if math.isfinite(verdict.wall_from):
            first = cut.sel(theta0=verdict.wall_from)
            opening = float(first.opening_time)
            force = float(cut.peak_wall_force.max())
            text += (f" and first touch it at theta0 = {_deg(verdict.wall_from, 2)} deg, "
                     f"{float(first.first_wall_contact):.2f} s into the run"
                     + (f" (the arms open at {opening:.2f} s)" if arms != "fixed" else "")
                     + f"; the hardest impact is {verdict.fastest_impact:.2f} m/s (theta0 = "
                     f"{_deg(verdict.fastest_impact_at, 2)} deg)"
                     # a rigid bounce has an impulse, no force: only a point held on the wall has one
                     + (f", and the wall holds a resting point with up to {force:.0f} N" if force > 0 else ""))
            widest = cut.isel(theta0=int(np.argmax(cut.theta0.values)))
            after = float(widest.first_wall_contact - widest.opening_time)
            if arms != "fixed" and math.isfinite(after):
                text += (f"; at theta0 = {_deg(float(widest.theta0), 2)} deg the first contact comes {after:.2f} s "
                         "after the arms are open")
        else:
            text += " and do not touch it over the sweep"
        if math.isfinite(verdict.starts_in_wall_from):
            text += f"; from theta0 = {_deg(verdict.starts_in_wall_from, 2)} deg they start in the wall"
        parts.append(Paragraph(text + "."))
    return (Paragraph("The smallest clearance between the robot and the wall over each run of the theta0 sweep, the "
                      "largest speed into the wall at an impact and the time of the first contact, for each arm "
                      "mode:"), *parts)


def _modes_text(study: PaperStudy) -> str:
    """What r(alpha) does over the opening, and how far each mode's frequency moves with it."""
    robot = study.robot
    crossing = mass_properties.sign_change_angle(robot)
    if crossing is not None:
        return (f"r(alpha) changes sign at alpha = {crossing / DEG:.1f} deg: on one side of it the body is an "
                "inverted pendulum and psi = 0 is unstable (an imaginary frequency), so the opening passes through "
                "an unstable phase.")
    r_release, r_stop = (mass_properties.hook_to_centre_of_mass(robot, alpha)
                         for alpha in (robot.arms.release_angle, robot.arms.stop_angle))
    # modes_alpha runs from the release angle to the stop angle, modes ordered by frequency
    frequency = study.modes_alpha.frequency
    moves = [f"the {name} mode's from {float(f[0]):.3f} Hz at release to {float(f[-1]):.3f} Hz at the stop "
             f"({float(f[-1] / f[0] - 1):+.1%}, within {float(f.min()):.3f}-{float(f.max()):.3f} Hz on the way)"
             for name, f in zip(("lower", "upper"), (frequency.sel(mode=mode) for mode in frequency.mode.values))]
    return (f"r(alpha) keeps its sign over the whole opening (from {r_release:.3f} m to {r_stop:.3f} m): the body "
            "is a hanging pendulum throughout, so no unstable phase occurs during the opening. As the arms move the "
            f"centre of mass, the frequencies change: {' and '.join(moves)}.")


def build_document(study: PaperStudy, folder: pathlib.Path, *, animation: Figure | None,
                   elapsed: float) -> Document:
    """The report's content; figures are written into ``folder`` on the way."""
    settings = study.settings
    robot = study.robot
    claims = check_claims(claim_numbers(study))
    numbers = summary_numbers(study)
    figures = {name: draw(study, folder)
               for name, draw in {**silo_figures.FIGURES, **paper_figures.FIGURES}.items()}
    damping = study.damped_robot.damping
    free_space = "In free space, as the paper (its ADAMS model had no wall): "
    sections = [
        Section("The answer first: which initial swings are safe, and what to change",
                tuple(Paragraph(sentence) for sentence in summary_sentences(numbers))),
        Section("The robot against the silo wall", tuple(
            [Paragraph(_silo_text(study)), figures["wall_figure"], *_wall_text(study, numbers)]
            + ([animation] if animation is not None else []))),
        Section("Sensitivity to the initial swing, in the silo", (
            Paragraph("The swing metrics against the initial cable angle for each arm mode and against the initial "
                      "tilt; a cross marks a run in which the robot touches the wall, and the grey line is the "
                      "independent arms' tilt in free space, the paper's setting."),
            figures["theta_sensitivity"])),
        Section("What would avoid the dangerous swing", (
            Paragraph(f"Maps of the largest tilt after the opening over the initial cable angle and one design "
                      f"parameter at a time, in the silo; a run is safe when the tilt stays below "
                      f"{settings.tilt_limit / DEG:g} deg (siro paper --tilt-limit) and the robot does not touch "
                      "the wall. Each map's grid holds the robot's own value."),
            figures["maps_figure"], _map_table(study))),
        Section("Figures 4-7 of the paper, recomputed", (
            Paragraph(free_space + "the paper's ADAMS runs (Figs 4-7) on siro's rigid-body model, for "
                      "independent arms (each arm free) and symmetric arms (the arms coupled, alpha1 = alpha2, the "
                      "paper's assumption), with rigid plastic stops and with compliant Hunt-Crossley stops. The "
                      "table's last column says when each case, run in the silo, first touches the wall."),
            figures["swing_histories"], figures["fixed_arm_histories"], figures["psi_rate_histories"],
            _run_table(study))),
        Section("The paper's claims, side by side", (
            Paragraph(free_space + "each quantitative statement of the paper's §4 against what siro computes on "
                      "this robot. Every number is computed by this run; the criterion says what counts as "
                      "agreement."),
            _claims_table(claims), _variants_table(claims))),
        _errata_section(study, figures["paper_model_comparison"]),
        Section("Chaos: Lyapunov exponents and Poincare sections", (
            Paragraph(free_space + str(study.lyapunov.attrs.get("method", "")) + " " + _first_chaotic(study)),
            figures["lyapunov_figure"], figures["poincare_figure"])),
        Section("Modes along the opening", (Paragraph(_modes_text(study)), figures["modes_figure"])),
        Section("Damping", (
            Paragraph(free_space + "the paper's swinging attenuates after several periods, so its ADAMS model had "
                      "losses; siro's default robot has none. The damping preset is an estimate, not a measurement: "
                      f"viscous damping at the pivot ({damping.pivot:.3g} N m s/rad), the hook "
                      f"({damping.hook:.3g} N m s/rad) and the arm hinges ({damping.arms:.3g} N m s/rad) chosen to "
                      f"give each linear mode of the open robot a damping ratio of {settings.damping_ratio:g}."),
            figures["damping_figure"])),
    ]
    subtitle = (f"Robot: {robot.platform.mass + 2 * robot.arms.mass:g} kg body on a {robot.cable.length:g} m cable, "
                f"{robot.contact.model} stops by default, in {silo_words(study.silo)}; "
                f"{settings.theta0_values.size} values of theta0, {settings.workers} worker(s), computed in "
                f"{elapsed:.0f} s by siro.")
    return Document("SIRO unfolding: the paper's dynamic study, reproduced and extended to the silo", subtitle,
                    tuple(sections))


def write_report(study: PaperStudy, out: str | os.PathLike, *, elapsed: float = 0.0,
                 animation_fps: int = 15, progress: Callable[[str], None] | None = None,
                 force: bool = False) -> pathlib.Path:
    """Write the whole report folder; returns the path of ``report.html``.

    ``out`` is created, or replaced when siro wrote it (it holds
    :data:`siro._files.MARKER`) or it is empty; any other folder only with ``force``
    (:func:`siro._files.claim_folder`, which raises :class:`siro._files.OutputError`).
    """
    out = pathlib.Path(out)
    claim_folder(out, force=force)
    with atomic_folder(out, command="siro paper") as staging:
        if progress is not None:
            progress("animation")
        case = Case(FIGURE_THETA0[1], "independent", "rigid")
        # the run carries its silo, and the animation draws it there
        animate(study.silo_runs[case], staging / "animation.gif", fps=animation_fps)
        movie = Figure(path="animation.gif", caption=f"The {case.label} case in {silo_words(study.silo)}, with "
                       "theta and psi beside it.")
        if progress is not None:
            progress("figures")
        document = build_document(study, staging, animation=movie, elapsed=elapsed)
        (staging / "report.md").write_text(to_markdown(document))
        (staging / "report.html").write_text(to_html(document, staging))
        (staging / "robot.toml").write_text(study.robot.to_toml())
        (staging / "silo.toml").write_text(study.silo.to_toml())
    return out / "report.html"
