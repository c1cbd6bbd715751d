"""The figures of the ``siro paper`` report in the paper's setting (free space), each with its data.

Every function draws one figure from a :class:`~siro.studies.paper.study.PaperStudy`,
writes it as PNG and its data as netCDF into the report folder
(:func:`save_figure`), and returns the :class:`~siro.presentation.document.Figure`
that links both. The figures of the robot in its silo are in
:mod:`siro.studies.paper.silo_figures`.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable

import numpy as np
import xarray as xr
from matplotlib.figure import Figure as MplFigure

from siro.description import Robot, mass_properties
from siro.presentation.canvas import subplots
from siro.presentation.document import Figure
from siro.presentation.timeplot import mark_impacts
from siro.studies.paper.study import (
    DEG,
    FIGURE_THETA0,
    VARIANTS,
    Case,
    PaperStudy,
)

DPI = 110


def robot_words(robot: Robot, arms: str = "independent", contact: str | None = None) -> str:
    """The robot a figure shows, in words: its arms, its stops (the file's by default), its cable, free space."""
    return f"{arms} arms, {contact or robot.contact.model} stops, {robot.cable.length:g} m cable, free space"


def save_figure(figure: MplFigure, dataset: xr.Dataset, folder: pathlib.Path, name: str, caption: str) -> Figure:
    (folder / "figures").mkdir(exist_ok=True)
    (folder / "data").mkdir(exist_ok=True)
    figure.savefig(folder / "figures" / f"{name}.png", dpi=DPI)
    dataset.to_netcdf(folder / "data" / f"{name}.nc", engine="netcdf4")
    return Figure(path=f"figures/{name}.png", caption=caption, data=f"data/{name}.nc")


def _runs_dataset(study: PaperStudy, cases: list[Case], names: tuple[str, ...]) -> xr.Dataset:
    """Time histories of several runs on their common time grid, dimension ``case``."""
    time = study.runs[cases[0]].time
    data = {name: (("case", "t"), np.stack([study.runs[c][name] for c in cases]),
                   {"units": "rad/s" if name.endswith("_dot") else "rad"}) for name in names}
    return xr.Dataset(data, coords={"case": [c.label for c in cases], "t": ("t", time, {"units": "s"})})


def swing_histories(study: PaperStudy, folder: pathlib.Path) -> Figure:
    """Figs 4 and 5 recomputed: theta and psi for two initial swings, four variants."""
    figure, axes = subplots(len(FIGURE_THETA0), len(VARIANTS), figsize=(16, 6.5), sharex=True,
                                sharey="row")
    cases = []
    for row, theta0 in enumerate(FIGURE_THETA0):
        for column, (arms, contact) in enumerate(VARIANTS):
            case = Case(theta0, arms, contact)
            cases.append(case)
            run, axis = study.runs[case], axes[row, column]
            axis.plot(run.time, run["theta"] / DEG, label=r"$\theta$")
            axis.plot(run.time, run["psi"] / DEG, label=r"$\psi$")
            mark_impacts(axis, run)
            axis.set_title(f"$\\theta_0$ = {theta0 / DEG:g} deg, {arms} arms, {contact} stops", fontsize=9)
            axis.grid(alpha=0.3)
            if column == 0:
                axis.set_ylabel("angle (deg)")
            if row == len(FIGURE_THETA0) - 1:
                axis.set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=8)
    figure.suptitle(f"Figs 4-5 recomputed: cable angle and body tilt during and after the unfolding, "
                    f"{study.robot.cable.length:g} m cable, free space (vertical lines: impacts, solid on a "
                    "shoulder, dashed on the body)", fontsize=11)
    return save_figure(figure, _runs_dataset(study, cases, ("theta", "psi")), folder, "fig4_5_swing",
                        "Figs 4-5 recomputed: theta and psi for theta0 = 0.4 and 2.5 deg, psi0 = 0, for independent "
                        "and symmetric arms and rigid and compliant stops.")


def fixed_arm_histories(study: PaperStudy, folder: pathlib.Path) -> Figure:
    """Fig 6 recomputed: the arms held open."""
    figure, axes = subplots(1, len(FIGURE_THETA0), figsize=(12, 3.8), sharey=True)
    cases = [Case(theta0, "fixed", "rigid") for theta0 in FIGURE_THETA0]
    for axis, case in zip(axes, cases):
        run = study.runs[case]
        axis.plot(run.time, run["theta"] / DEG, label=r"$\theta$")
        axis.plot(run.time, run["psi"] / DEG, label=r"$\psi$")
        axis.axhspan(-5, 5, color="tab:green", alpha=0.08, label="+-5 deg")
        axis.set_title(f"arms fixed open, $\\theta_0$ = {case.theta0 / DEG:g} deg", fontsize=10)
        axis.set_xlabel("time (s)")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("angle (deg)")
    axes[0].legend(fontsize=8)
    figure.suptitle("Fig 6 recomputed: the same swing with the arms fixed at the stop angle, "
                    f"{study.robot.cable.length:g} m cable, free space", fontsize=11)
    return save_figure(figure, _runs_dataset(study, cases, ("theta", "psi")), folder, "fig6_fixed_arms",
                        "Fig 6 recomputed: theta and psi with both arms held at the stop angle (no opening, no "
                        "impact).")


def psi_rate_histories(study: PaperStudy, folder: pathlib.Path) -> Figure:
    """Fig 7 recomputed: psi_dot for theta0 = 2.5 deg, impacts marked."""
    figure, axes = subplots(2, 2, figsize=(12, 6.5), sharex=True)
    theta0 = FIGURE_THETA0[1]
    cases = [Case(theta0, arms, contact) for arms, contact in VARIANTS]
    for axis, case in zip(axes.flat, cases):
        run = study.runs[case]
        axis.plot(run.time, run["psi_dot"] / DEG, color="tab:green")
        mark_impacts(axis, run)
        axis.set_title(f"{case.arms} arms, {case.contact} stops", fontsize=10)
        axis.set_ylabel(r"$\dot\psi$ (deg/s)")
        axis.grid(alpha=0.3)
    for axis in axes[-1]:
        axis.set_xlabel("time (s)")
    figure.suptitle(r"Fig 7 recomputed: body rate $\dot\psi$ for $\theta_0$ = 2.5 deg, "
                    f"{study.robot.cable.length:g} m cable, free space (lines: impacts)", fontsize=11)
    return save_figure(figure, _runs_dataset(study, cases, ("psi_dot",)), folder, "fig7_psi_rate",
                        "Fig 7 recomputed: psi_dot for theta0 = 2.5 deg; the impacts are marked.")


def paper_model_comparison(study: PaperStudy, folder: pathlib.Path) -> Figure:
    """The paper's eq (6) against the rigid-body model on the same robot."""
    theta0 = FIGURE_THETA0[1]
    cases = [Case(theta0, "symmetric", "rigid"), Case(theta0, "symmetric", "rigid", "paper")]
    figure, axes = subplots(3, 1, figsize=(10, 8), sharex=True)
    for case, style in zip(cases, ("-", "--")):
        run = study.runs[case]
        name = "rigid-body model" if case.model == "rigid-body" else "paper's eq (6)"
        axes[0].plot(run.time, run["alpha1"] / DEG, style, label=name)
        axes[1].plot(run.time, run["psi"] / DEG, style, label=name)
        axes[2].plot(run.time, run["psi_dot"] / DEG, style, label=name)
    for axis, label in zip(axes, (r"$\alpha$ (deg)", r"$\psi$ (deg)", r"$\dot\psi$ (deg/s)")):
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    axes[-1].set_xlabel("time (s)")
    figure.suptitle("Errata: the paper's Lagrangian (6) as printed against the rigid-body model\n"
                    f"{robot_words(study.robot, 'symmetric', 'rigid')}, " r"$\theta_0$ = 2.5 deg", fontsize=11)
    return save_figure(figure, _runs_dataset(study, cases, ("alpha1", "psi", "psi_dot")), folder, "errata_paper_model",
                        "The paper's eq (6) as printed opens the arms far too fast (no arm inertia near alpha = 0).")


def lyapunov_figure(study: PaperStudy, folder: pathlib.Path) -> Figure:
    data = study.lyapunov
    figure, axis = subplots(figsize=(9, 4.2))
    axis.errorbar(data.theta0 / DEG, data.exponent, yerr=data.spread, marker="o", capsize=3)
    axis.axhline(0.0, color="k", linewidth=0.8)
    axis.axvline(3.0, color="tab:red", linestyle="--", linewidth=0.8, label="paper: chaotic beyond about 3 deg")
    axis.set_xlabel(r"initial cable angle $\theta_0$ (deg)")
    axis.set_ylabel("largest Lyapunov exponent (1/s)")
    axis.set_title(f"Largest Lyapunov exponent, {robot_words(study.robot)} (bars: spread)", fontsize=10)
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8)
    return save_figure(figure, data, folder, "lyapunov", "Largest Lyapunov exponent against theta0, with its spread.")


def poincare_figure(study: PaperStudy, folder: pathlib.Path) -> Figure:
    sections = study.sections
    figure, axes = subplots(1, len(sections), figsize=(4 * len(sections), 4))
    arrays = {}
    for axis, (theta0, section) in zip(np.atleast_1d(axes), sections.items()):
        axis.plot(section.psi / DEG, section.psi_dot / DEG, ".", markersize=3)
        axis.set_title(f"$\\theta_0$ = {theta0 / DEG:g} deg ({section.psi.size} points)", fontsize=10)
        axis.set_xlabel(r"$\psi$ (deg)")
        axis.grid(alpha=0.3)
        key = f"{theta0 / DEG:g}".replace(".", "p")
        arrays[f"psi_{key}"] = (f"crossing_{key}", section.psi, {"units": "rad"})
        arrays[f"psi_dot_{key}"] = (f"crossing_{key}", section.psi_dot, {"units": "rad/s"})
    np.atleast_1d(axes)[0].set_ylabel(r"$\dot\psi$ (deg/s)")
    figure.suptitle(r"Poincare sections: $(\psi, \dot\psi)$ at each maximum of the cable angle "
                    r"($\dot\theta$ = 0, decreasing), after the opening" "\n"
                    f"{robot_words(study.robot, contact='rigid')}", fontsize=11)
    return save_figure(figure, xr.Dataset(arrays), folder, "poincare", "Poincare sections after the opening: a closed "
                        "curve means quasi-periodic motion, a scattered cloud chaotic motion.")


def modes_figure(study: PaperStudy, folder: pathlib.Path) -> Figure:
    along, against = study.modes_alpha, study.modes_length
    figure, axes = subplots(1, 3, figsize=(16, 4.5))
    alpha = along.alpha / DEG
    for mode in along.mode.values:
        name = f"mode {mode}: {along.label.sel(mode=mode).values[-1]}"
        axes[0].plot(alpha, along.frequency.sel(mode=mode), label=name)
        axes[1].plot(alpha, along.shape_psi.sel(mode=mode) / along.shape_theta.sel(mode=mode), label=name)
        axes[2].plot(against.cable_length, against.frequency.sel(mode=mode), label=f"mode {mode}")
    twin = axes[0].twinx()
    twin.plot(alpha, along.r, color="tab:gray", linestyle=":")
    twin.set_ylabel("dotted: hook to centre of mass r (m)", color="tab:gray")
    crossing = mass_properties.sign_change_angle(study.robot)
    if crossing is not None:
        axes[0].axvline(crossing / DEG, color="tab:red", linestyle="--", label="r changes sign")
    axes[0].set_xlabel(r"opening angle $\alpha$ (deg)")
    axes[0].set_ylabel("natural frequency (Hz)")
    cable = f"{study.robot.cable.length:g} m cable"
    axes[0].set_title(f"frequencies along the opening (arms fixed, {cable})", fontsize=10)
    axes[1].set_xlabel(r"opening angle $\alpha$ (deg)")
    axes[1].set_ylabel(r"mode shape $\psi / \theta$")
    axes[1].set_title(f"mode shapes along the opening ({cable})", fontsize=10)
    axes[2].set_xlabel("cable length (m)")
    axes[2].set_ylabel("natural frequency (Hz)")
    axes[2].set_title("frequencies against cable length (arms open)", fontsize=10)
    for axis in axes:
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    figure.suptitle("Linear modes of the fixed-arm double pendulum about the hanging equilibrium", fontsize=11)
    length = against.reset_coords()
    length = length.rename({name: f"length_{name}" for name in length.data_vars})
    data = xr.merge([along, length], compat="override", combine_attrs="drop_conflicts")
    return save_figure(figure, data, folder, "modes", "Natural frequencies and mode shapes against the opening angle "
                        "and against the cable length.")


def damping_figure(study: PaperStudy, folder: pathlib.Path) -> Figure:
    runs = study.damped_runs
    figure, axes = subplots(1, 2, figsize=(15, 4.5))
    for name, run in runs.items():
        axes[0].plot(run.time, run["psi"] / DEG, label=name, linewidth=0.9)
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel(r"$\psi$ (deg)")
    axes[0].set_title(r"body tilt, $\theta_0$ = 2.5 deg, with and without the damping preset", fontsize=10)
    sweep = study.damped_sweep
    axes[1].plot(sweep.theta0 / DEG, sweep.peak_psi_after_opening / DEG, label="largest after opening")
    axes[1].plot(sweep.theta0 / DEG, sweep.final_psi_amplitude / DEG, label="over the last 2 s")
    axes[1].set_xlabel(r"initial cable angle $\theta_0$ (deg)")
    axes[1].set_ylabel(r"$|\psi|$ (deg)")
    axes[1].set_title(f"with the damping preset ({study.settings.damped_duration:g} s runs)", fontsize=10)
    for axis in axes:
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    damping = study.damped_robot.damping
    figure.suptitle(f"Damping preset (an estimate): pivot {damping.pivot:.3g}, hook {damping.hook:.3g}, "
                    f"arm hinges {damping.arms:.3g} N m s/rad; {robot_words(study.robot)}", fontsize=11)
    time = runs["damped"].time
    data = xr.Dataset({name: ("t", run["psi"], {"units": "rad"}) for name, run in runs.items()},
                      coords={"t": ("t", time, {"units": "s"})})
    data = xr.merge([data, sweep.drop_vars("error").rename({"theta0": "sweep_theta0"})], compat="override")
    return save_figure(figure, data, folder, "damping", "Swing with and without the damping preset, and the damped "
                        "tilt against theta0.")


#: Every figure of the report, by the name the report refers to it with, in report order.
FIGURES: dict[str, Callable[[PaperStudy, pathlib.Path], Figure]] = {
    "swing_histories": swing_histories,
    "fixed_arm_histories": fixed_arm_histories,
    "psi_rate_histories": psi_rate_histories,
    "paper_model_comparison": paper_model_comparison,
    "lyapunov_figure": lyapunov_figure,
    "poincare_figure": poincare_figure,
    "modes_figure": modes_figure,
    "damping_figure": damping_figure,
}
