"""The ``siro control`` report: the goal's verdict, the comparison, the actuators, the robustness.

:func:`write_report` writes, into one folder built beside the target and swapped in
whole, ``report.html`` (self-contained), ``report.md``, ``figures/*.png``,
``data/*.nc`` (the metrics table, the robustness table and each figure's data),
``animation.gif`` (the best strategy's run),
``controllers/NAME.toml`` (each designed law of the focus scenario, for
``siro simulate --controller``) and ``robot.toml``.
"""

from __future__ import annotations

import math
import os
import pathlib
from collections.abc import Callable

from siro._files import atomic_folder, claim_folder
from siro.control.strategies import STRATEGIES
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
from siro.simulation.sampled_law import law_to_toml
from siro.studies.control import figures
from siro.studies.control.cases import DEG
from siro.studies.control.metrics import exceeded, limit_of
from siro.studies.control.study import ControlStudy, insensitivity

#: What the engine cannot evaluate yet, and why: said in every report.
NOT_EVALUATED = (
    ("winch pumping", "not evaluated: the engine lacks the actuator (the cable's length as an input)"),
    ("robust tuning (CMA-ES)", "not run here: every strategy runs at its documented defaults "
                               "(siro.control.robust_tuning tunes one from Python)"),
    ("3-D MuJoCo check of the best two", "not done: the MuJoCo robot has no actuated hinges or trolley yet"),
)


def _deg(value: float, digits: int = 2) -> str:
    return "n/a" if math.isnan(value) else f"{value / DEG:.{digits}f}"


def _seconds(value: float) -> str:
    if math.isnan(value):
        return "n/a"
    return "not settled" if math.isinf(value) else f"{value:.2f}"


def _number(value: float, digits: int = 3) -> str:
    return "n/a" if math.isnan(value) else f"{value:.{digits}g}"


def _millimetres(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{round(value * 1000):d}"  # an int: no "-0"


def _goal_table(study: ControlStudy) -> Table:
    goal = study.settings.goal
    rows = []
    for name in study.settings.strategies:
        checks = study.verdict(name)
        psi, settle, limits, robust = checks
        if (name, study.settings.focus) in study.design_errors:
            rows.append((name, "no", f"not designed: {study.design_errors[name, study.settings.focus]}", "", "", ""))
            continue
        cells = [name, f"{'yes' if all(c.passed for c in checks) else 'no'}",
                 f"{_deg(psi.value)} ({'yes' if psi.passed else 'no'})",
                 f"{_seconds(settle.value)} ({'yes' if settle.passed else 'no'})",
                 limits.note or "none",
                 f"{_deg(robust.value)} ({'yes' if robust.passed else 'no'})"]
        rows.append(tuple(cells))
    return Table(("strategy", "meets the goal", f"peak |psi| (deg, goal <= {goal.peak_psi / DEG:g})",
                  f"settled below 1 deg at (s, goal <= {goal.settle_time:g})", "actuator limits passed",
                  f"worst peak |psi| over the robustness cases (deg, goal <= {goal.robust_peak_psi / DEG:g})"),
                 tuple(rows), f"The goal of issue 13 at theta0 = {study.settings.focus / DEG:g} deg, judged from the "
                              "numbers below (n/a in the robustness column: a case's run failed, which fails it).")


def _comparison_table(study: ControlStudy) -> Table:
    rows = []
    for name in study.settings.strategies:
        v = study.row(name)
        rows.append((name, STRATEGIES[name].summary, _deg(v["peak_theta_during_opening"]),
                     _deg(v["peak_theta_after_opening"]), _deg(v["peak_psi_during_opening"]),
                     _deg(v["peak_psi_after_opening"]), _seconds(v["opening_time"]), _seconds(v["settle_time"]),
                     _deg(v["impact_speed"], 1), _millimetres(v["min_wall_clearance"]), f"{v['wall_contacts']:.0f}"
                     if not math.isnan(v["wall_contacts"]) else "n/a", _number(v["energy_used"])))
    return Table(("strategy", "what it does", "peak |theta| opening (deg)", "peak |theta| after (deg)",
                  "peak |psi| opening (deg)", "peak |psi| after (deg)", "open at (s)", "settled at (s)",
                  "arm rate at the shoulder (deg/s)", "min wall clearance (mm)", "wall hits", "energy used (J)"),
                 tuple(rows), f"Nominal runs at theta0 = {study.settings.focus / DEG:g} deg, psi0 = 0, independent "
                              f"arms, in the silo, {study.settings.duration:g} s.")


def _scenario_table(study: ControlStudy) -> Table:
    thetas = study.metrics.theta0.values
    rows = []
    for name in study.settings.strategies:
        cells = [name]
        for theta0 in thetas:
            if (name, float(theta0)) in study.design_errors:
                cells.append("not designed")
                continue
            v = study.row(name, float(theta0))
            cells.append(f"{_deg(v['peak_psi'])} / {_seconds(v['settle_time'])} / {_worst_case(study, name, theta0)}")
        rows.append(tuple(cells))
    return Table(("strategy", *(f"theta0 = {t / DEG:g} deg: peak |psi| (deg) / settled at (s) / worst case"
                                for t in thetas)),
                 tuple(rows), "Every scenario: the nominal run, and the robustness case with the largest peak |psi| "
                              "(n/a: a case's run failed).")


def _worst_case(study: ControlStudy, name: str, theta0: float) -> str:
    """The robustness case of largest peak |psi| for a strategy and a scenario, with that peak."""
    if not study.cases:
        return "none run"
    peaks = study.robustness["peak_psi"].sel(strategy=name, theta0=theta0)
    if name == "passive":
        peaks = peaks.sel(case=[case.name for case in study.cases if not case.law])
    if bool(peaks.isnull().any()):
        return "n/a"
    worst = peaks.idxmax("case")
    return f"{_deg(float(peaks.max()))} deg ({worst.item()})"


def _actuator_table(study: ControlStudy) -> Table:
    def against(v: dict[str, float], hinges: str, metric: str, scale: float = 1.0) -> str:
        limit = limit_of(metric, study.robot, hinges=hinges)
        shown = _number(v[metric] * scale)
        return shown if math.isnan(limit) else f"{shown} of {_number(limit * scale)}"

    rows = []
    for name in study.settings.strategies:
        v, hinges = study.row(name), study.hinges(name)

        passed = exceeded(v, study.robot, hinges=hinges)
        rows.append((name, hinges, against(v, hinges, "peak_hinge_torque"), f"{v['hinge_saturation']:.0%}",
                     against(v, hinges, "peak_hinge_speed", 1 / DEG),
                     _number(v["peak_hinge_power"]), against(v, hinges, "peak_trolley_acceleration"),
                     against(v, hinges, "peak_trolley_speed"), against(v, hinges, "peak_trolley_stroke"),
                     _number(v["peak_trolley_force"]), _number(v["peak_trolley_power"]),
                     ", ".join(passed) if passed else "none"))
    return Table(("strategy", "hinge actuators", "peak hinge torque (N m)", "ticks at the torque limit",
                  "peak arm rate (deg/s)",
                  "peak hinge power (W)", "peak trolley acceleration (m/s^2)", "peak trolley speed (m/s)",
                  "peak trolley excursion (m)", "peak trolley force (N)", "peak trolley power (W)", "limits passed"),
                 tuple(rows), "Each peak against its limit in the robot's [actuators] ('X of L'); a limit only "
                              "applies to an actuator the strategy has. No power limit is given, so powers stand "
                              "alone.")


def _robustness_table(study: ControlStudy) -> Table:
    focus = study.settings.focus
    names = [n for n in study.settings.strategies if (n, focus) not in study.design_errors]
    rows = []
    for case in study.cases:
        cells = [case.name]
        for name in names:
            if name == "passive" and case.law:
                cells.append("")
                continue
            cells.append(_deg(float(study.robustness["peak_psi"].sel(strategy=name, theta0=focus, case=case.name))))
        rows.append(tuple(cells))
    return Table(("case", *names), tuple(rows),
                 f"Peak |psi| (deg) at theta0 = {focus / DEG:g} deg with one parameter changed while every "
                 "controller keeps its nominal design (n/a: the run failed; blank: the passive robot has no law "
                 "to perturb).")


def _answer(study: ControlStudy) -> Paragraph:
    best = study.best()
    checks = study.verdict(best)
    met = [name for name in study.settings.strategies if all(c.passed for c in study.verdict(name))]
    v = study.row(best)
    passive = study.row("passive")
    timing = study.timings
    text = (f"At theta0 = {study.settings.focus / DEG:g} deg the passive robot tilts up to "
            f"{_deg(passive['peak_psi'], 1)} deg. "
            + (f"Meeting the goal of issue 13: {', '.join(met)}. " if met else
               "No strategy meets the whole goal of issue 13. ")
            + f"The best, {best}, keeps peak |psi| at {_deg(v['peak_psi'])} deg, settles below 1 deg at "
              f"{_seconds(v['settle_time'])} s and stays {_millimetres(v['min_wall_clearance'])} mm from the wall "
              f"(worst robustness case: {_worst_case(study, best, study.settings.focus)}); "
            + ("; ".join(f"{c.name}: {'met' if c.passed else 'not met'}" for c in checks)) + ". "
            + f"{timing['runs']:.0f} runs took {timing['simulation']:.1f} s on {study.settings.workers} worker "
              f"process(es), the designs {timing['design']:.1f} s.")
    return Paragraph(text)


def _why(study: ControlStudy) -> Paragraph:
    """What the numbers say about each family of strategies, from the numbers."""
    v = {name: study.row(name) for name in study.settings.strategies}
    passive = v["passive"]["peak_psi"]
    hinge = [n for n in v if study.hinges(n) != "none"]
    trolley_only = [n for n in v if study.hinges(n) == "none" and n != "passive"]
    parts = []
    def span(names: list[str], metric: str, digits: int) -> str:
        values = [v[n][metric] for n in names if math.isfinite(v[n][metric])]
        return f"{_deg(min(values), digits)} to {_deg(max(values), digits)}" if values else "n/a"

    if trolley_only:
        parts.append(f"The strategies that let the arms fall and move only the hanging point ({', '.join(trolley_only)}) "
                     f"leave peak |psi| at {span(trolley_only, 'peak_psi', 1)} deg against the passive "
                     f"{_deg(passive, 1)} deg: the arms' impacts on their shoulders make the tilt, and the trolley "
                     "within its limits does not undo it.")
    if hinge:
        parts.append(f"Driving or braking the hinges ({', '.join(hinge)}) removes those impacts: the arms reach "
                     f"the stop at {span(hinge, 'impact_speed', 0)} deg/s instead of "
                     f"{_deg(v['passive']['impact_speed'], 0)} deg/s, and peak |psi| is {span(hinge, 'peak_psi', 1)} "
                     "deg. The hinge torques are internal, so alone they barely reach the cable's swing (it still "
                     "swings after the opening)"
                     + ("; the hanging point's motion does (combined)." if "combined" in v else "."))
    saturated = [n for n in hinge if v[n]["hinge_saturation"] > 0.5]
    if saturated:
        parts.append(f"The hinge servos of {', '.join(saturated)} sit on their torque limit in "
                     f"{min(v[n]['hinge_saturation'] for n in saturated):.0%} to "
                     f"{max(v[n]['hinge_saturation'] for n in saturated):.0%} of the ticks they act: the LQR's gains "
                     "ask for more than the motors give, and the torque switches between its limits from one tick to "
                     "the next (the actuator figure). The numbers hold for this bang-bang drive; a real one would "
                     "need softer gains or a filter.")
    speeding = [n for n in hinge if "peak_hinge_speed" in exceeded(v[n], study.robot, hinges=study.hinges(n))]
    if speeding:
        parts.append(f"The arms of {', '.join(speeding)} outrun the motors' {study.robot.actuators.hinge_speed / DEG:g} "
                     "deg/s (gravity back-drives them): a limit passed.")
    pushing = [n for n in hinge if study.hinges(n) == "brake" and v[n]["energy_used"] > 0.01]
    if pushing:
        parts.append(f"The brakes of {', '.join(pushing)} do {_number(max(v[n]['energy_used'] for n in pushing))} J of "
                     "positive work, which no brake can: the engine holds a brake's torque for a whole tick and "
                     "checks that it resists only at the tick, so an arm that reverses within the tick is pushed.")
    penetrating = [n for n in v if v[n]["min_wall_clearance"] < -1e-3]
    if penetrating:
        parts.append(f"Caution: the wall clearance is negative for {', '.join(penetrating)} (down to "
                     f"{_millimetres(min(v[n]['min_wall_clearance'] for n in penetrating))} mm): once a point "
                     "has hit the wall while the trolley moves the hanging point, the engine lets the robot into it. "
                     "Their runs after the first wall hit are not physical; the strategies fail the goal before it.")
    return Paragraph(" ".join(parts))


def _method() -> Paragraph:
    return Paragraph(
        "Each controller is designed once on the nominal robot (siro.control.design) and run on the hybrid engine "
        "with the silo's wall, sampled at its period with a zero-order hold and clipped to the actuators' limits. "
        "Peaks are over the 100 Hz samples (the hinge torques and the trolley's inputs over the ticks); 'during "
        "the opening' is before both arms reach their shoulders, 'after' from then on. The settling time is the "
        "later of the opening and the first sample from which |theta| and |psi| stay below 1 deg to the end of the "
        "run. "
        "The energy used is the actuators' positive work: the hinges' tau times the change of alpha over each "
        "sampling interval (exact under the hold), the trolley's force times the hanging point's speed (trapezoid "
        "rule); the trolley's force is the actuated model's reaction on x_p (siro.model.actuation.accelerations), "
        "not total mass times acceleration. The arm rate at the shoulder is the largest of either arm just before a "
        "shoulder hit.")


#: The animation of the best run: frames per second and how many (the opening and the settling).
_ANIMATION_FPS = 10
_ANIMATION_FRAMES = 100


def _animation(study: ControlStudy, folder: pathlib.Path, name: str) -> Figure:
    """The best strategy's run as a GIF beside its theta and psi, the hanging point drawn where the trolley put it."""
    run = study.runs[name]
    animate(run, folder / "animation.gif", fps=_ANIMATION_FPS, max_frames=_ANIMATION_FRAMES)
    shown = min(run.time[-1], (_ANIMATION_FRAMES - 1) / _ANIMATION_FPS)
    return Figure(path="animation.gif", caption=f"The best strategy, {name}, at theta0 = "
                  f"{study.settings.focus / DEG:g} deg in the silo, the first {shown:.0f} s in real time (red "
                  "triangle: the hanging point, moved by the trolley; O0 its centre).")


def build_document(study: ControlStudy, folder: pathlib.Path, progress: Callable[[str], None] | None = None
                   ) -> Document:
    """The report's content; the figures are written into ``folder`` on the way."""
    def stage(name: str) -> None:
        if progress is not None:
            progress(name)

    stage("figures and the animation")
    best = study.best()
    # the time plots need a controlled run beside the passive one (not so for --strategy passive)
    controlled = "passive" in study.runs and any(name != "passive" for name in study.runs)
    swing = (figures.swing_figure(study, folder),) if controlled else ()
    actuators = (figures.actuator_figure(study, folder),) if controlled else ()
    movie = (_animation(study, folder, best),) if best in study.runs else ()
    errors = tuple(f"{label}: {error}" for label, error in sorted(study.errors.items()))
    design_errors = tuple(f"{name}: {error}" for (name, _), error in sorted(study.design_errors.items()))
    sections = (
        Section("The answer", (_answer(study), _goal_table(study), _why(study))),
        Section("The strategies compared", (_comparison_table(study), _scenario_table(study),
                                            figures.comparison_figure(study, folder), *swing, *movie)),
        Section("The actuators against their limits", (_actuator_table(study), *actuators)),
        Section("Robustness", (_robustness_table(study),
                               Paragraph("Failed runs: " + ("; ".join(errors) if errors else "none") + "."),
                               Paragraph("Not designed: " + ("; ".join(design_errors) if design_errors else "none")
                                         + "."))),
        Section("Input shapers", (figures.insensitivity_figure(study, folder, insensitivity(study.robot)),)),
        Section("Not evaluated", (Table(("strategy or step of issue 13", "status"), NOT_EVALUATED),)),
        Section("How the numbers are made", (_method(), Paragraph(
            "controllers/NAME.toml re-runs a design: siro simulate --theta0 "
            f"{study.settings.focus / DEG:g} --psi0 0 --duration {study.settings.duration:g} "
            "--controller controllers/NAME.toml --out run.nc (the .nc holds what the actuators applied). data/metrics.nc and "
            "data/robustness.nc hold every metric (SI units, radians); robot.toml is the robot they were designed "
            "on."))),
    )
    return Document("Stabilising the swing: the strategies compared",
                    f"theta0 = {study.settings.focus / DEG:g} deg, psi0 = 0, independent arms, a "
                    f"{study.robot.cable.length:g} m cable in the silo; {len(study.settings.strategies)} strategies; "
                    "computed by siro control.", sections)


def write_report(study: ControlStudy, out: str | os.PathLike, *, force: bool = False,
                 progress: Callable[[str], None] | None = None) -> pathlib.Path:
    """Write the whole report folder; returns the path of ``report.html``.

    ``out`` is created, or replaced when siro wrote it or it is empty; any other folder
    only with ``force`` (:func:`siro._files.claim_folder`, which raises
    :class:`siro._files.OutputError`).
    """
    out = pathlib.Path(out)
    claim_folder(out, force=force)
    with atomic_folder(out, command="siro control") as staging:
        document = build_document(study, staging, progress)
        if progress is not None:
            progress("report")
        (staging / "report.md").write_text(to_markdown(document))
        (staging / "report.html").write_text(to_html(document, staging))
        study.metrics.to_netcdf(staging / "data" / "metrics.nc", engine="netcdf4")
        study.robustness.to_netcdf(staging / "data" / "robustness.nc", engine="netcdf4")
        (staging / "controllers").mkdir()
        for (name, theta0), law in study.laws.items():
            if law is not None and theta0 == study.settings.focus:
                comment = (f"{name}: {STRATEGIES[name].summary}\ndesigned by siro control for the robot in "
                           f"robot.toml beside this folder, theta0 = {theta0 / DEG:g} deg")
                (staging / "controllers" / f"{name}.toml").write_text(law_to_toml(law, comment=comment))
        (staging / "robot.toml").write_text(study.robot.to_toml())
    return out / "report.html"

