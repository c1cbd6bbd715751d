"""The figures of the ``siro control`` report, each written as PNG with its data as netCDF.

Every function draws one figure from a :class:`~siro.studies.control.study.ControlStudy`
into the report folder and returns the :class:`~siro.presentation.document.Figure` that
links both. Angles are shown in degrees.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import xarray as xr
from matplotlib.figure import Figure as MplFigure
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

from siro.presentation.canvas import subplots, write_png
from siro.presentation.document import Figure
from siro.presentation.timeplot import mark_impacts, mark_wall_hits
from siro.studies.control.cases import DEG
from siro.studies.control.metrics import SETTLE_ANGLE, limit_of
from siro.studies.control.study import ControlStudy

_PASSIVE = {"color": "0.6", "linewidth": 0.9}
_LIMIT = {"color": "tab:red", "linestyle": "--", "linewidth": 0.9}


def _save(figure: MplFigure, data: xr.Dataset, folder: pathlib.Path, name: str, caption: str) -> Figure:
    (folder / "figures").mkdir(exist_ok=True)
    (folder / "data").mkdir(exist_ok=True)
    write_png(figure, folder / "figures" / f"{name}.png", dpi=110)
    data.to_netcdf(folder / "data" / f"{name}.nc", engine="netcdf4")
    return Figure(path=f"figures/{name}.png", caption=caption, data=f"data/{name}.nc")


def _controlled(study: ControlStudy) -> list[str]:
    """The strategies with a focus run, passive left out."""
    return [name for name in study.settings.strategies if name != "passive" and name in study.runs]


def _runs_dataset(study: ControlStudy, names: list[str]) -> xr.Dataset:
    """theta and psi of the focus runs on their common sample times, dimension ``strategy``."""
    time = study.runs[names[0]].time
    return xr.Dataset({key: (("strategy", "t"), np.stack([np.interp(time, study.runs[n].time, study.runs[n][key])
                                                          for n in names]), {"units": "rad"})
                       for key in ("theta", "psi")},
                      coords={"strategy": names, "t": ("t", time, {"units": "s"})})


def swing_figure(study: ControlStudy, folder: pathlib.Path) -> Figure:
    """theta and psi of each strategy against the passive robot's, at the focus scenario."""
    names = _controlled(study)
    passive = study.runs["passive"]
    figure, axes = subplots(len(names), 2, figsize=(13, 1.9 * len(names) + 1.0), sharex=True, squeeze=False)
    goal = study.settings.goal.peak_psi / DEG
    for row, name in enumerate(names):
        run = study.runs[name]
        for column, key in enumerate(("theta", "psi")):
            axis = axes[row, column]
            axis.plot(passive.time, np.rad2deg(passive[key]), label="passive", **_PASSIVE)
            axis.plot(run.time, np.rad2deg(run[key]), color="tab:blue", linewidth=1.1, label=name)
            reach = max(1.3 * float(np.abs(run[key]).max()) / DEG, 1.5 * goal)
            axis.set_ylim(-reach, reach)
            for sign in (-1, 1):
                axis.axhline(sign * SETTLE_ANGLE / DEG, color="tab:green", linestyle=":", linewidth=0.9)
            if key == "psi":
                for sign in (-1, 1):
                    axis.axhline(sign * goal, **_LIMIT)
            mark_impacts(axis, run)
            mark_wall_hits(axis, run)
            axis.set_ylabel(rf"$\{key}$ (deg)")
            axis.grid(alpha=0.3)
            axis.set_title(f"{name}: {'cable angle' if key == 'theta' else 'body tilt'}", fontsize=9)
        axes[row, 1].legend(fontsize=7, loc="upper right")
    for axis in axes[-1]:
        axis.set_xlabel("time (s)")
    theta0 = study.settings.focus / DEG
    figure.suptitle(rf"Each strategy (blue) against the passive robot (grey, clipped: its peak |$\psi$| is "
                    rf"{float(np.abs(passive['psi']).max()) / DEG:.1f} deg), $\theta_0$ = {theta0:g} deg" "\n"
                    f"dotted green: 1 deg (settled); dashed red: the goal's {goal:g} deg; vertical lines (the controlled "
                    "run's): impacts on the shoulder (red) and on the body (purple, dashed), wall hits (brown, dotted)", fontsize=10)
    return _save(figure, _runs_dataset(study, ["passive", *names]), folder, "swing",
                 f"The cable angle and the body tilt of each strategy at theta0 = {theta0:g} deg, each panel "
                 "scaled to the controlled run (the passive swing, in grey, runs off the scale).")


def _actuator_panel(axis, time: np.ndarray, values: np.ndarray, limit: float, unit: str, title: str,
                    used: bool) -> None:
    if not used:
        axis.text(0.5, 0.5, "not used", ha="center", va="center", transform=axis.transAxes, color="0.5")
        axis.set_yticks([])
    else:
        axis.step(time, values, where="post", linewidth=0.9)
        if math.isfinite(limit):
            for sign in (-1, 1):
                axis.axhline(sign * limit, **_LIMIT)
            axis.set_ylim(-1.25 * limit, 1.25 * limit)
        axis.grid(alpha=0.3)
    axis.set_title(title, fontsize=9)
    axis.set_ylabel(unit)


def actuator_figure(study: ControlStudy, folder: pathlib.Path) -> Figure:
    """What each strategy's actuators applied, tick by tick, against their limits (dashed)."""
    names = _controlled(study)
    figure, axes = subplots(len(names), 5, figsize=(18, 1.9 * len(names) + 1.0), sharex=True, squeeze=False)
    data = {}
    for row, name in enumerate(names):
        run = study.runs[name]
        actuation = run.actuation
        hinges = study.hinges(name)
        trolley_used = bool(np.any(actuation.inputs[:, 2]) or np.any(actuation.trolley))
        torque = actuation.inputs[:, :2]
        speed = np.column_stack([run["alpha1_dot"], run["alpha2_dot"]])
        axis = axes[row, 0]
        _actuator_panel(axis, actuation.time, torque[:, 0], limit_of("peak_hinge_torque", study.robot, hinges=hinges),
                        "N m", f"{name}: hinge torques", hinges != "none")
        if hinges != "none":
            axis.step(actuation.time, torque[:, 1], where="post", linewidth=0.9, linestyle="--")
        axis = axes[row, 1]
        _actuator_panel(axis, run.time, np.rad2deg(speed[:, 0]),
                        limit_of("peak_hinge_speed", study.robot, hinges=hinges) / DEG, "deg/s",
                        "arm rates" + (" (motor limit dashed)" if hinges == "motor" else ""), True)
        axis.plot(run.time, np.rad2deg(speed[:, 1]), linewidth=0.9, linestyle="--")
        limits = study.robot.actuators
        _actuator_panel(axes[row, 2], actuation.time, actuation.inputs[:, 2], limits.trolley_acceleration, "m/s$^2$",
                        "hanging point's acceleration", trolley_used)
        _actuator_panel(axes[row, 3], actuation.time, actuation.trolley[:, 1], limits.trolley_speed, "m/s",
                        "hanging point's speed", trolley_used)
        _actuator_panel(axes[row, 4], actuation.time, actuation.trolley[:, 0], limits.trolley_stroke, "m",
                        "hanging point's position (stroke dashed)", trolley_used)
        data[name] = xr.Dataset({"tau": (("tick", "hinge"), torque, {"units": "N m"}),
                                 "x_p_ddot": ("tick", actuation.inputs[:, 2], {"units": "m/s^2"}),
                                 "x_p": ("tick", actuation.trolley[:, 0], {"units": "m"}),
                                 "x_p_dot": ("tick", actuation.trolley[:, 1], {"units": "m/s"})},
                                coords={"tick_time": ("tick", actuation.time, {"units": "s"}), "hinge": [1, 2]})
    for axis in axes[-1]:
        axis.set_xlabel("time (s)")
    figure.suptitle(f"The actuators, theta0 = {study.settings.focus / DEG:g} deg: arm 1 solid, arm 2 dashed; "
                    "dashed red: the limits of the robot's [actuators]", fontsize=10)
    combined = xr.concat([d.expand_dims(strategy=[n]) for n, d in data.items()], dim="strategy", join="outer")
    return _save(figure, combined, folder, "actuators",
                 "What each strategy's actuators applied, held between the controller's ticks, against the limits "
                 "(a brake's torque limit is its own; a free arm has no speed limit). A solid band is a torque or an "
                 "acceleration that switches between its limits from one tick to the next: the LQR saturates.")


def insensitivity_figure(study: ControlStudy, folder: pathlib.Path, data: xr.Dataset) -> Figure:
    """Residual vibration of ZV, ZVD and EI against the true/model frequency ratio, at both modes."""
    figure, axes = subplots(1, 2, figsize=(11, 4.0), sharey=True)
    for axis, mode in zip(axes, data.mode.values):
        cut = data.sel(mode=mode)
        for shaper in data.shaper.values:
            axis.plot(cut.ratio, 100.0 * cut.residual_vibration.sel(shaper=shaper), label=shaper)
        axis.axhline(5.0, color="0.4", linestyle=":", linewidth=0.9, label="5 %")
        axis.axvline(1.0, color="0.4", linewidth=0.6)
        w = float(cut.model_frequency)
        axis.set_title(f"{mode} mode, model {w / (2 * math.pi):.3f} Hz", fontsize=10)
        axis.set_xlabel("true / model frequency")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    axes[0].set_ylabel("residual swing (% of unshaped)")
    figure.suptitle(f"Insensitivity of the input shapers (both modes shaped, arms at the "
                    f"{study.robot.arms.stop_angle / DEG:g} deg stop): residual of one mode when its true "
                    "frequency differs from the model's", fontsize=10)
    return _save(figure, data, folder, "insensitivity",
                 "Residual vibration of the robot's two-mode shaper (each mode's ZV, ZVD or EI convolved) at each "
                 "mode, against the true/model frequency ratio: ZV is exact only at the model, ZVD and EI trade "
                 "delay for a wider notch.")


def comparison_figure(study: ControlStudy, folder: pathlib.Path) -> Figure:
    """Peak |psi| and the settling time of every strategy in every scenario."""
    metrics = study.metrics
    names = list(metrics.strategy.values)
    figure, axes = subplots(1, 2, figsize=(13, 4.2))
    width = 0.8 / metrics.theta0.size
    x = np.arange(len(names))
    for k, theta0 in enumerate(metrics.theta0.values):
        cut = metrics.sel(theta0=theta0)
        offset = (k - (metrics.theta0.size - 1) / 2) * width
        label = rf"$\theta_0$ = {theta0 / DEG:g} deg"
        axes[0].bar(x + offset, cut.peak_psi / DEG, width, label=label)
        settle = np.where(np.isinf(cut.settle_time), study.settings.duration * 1.05, cut.settle_time)
        bars = axes[1].bar(x + offset, settle, width, label=label)
        for bar, value in zip(bars, cut.settle_time.values):
            if np.isinf(value):
                bar.set_hatch("//")
    axes[0].axhline(study.settings.goal.peak_psi / DEG, **_LIMIT, label="goal")
    axes[0].set_yscale("log")
    # plain degrees on the log axis (not 2 x 10^0)
    axes[0].yaxis.set_major_locator(FixedLocator([0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50]))
    axes[0].yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axes[0].yaxis.set_minor_formatter(NullFormatter())
    axes[0].set_ylabel(r"peak $|\psi|$ (deg, log scale)")
    axes[1].axhline(study.settings.goal.settle_time, **_LIMIT, label="goal")
    axes[1].axhline(study.settings.duration, color="0.3", linewidth=0.8)
    axes[1].set_ylabel("settled below 1 deg at (s)")
    axes[0].set_title("largest body tilt", fontsize=10)
    axes[1].set_title(f"settling time (hatched: not settled within the {study.settings.duration:g} s run)",
                      fontsize=10)
    for axis in axes:
        axis.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        axis.grid(alpha=0.3, axis="y")
        axis.legend(fontsize=7)
    figure.suptitle("Every strategy in every scenario (psi0 = 0, independent arms, in the silo); a missing bar: "
                    "the strategy could not be designed there", fontsize=10)
    return _save(figure, metrics[["peak_psi", "settle_time"]], folder, "comparison",
                 "Peak body tilt and settling time of each strategy for each initial swing.")

