"""Time histories in the style of the paper's Figs 4-7: theta, psi, psi_dot, the arms."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from siro._files import atomic_path  # noqa: E402

if TYPE_CHECKING:
    from siro.simulation.result import SimulationResult

_STOP_STYLE = {"shoulder": ("tab:red", "-"), "body": ("tab:purple", "--")}


def mark_impacts(axis: plt.Axes, result: SimulationResult) -> None:
    """Draw each impact as a vertical line: solid red on a shoulder, dashed purple on the body."""
    for event in result.events:
        if event.kind == "stop_hit":
            colour, style = _STOP_STYLE[event.stop]
            axis.axvline(event.time, color=colour, linestyle=style, linewidth=0.8, alpha=0.7)


def plot_result(result: SimulationResult, path: str | os.PathLike | None = None) -> plt.Figure:
    """Draw theta and psi (deg), psi_dot (deg/s) and the opening angles against time.

    Impacts are vertical lines: solid red on a shoulder, dashed purple on the body.

    Parameters
    ----------
    result : SimulationResult
    path : path-like, optional
        If given, the figure is written there as PNG (atomically).

    Returns
    -------
    matplotlib.figure.Figure
    """
    time = result.time
    figure, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, constrained_layout=True)
    swing, rate, arms = axes
    swing.plot(time, np.rad2deg(result["theta"]), label=r"$\theta$ (cable)")
    swing.plot(time, np.rad2deg(result["psi"]), label=r"$\psi$ (body)")
    swing.set_ylabel("angle (deg)")
    rate.plot(time, np.rad2deg(result["psi_dot"]), color="tab:green", label=r"$\dot\psi$")
    rate.set_ylabel(r"$\dot\psi$ (deg/s)")
    arms.plot(time, np.rad2deg(result["alpha1"]), label=r"$\alpha_1$ (arm 1)")
    arms.plot(time, np.rad2deg(result["alpha2"]), label=r"$\alpha_2$ (arm 2)", linestyle="--")
    arms.set_ylabel("opening angle (deg)")
    arms.set_xlabel("time (s)")
    for axis in axes:
        mark_impacts(axis, result)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8)
    initial = result.initial
    figure.suptitle(
        f"SIRO unfolding: {result.arms} arms, {result.model} model, {result.robot.contact.model} stops, "
        f"$\\theta_0$ = {np.rad2deg(initial.theta):.2f} deg, $\\psi_0$ = {np.rad2deg(initial.psi):.2f} deg\n"
        "vertical lines: impacts on the shoulder (solid) and on the body (dashed)",
        fontsize=10,
    )
    if path is not None:
        with atomic_path(path) as temporary:
            figure.savefig(temporary, dpi=120, format="png")
    return figure
