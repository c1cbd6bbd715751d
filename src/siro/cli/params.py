"""``siro params [ROBOT.toml]``: the resolved robot and its mass properties against the opening angle."""

from __future__ import annotations

import math
from typing import Annotated

import typer

from siro.cli.common import RobotArgument, fail, load_robot

#: Most rows of the mass-properties table: a step finer than the opening / MAX_ROWS is refused.
MAX_ROWS = 1000


def command(
    robot: RobotArgument = None,
    *,
    step: Annotated[float, typer.Option(help="Opening-angle step of the table, deg.")] = 10.0,
    toml: Annotated[bool, typer.Option(
        "--toml", help="Print only the complete robot file (TOML), e.g. siro params --toml > my_robot.toml.")] = False,
) -> None:
    """Print the resolved robot description and its mass properties against the opening angle."""
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from siro.description import mass_properties as mp

    description = load_robot(robot)
    if toml:
        # plain text, not rich: a console would wrap long lines and the file must read back
        typer.echo(description.to_toml(), nl=False)
        return
    opening = math.degrees(description.arms.stop_angle - description.arms.fold_angle)
    if not (math.isfinite(step) and step > 0):
        fail(f"step = {step!r}: must be a positive number of degrees")
    if opening / step > MAX_ROWS:
        fail(f"step = {step!r} deg: must give at most {MAX_ROWS} rows over the {opening:g} deg opening "
             f"(step >= {opening / MAX_ROWS:g} deg)")
    console = Console()
    console.print(description.to_toml(), markup=False, highlight=False)
    arms = description.arms
    alphas = np.append(np.arange(arms.fold_angle, arms.stop_angle, math.radians(step)), arms.stop_angle)
    console.print(f"body mass (platform + arms) = {mp.body_mass(description):.6g} kg;"
                  f" total with hook = {mp.total_mass(description):.6g} kg")
    table = Table(title="Mass properties with both arms at the opening angle alpha (paper eqs 1-5, corrected)")
    for heading in ("alpha (deg)", "CM up (m)", "r(alpha) (m)", "I_CM (kg m^2)", "I_hook (kg m^2)",
                    "paper eq 5 (kg m^2)"):
        table.add_column(heading, justify="right")
    for alpha in alphas:
        _, up = mp.centre_of_mass(description, alpha, alpha)
        table.add_row(
            f"{math.degrees(alpha):.1f}", f"{up:.4f}", f"{mp.hook_to_centre_of_mass(description, alpha):.4f}",
            f"{mp.inertia_about_centre_of_mass(description, alpha, alpha):.4f}",
            f"{mp.inertia_about_hook(description, alpha, alpha):.4f}",
            f"{mp.paper_inertia_eq5(description, alpha):.4f}",
        )
    console.print(table)
    crossing = mp.sign_change_angle(description)
    if crossing is None:
        console.print("r(alpha) keeps its sign between fold and stop: the body stays a "
                      + ("hanging" if mp.hook_to_centre_of_mass(description, arms.fold_angle) > 0 else "inverted")
                      + " pendulum throughout the opening.")
    else:
        console.print(f"r(alpha) changes sign at alpha = {math.degrees(crossing):.3f} deg: the body's centre of "
                      "mass passes the hook (inverted pendulum on one side, hanging on the other).")
