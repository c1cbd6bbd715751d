"""Time histories in the style of the paper's Figs 4-7: theta, psi, psi_dot, the arms.

Nothing here chooses matplotlib's backend: a figure for a file is a plain
:class:`matplotlib.figure.Figure`; only a figure for the screen (no ``path``, no ``ax``)
comes from pyplot, so that a notebook shows it with its own backend.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from siro.presentation.canvas import subplots, write_png

if TYPE_CHECKING:
    from siro.simulation.result import SimulationResult

__all__ = ["WALL_HIT_COLOUR", "mark_impacts", "mark_wall_hits", "plot_result"]

_STOP_STYLE = {"shoulder": ("tab:red", "-"), "body": ("tab:purple", "--")}
#: The colour of a contact with the silo wall, in the time plots and in the animation's silo.
WALL_HIT_COLOUR = "tab:brown"
_FIGURE_SIZE = (9.0, 8.0)


def mark_impacts(axis: Axes, result: SimulationResult) -> None:
    """Draw each impact as a vertical line: solid red on a shoulder, dashed purple on the body."""
    for event in result.events:
        if event.kind == "stop_hit":
            colour, style = _STOP_STYLE[event.stop]
            axis.axvline(event.time, color=colour, linestyle=style, linewidth=0.8, alpha=0.7)


def mark_wall_hits(axis: Axes, result: SimulationResult) -> list[Line2D]:
    """Draw each contact with the silo wall (a ``wall_hit``) as a dotted brown vertical line; return them."""
    return [axis.axvline(event.time, color=WALL_HIT_COLOUR, linestyle=":", linewidth=1.2, gid="wall_hit_time")
            for event in result.events if event.kind == "wall_hit"]


def _panels(ax: Axes | Sequence[Axes] | None, path: str | os.PathLike | None) -> list[Axes]:
    """The axes to draw into: the caller's, a new file figure's, or a new pyplot figure's."""
    if ax is not None:
        return [ax] if isinstance(ax, Axes) else list(np.ravel(ax))
    if path is not None:
        return list(subplots(3, 1, figsize=_FIGURE_SIZE, sharex=True)[1])
    import matplotlib.pyplot as plt  # for the screen: the user's backend shows it

    return list(plt.subplots(3, 1, figsize=_FIGURE_SIZE, sharex=True, layout="constrained")[1])


def plot_result(result: SimulationResult, path: str | os.PathLike | None = None, *,
                ax: Axes | Sequence[Axes] | None = None) -> Figure:
    """Draw theta and psi (deg), psi_dot (deg/s) and the opening angles against time.

    Impacts are vertical lines: solid red on a shoulder, dashed purple on the body.

    Parameters
    ----------
    result : SimulationResult
    path : path-like, optional
        If given, the figure is written there as PNG (atomically).
    ax : Axes or sequence of Axes, optional
        Where to draw: one Axes gets theta and psi only; three get theta and psi,
        psi_dot and the opening angles. Default: a new figure with three panels (a
        plain ``Figure`` when ``path`` is given, else a pyplot figure for the screen).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn into.

    Raises
    ------
    ValueError
        If ``ax`` is neither one Axes nor three.
    """
    axes = _panels(ax, path)
    if len(axes) not in (1, 3):
        raise ValueError(f"ax: expected one Axes or three, got {len(axes)}")
    time = result.time
    swing = axes[0]
    swing.plot(time, np.rad2deg(result["theta"]), label=r"$\theta$ (cable)")
    swing.plot(time, np.rad2deg(result["psi"]), label=r"$\psi$ (body)")
    swing.set_ylabel("angle (deg)")
    if len(axes) == 3:
        rate, arms = axes[1:]
        rate.plot(time, np.rad2deg(result["psi_dot"]), color="tab:green", label=r"$\dot\psi$")
        rate.set_ylabel(r"$\dot\psi$ (deg/s)")
        arms.plot(time, np.rad2deg(result["alpha1"]), label=r"$\alpha_1$ (arm 1)")
        arms.plot(time, np.rad2deg(result["alpha2"]), label=r"$\alpha_2$ (arm 2)", linestyle="--")
        arms.set_ylabel("opening angle (deg)")
    axes[-1].set_xlabel("time (s)")
    for axis in axes:
        mark_impacts(axis, result)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8)
    figure = swing.figure
    if ax is None:
        initial = result.initial
        figure.suptitle(
            f"SIRO unfolding: {result.arms} arms, {result.model} model, {result.robot.contact.model} stops, "
            f"$\\theta_0$ = {np.rad2deg(initial.theta):.2f} deg, $\\psi_0$ = {np.rad2deg(initial.psi):.2f} deg\n"
            "vertical lines: impacts on the shoulder (solid) and on the body (dashed)",
            fontsize=10,
        )
    if path is not None:
        write_png(figure, path)
    return figure
