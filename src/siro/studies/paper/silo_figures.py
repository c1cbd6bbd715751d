"""The figures of the ``siro paper`` report of the robot in its silo, each with its data.

Every sweep figure shows where the robot touches the wall: crosses on the curves of
the theta0 and psi0 sweeps, hatching on the maps, whose outline marks where a run is
safe (:func:`siro.studies.paper.study.is_safe`: the tilt below the limit and no wall
contact). Drawn as :mod:`siro.studies.paper.figures` draws (outside pyplot, saved with
the data behind each figure).
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Callable

import numpy as np
import xarray as xr

from siro.presentation.canvas import subplots
from siro.presentation.document import Figure
from siro.studies.paper.figures import save_figure
from siro.studies.paper.study import (
    ARM_MODES,
    DEG,
    MAP_AXES,
    PaperStudy,
    design_unit,
    is_safe,
    silo_words,
)

#: One colour per arm mode, the same in every silo figure.
ARM_COLOURS = dict(zip(ARM_MODES, ("tab:blue", "tab:orange", "tab:green")))
_TOUCH = {"marker": "x", "linestyle": "none", "markersize": 3.5}
_TOUCH_LABEL = "x: the robot touches the wall"


def _mark_touches(axis, x: xr.DataArray, y: xr.DataArray, touches: xr.DataArray, colour: str) -> None:
    """Crosses on the points of a curve whose run touches the wall."""
    where = (touches > 0).values
    axis.plot(x.values[where], y.values[where], color=colour, **_TOUCH)


def _first(theta0: xr.DataArray, where: xr.DataArray) -> float:
    """The smallest theta0 where ``where`` holds, rad; inf if nowhere."""
    return float(theta0.where(where).min()) if bool(where.any()) else math.inf


def theta_sensitivity(study: PaperStudy, folder: pathlib.Path) -> Figure:
    """Peak tilt, peak cable angle, psi_dot jump and energy lost against theta0 and psi0, in the silo."""
    sweep, psi_sweep = study.theta_sweep, study.psi_sweep
    figure, axes = subplots(2, 2, figsize=(12, 8))
    theta0 = sweep.theta0 / DEG
    for arms in sweep.arms.values:
        cut, colour = sweep.sel(arms=arms), ARM_COLOURS[arms]
        touches = cut.wall_contacts
        curves = ((axes[0, 0], cut.peak_psi_after_opening / DEG, f"|psi|, {arms} arms"),
                  (axes[0, 1], cut.largest_psi_dot_jump / DEG, f"{arms} arms"),
                  (axes[1, 0], cut.energy_lost, f"{arms} arms"))
        for axis, values, label in curves:
            axis.plot(theta0, values, color=colour, label=label)
            _mark_touches(axis, theta0, values, touches, colour)
        axes[0, 0].plot(theta0, cut.peak_theta_after_opening / DEG, ":", color=colour, label=f"|theta|, {arms} arms")
        if arms in psi_sweep.arms.values:
            psi_cut = psi_sweep.sel(arms=arms)
            peak = psi_cut.peak_psi_after_opening / DEG
            axes[1, 1].plot(psi_sweep.psi0 / DEG, peak, color=colour, label=f"{arms} arms")
            _mark_touches(axes[1, 1], psi_sweep.psi0 / DEG, peak, psi_cut.wall_contacts, colour)
    free = study.free_theta_sweep.sel(arms="independent")
    axes[0, 0].plot(free.theta0 / DEG, free.peak_psi_after_opening / DEG, color="tab:gray", linewidth=0.9,
                    label="|psi|, independent arms, free space")
    starts_in = _first(sweep.theta0, study.start_clearance.sel(arms="fixed") < 0.0)
    if math.isfinite(starts_in):
        axes[0, 0].axvline(starts_in / DEG, color=ARM_COLOURS["fixed"], linestyle="--", linewidth=0.8,
                           label="fixed arms start in the wall from here")
    axes[0, 0].axhline(study.settings.tilt_limit / DEG, color="k", linewidth=0.8, linestyle="--",
                       label="tilt limit")
    titles = ("largest angle after the opening", r"largest $|\Delta\dot\psi|$ at a stop impact",
              "energy lost (stop and wall impacts)",
              r"largest $|\psi|$ after the opening against $\psi_0$ ($\theta_0$ = 0)")
    ylabels = ("angle (deg)", "rate jump (deg/s)", "energy (J)", "angle (deg)")
    for axis, title, ylabel in zip(axes.flat, titles, ylabels):
        axis.plot([], [], color="k", **_TOUCH, label=_TOUCH_LABEL)
        axis.set_title(title, fontsize=10)
        axis.set_ylabel(ylabel)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7)
    # room above the curves for the long legend of the tilts
    low, high = axes[0, 0].get_ylim()
    axes[0, 0].set_ylim(low, high + 0.6 * (high - low))
    axes[0, 0].legend(fontsize=7, ncol=2, loc="upper right")
    for axis in (axes[0, 0], axes[0, 1], axes[1, 0]):
        axis.set_xlabel(r"initial cable angle $\theta_0$ (deg)")
    axes[1, 1].set_xlabel(r"initial body tilt $\psi_0$ (deg)")
    figure.suptitle(f"Sensitivity to the initial swing in {silo_words(study.silo)} ({sweep.theta0.size} values "
                    f"of theta0, {psi_sweep.psi0.size} of psi0, {study.robot.contact.model} stops, "
                    f"{study.robot.cable.length:g} m cable, {study.settings.duration:g} s)", fontsize=11)
    # the psi0 sweep has fewer arm modes: its own dimension, its variables prefixed
    psi_data = psi_sweep.drop_vars("error").rename({"arms": "psi0_arms"})
    data = xr.merge([sweep.drop_vars("error"), psi_data.rename({name: f"psi0_{name}" for name in psi_data.data_vars})],
                    compat="override")
    return save_figure(figure, data, folder, "sensitivity", "Swing metrics in the silo against the initial cable "
                       "angle theta0 (psi0 = 0) and the initial tilt psi0 (theta0 = 0); a cross marks a run that "
                       "touches the wall. Grey: independent arms in free space, as the paper.")


def wall_figure(study: PaperStudy, folder: pathlib.Path) -> Figure:
    """Clearance to the wall, impact speed and the time of the first contact against theta0, each arm mode."""
    sweep, start = study.theta_sweep, study.start_clearance
    figure, axes = subplots(1, 3, figsize=(16, 4.6))
    theta0 = sweep.theta0 / DEG
    for arms in sweep.arms.values:
        cut, colour = sweep.sel(arms=arms), ARM_COLOURS[arms]
        axes[0].plot(theta0, cut.min_wall_clearance * 100.0, color=colour, label=f"{arms} arms")
        inside = start.sel(arms=arms) < 0.0
        if bool(inside.any()):
            axes[0].plot(theta0.where(inside), start.sel(arms=arms).where(inside) * 100.0, "--", color=colour,
                         label=f"{arms} arms: at the start, in the wall")
        # dots as well as lines: a mode may touch at a single theta0 before it cannot start
        axes[1].plot(theta0, cut.peak_wall_impact_speed, ".-", markersize=3, color=colour, label=f"{arms} arms")
        axes[2].plot(theta0, cut.first_wall_contact, ".-", markersize=3, color=colour,
                     label=f"first contact, {arms} arms")
        if arms != "fixed":
            axes[2].plot(theta0, cut.opening_time, ":", color=colour, label=f"arms open, {arms} arms")
    axes[0].axhline(0.0, color="k", linewidth=1.2, label="the wall")
    titles = ("smallest gap between the robot and the wall", "largest speed into the wall at an impact",
              "when the robot first touches the wall")
    ylabels = ("clearance (cm)", "impact speed (m/s)", "time (s)")
    for axis, title, ylabel in zip(axes, titles, ylabels):
        axis.set_title(title, fontsize=10)
        axis.set_xlabel(r"initial cable angle $\theta_0$ (deg)")
        axis.set_ylabel(ylabel)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    right, left = study.silo.wall_distances()
    figure.suptitle(f"The robot against the wall of {silo_words(study.silo)} (walls {right:g} m right and {left:g} m "
                    f"left of the pivot), {study.robot.contact.model} stops, {study.robot.cable.length:g} m "
                    f"cable, {study.settings.duration:g} s",
                    fontsize=11)
    names = ["min_wall_clearance", "first_wall_contact", "peak_wall_impact_speed", "peak_wall_force",
             "wall_contacts", "opening_time", "error"]
    data = xr.merge([sweep[names], start], compat="override")
    return save_figure(figure, data, folder, "wall", "The wall against the initial cable angle for each arm mode: "
                       "the smallest clearance over the run (0 once a point touches; dashed, fixed arms that would "
                       "start in the wall), the largest impact speed and the time of the first contact.")


def _map_variables(key: str, data: xr.Dataset) -> list[xr.DataArray]:
    """One map's tilt and wall contacts for the file, over theta0 and the design parameter.

    The parameter's dimension is named without the dot (netCDF names) and takes its unit
    from the robot description (``"1"``, the netCDF convention, for a ratio).
    """
    dim = key.replace(".", "_")
    label, _ = MAP_AXES[key]
    variables = []
    for name, unit, words in (("peak_psi_after_opening", "rad", "largest |psi| after the opening"),
                              ("wall_contacts", "1", "wall impacts")):
        values = data[name].rename({key: dim}).transpose("theta0", dim)
        values = values.assign_coords({dim: values[dim].assign_attrs(units=design_unit(key) or "1",
                                                                     long_name=label)})
        variables.append(values.rename(f"{name}_by_{dim}").assign_attrs(
            units=unit, long_name=f"{words} over theta0 and {label}"))
    return variables


def _cell_edges(centres: np.ndarray) -> np.ndarray:
    """The edges of the cells around grid values (midway between neighbours, the ends mirrored)."""
    centres = np.asarray(centres, dtype=float)
    middle = (centres[1:] + centres[:-1]) / 2.0
    return np.concatenate([[2.0 * centres[0] - middle[0]], middle, [2.0 * centres[-1] - middle[-1]]])


def _outline_cells(axis, x_edges: np.ndarray, y_edges: np.ndarray, inside: np.ndarray, **style) -> None:
    """The border of a set of cells (``inside``, shape (y, x)), along the cell edges.

    A contour of the cells' indicator sampled finely inside each cell follows the
    edges, where one of the coarse grid would cut corners between cell centres.
    """
    if not 0 < inside.sum() < inside.size:
        return
    fine = 8  # samples per cell and axis: the corners are then drawn within 1/16 of a cell
    x = np.concatenate([np.linspace(a, b, fine, endpoint=False) + (b - a) / (2 * fine)
                        for a, b in zip(x_edges[:-1], x_edges[1:])])
    y = np.concatenate([np.linspace(a, b, fine, endpoint=False) + (b - a) / (2 * fine)
                        for a, b in zip(y_edges[:-1], y_edges[1:])])
    indicator = np.repeat(np.repeat(inside.astype(float), fine, axis=0), fine, axis=1)
    # a ring of outside samples on the map's own edges closes the border there
    x, y = np.concatenate([x_edges[:1], x, x_edges[-1:]]), np.concatenate([y_edges[:1], y, y_edges[-1:]])
    axis.contour(x, y, np.pad(indicator, 1), levels=[0.5], **style)


def maps_figure(study: PaperStudy, folder: pathlib.Path) -> Figure:
    limit = study.settings.tilt_limit / DEG
    robot = study.robot
    figure, axes = subplots(1, len(study.maps), figsize=(16, 5.6))
    any_failed = False
    for axis, (key, data) in zip(axes, study.maps.items()):
        label, _ = MAP_AXES[key]
        unit = design_unit(key)
        data = data.transpose(key, "theta0")
        x_edges, y_edges = _cell_edges(data.theta0 / DEG), _cell_edges(data[key])
        mesh = axis.pcolormesh(x_edges, y_edges, data.peak_psi_after_opening / DEG, shading="flat", cmap="viridis")
        figure.colorbar(mesh, ax=axis, label=r"largest $|\psi|$ after opening (deg)")
        touches = (data.wall_contacts > 0).values
        if touches.any():
            hatched = axis.pcolor(x_edges, y_edges, np.ma.masked_where(~touches, touches.astype(float)),
                                  hatch="////", edgecolor="black", linewidth=0.0)
            hatched.set_facecolor("none")
        _outline_cells(axis, x_edges, y_edges, (data.peak_psi_after_opening < study.settings.tilt_limit).values,
                       colors="white", linewidths=1.0)
        _outline_cells(axis, x_edges, y_edges, is_safe(data, study.settings.tilt_limit).values, colors="tab:red",
                       linewidths=2.2)
        failed = (data.error != "").values
        any_failed |= bool(failed.any())
        grid_theta, grid_value = np.meshgrid(data.theta0 / DEG, data[key])
        axis.plot(grid_theta[failed], grid_value[failed], "rx", markersize=5)
        section, _, name = key.rpartition(".")
        axis.axhline(robot.to_dict()[section][name], color="w", linestyle=":", linewidth=1.6)
        axis.set_xlabel(r"initial cable angle $\theta_0$ (deg)")
        axis.set_ylabel(f"{label} ({unit})" if unit else label)
    # one legend for the three maps, drawn with empty artists of each style
    key_axis = axes[0]
    key_axis.fill_between([], [], facecolor="none", hatch="////", edgecolor="black", label="touches the wall")
    key_axis.plot([], [], color="white", linewidth=1.0, label=f"edge of tilt < {limit:g} deg")
    key_axis.plot([], [], color="tab:red", linewidth=2.2, label="edge of the safe region (tilt and no wall contact)")
    if any_failed:
        key_axis.plot([], [], "rx", label="the run failed")
    key_axis.plot([], [], color="0.5", linestyle=":", label="this robot's value")
    figure.legend(*key_axis.get_legend_handles_labels(), loc="outside lower center", ncol=5, fontsize=9,
                  facecolor="0.85")
    figure.suptitle(f"Where the robot is safe in {silo_words(study.silo)}: tilt after opening below {limit:g} deg "
                    f"and no wall contact, independent arms, {robot.contact.model} stops\neach map varies one "
                    f"parameter, the others as the robot has them: release angle {robot.arms.release_angle / DEG:g} "
                    f"deg, {robot.cable.length:g} m cable, restitution {robot.contact.restitution:g}", fontsize=11)
    variables = [variable for key, data in study.maps.items() for variable in _map_variables(key, data)]
    return save_figure(figure, xr.Dataset({variable.name: variable for variable in variables}), folder, "maps",
                       "Maps of the largest tilt after opening in the silo; white: where it stays below "
                       f"{limit:g} deg; hatched: the robot touches the wall; red: the edge of the safe region (the "
                       "tilt below the limit and no wall contact); dotted: the robot's own value.")


#: The figures of the robot in its silo, by the name the report refers to it with.
FIGURES: dict[str, Callable[[PaperStudy, pathlib.Path], Figure]] = {
    "wall_figure": wall_figure,
    "theta_sensitivity": theta_sensitivity,
    "maps_figure": maps_figure,
}
