"""The ``siro`` command line: thin commands over the layers below.

Angles are in degrees here (the user's boundary) and radians everywhere beneath.
Bad input exits with code 2 and one line naming the field, the value and the rule;
nothing is written in that case.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
import sys
from enum import Enum
from typing import Annotated, Optional

import typer

from siro.cli.common import fail, progress_bars
from siro.cli import mujoco as mujoco_commands
from siro.cli import plan as plan_commands
from siro.cli import sweep as sweep_commands

app = typer.Typer(
    add_completion=False,
    # plain help text: rich markup would swallow "[default: ...]" and "[operation]"
    rich_markup_mode=None,
    no_args_is_help=True,
    help="siro: model, simulate and analyse SIRO, the suspended silo-cleaning robot.",
)

RobotArgument = Annotated[
    Optional[pathlib.Path],
    typer.Argument(help="Robot description (TOML); the built-in default robot if omitted.",
                   show_default=False),
]


class ArmMode(str, Enum):
    independent = "independent"
    symmetric = "symmetric"
    fixed = "fixed"


class ModelChoice(str, Enum):
    rigid_body = "rigid-body"
    paper = "paper"


class Engine(str, Enum):
    planar = "planar"
    mujoco = "mujoco"
    mujoco_planar = "mujoco-planar"


def _load(robot_path: pathlib.Path | None):
    from siro.description import DescriptionError, load_robot

    try:
        return load_robot(robot_path)
    except DescriptionError as error:
        fail(str(error))


@app.command()
def params(robot: RobotArgument = None, step: Annotated[float, typer.Option(
        help="Opening-angle step of the table, deg.")] = 10.0) -> None:
    """Print the resolved robot description and its mass properties against the opening angle."""
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from siro.description import mass_properties as mp

    description = _load(robot)
    if not (math.isfinite(step) and step > 0):
        fail(f"step = {step!r}: must be a positive number of degrees")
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


@app.command()
def simulate(
    robot: RobotArgument = None,
    theta0: Annotated[float, typer.Option("--theta0", help="Initial cable angle, deg.")] = ...,
    psi0: Annotated[float, typer.Option("--psi0", help="Initial body tilt, deg.")] = ...,
    out: Annotated[pathlib.Path, typer.Option("--out", help="Output file: .csv, .nc or .parquet.")] = ...,
    theta_rate0: Annotated[float, typer.Option("--theta-rate0", help="Initial cable rate, deg/s.")] = 0.0,
    psi_rate0: Annotated[float, typer.Option("--psi-rate0", help="Initial body rate, deg/s.")] = 0.0,
    alpha0: Annotated[Optional[float], typer.Option(
        "--alpha0", help="Initial opening angle, deg [default: the release angle].", show_default=False)] = None,
    arms: Annotated[ArmMode, typer.Option(help="Arm kinematics.")] = ArmMode.independent,
    model: Annotated[ModelChoice, typer.Option(help="Rigid-body model or the paper's eq (6).")] = (
        ModelChoice.rigid_body),
    duration: Annotated[float, typer.Option(help="Simulated time, s.")] = 10.0,
    sample_rate: Annotated[float, typer.Option(help="Output rate, Hz.")] = 1000.0,
    rtol: Annotated[float, typer.Option(help="Relative tolerance of the integrator.")] = 1e-10,
    engine: Annotated[Engine, typer.Option(
        help="planar: siro's hybrid engine; mujoco: the 3-D robot in MuJoCo (also writes FILE.3d.nc); "
             "mujoco-planar: MuJoCo's planar-equivalent model.")] = Engine.planar,
    silo: Annotated[Optional[pathlib.Path], typer.Option(
        help="Silo description (TOML) for --engine mujoco [default: the built-in silo].",
        show_default=False)] = None,
) -> None:
    """Simulate the unfolding and write the state table plus FILE.events.json."""
    from siro.simulation import SimulationError, SolverSettings
    from siro.simulation import simulate as run
    from siro.simulation.result import SUFFIXES

    if out.suffix.lower() not in SUFFIXES:
        fail(f"out = {str(out)!r}: the extension must be one of {', '.join(SUFFIXES)}")
    if silo is not None and engine is not Engine.mujoco:
        fail(f"silo = {str(silo)!r}: only --engine mujoco models the silo wall")
    if engine is not Engine.planar:
        if arms is not ArmMode.independent or model is not ModelChoice.rigid_body:
            fail(f"engine = {engine.value!r}: MuJoCo runs independent arms with the rigid-body model only")
        mujoco_run = mujoco_commands.simulate_mujoco_files(
            robot, out, theta0=theta0, psi0=psi0, theta_rate0=theta_rate0, psi_rate0=psi_rate0, alpha0=alpha0,
            duration=duration, sample_rate=sample_rate, planar_equivalent=engine is Engine.mujoco_planar,
            silo_path=silo)
        _print_summary(mujoco_run.result.summary())
        return
    description = _load(robot)
    arms_spec = description.arms
    if alpha0 is not None and not (math.degrees(arms_spec.fold_angle) <= alpha0 <= math.degrees(arms_spec.stop_angle)):
        fail(f"alpha0 = {alpha0!r} deg: must lie in [fold_angle, stop_angle] = "
             f"[{math.degrees(arms_spec.fold_angle):g}, {math.degrees(arms_spec.stop_angle):g}] deg")
    try:
        solver = SolverSettings(rtol=rtol, atol=min(1e-12, rtol * 1e-2))
        result = run(
            description, theta0=math.radians(theta0), psi0=math.radians(psi0),
            theta_rate0=math.radians(theta_rate0), psi_rate0=math.radians(psi_rate0),
            alpha0=None if alpha0 is None else math.radians(alpha0), arms=arms.value, model=model.value,
            duration=duration, sample_rate=sample_rate, solver=solver,
        )
    except SimulationError as error:
        fail(str(error), code=1)
    except ValueError as error:
        fail(str(error))
    events_path = result.write(out)
    _print_summary(result.summary())
    typer.echo(f"wrote {out} ({len(result.time)} rows) and {events_path} ({len(result.events)} events)")


def _print_summary(summary: dict) -> None:
    for arm, time in summary["opening_time"].items():
        typer.echo(f"{arm} opening time: " + ("did not reach the shoulder" if time is None else f"{time:.4f} s"))
    for impact in summary["impacts"]:
        typer.echo(
            f"impact t = {impact['time']:.4f} s, arm {impact['arm']} on the {impact['stop']}: psi_dot "
            f"{math.degrees(impact['psi_dot_before']):.3f} -> {math.degrees(impact['psi_dot_after']):.3f} deg/s, "
            f"energy lost {impact['energy_lost']:.4g} J"
        )
    for name in ("theta", "psi"):
        value = summary[f"max_abs_{name}_after_opening"]
        text = "n/a (the arms did not open)" if value is None else f"{math.degrees(value):.3f} deg"
        typer.echo(f"max |{name}| after opening: {text}")


@app.command()
def plot(
    result_path: Annotated[pathlib.Path, typer.Argument(metavar="FILE", help="A result written by simulate.")],
    out: Annotated[Optional[pathlib.Path], typer.Option(help="PNG file [default: FILE with .png].",
                                                        show_default=False)] = None,
) -> None:
    """Plot theta, psi, psi_dot and the arms against time with the impacts marked (PNG)."""
    from siro.simulation.result import read_result

    target = out if out is not None else result_path.with_suffix(".png")
    if target.suffix.lower() != ".png":
        fail(f"out = {str(target)!r}: the extension must be .png")
    try:
        result = read_result(result_path)
    except ValueError as error:
        fail(str(error))
    result.plot(target)
    typer.echo(f"wrote {target}")


@app.command()
def paper(
    robot: RobotArgument = None,
    out: Annotated[pathlib.Path, typer.Option("--out", help="Report folder (created or replaced).")] = ...,
    workers: Annotated[Optional[int], typer.Option(
        help="Worker processes [default: all cores].", show_default=False)] = None,
    tilt_limit: Annotated[float, typer.Option("--tilt-limit", help="Tilt limit for the maps, deg.")] = 5.0,
    quick: Annotated[bool, typer.Option("--quick", help="Coarse grids and short runs (a check, not a study).")] = (
        False),
) -> None:
    """Run the paper's dynamic study on a robot and write report.html, report.md, figures and data."""
    import time

    from siro.studies.paper.study import StudySettings, quick_settings, run_study
    from siro.studies.paper.report import write_report

    description = _load(robot)
    if not (math.isfinite(tilt_limit) and 0 < tilt_limit < 90):
        fail(f"tilt_limit = {tilt_limit!r}: must be between 0 and 90 deg")
    if workers is not None and workers < 1:
        fail(f"workers = {workers!r}: must be a positive integer")
    settings = quick_settings() if quick else StudySettings()
    changes = {"tilt_limit": math.radians(tilt_limit)}
    if workers is not None:
        changes["workers"] = workers
    settings = dataclasses.replace(settings, **changes)
    started = time.perf_counter()
    with progress_bars() as progress:
        study = run_study(description, settings, progress=progress)
        stages: list[str] = []

        def next_stage(stage: str) -> None:
            if stages:
                progress(stages[-1], 1, 1)
            stages.append(stage)
            progress(stage, 0, 1)

        report = write_report(study, out, elapsed=time.perf_counter() - started, progress=next_stage)
        progress(stages[-1], 1, 1)
    typer.echo(f"wrote {report} (and report.md, figures/, data/) in {time.perf_counter() - started:.0f} s")


@app.command()
def animate(
    result_path: Annotated[pathlib.Path, typer.Argument(metavar="RESULT", help="A result written by simulate.")],
    out: Annotated[pathlib.Path, typer.Option("--out", help="Animation file: .gif or .mp4.")] = ...,
    silo: Annotated[Optional[pathlib.Path], typer.Option(
        help="Silo description (TOML) whose walls are drawn [default: the built-in 4 m silo].",
        show_default=False)] = None,
    fps: Annotated[int, typer.Option(help="Frames per second of the animation.")] = 25,
    speed: Annotated[float, typer.Option(help="Playback speed (0.5 = slow motion).")] = 1.0,
) -> None:
    """Draw a simulation result in 2-D in the silo, with theta and psi beside it."""
    from siro.description import DescriptionError
    from siro.description.silo import load_silo
    from siro.presentation.animation import animate as draw
    from siro.simulation.result import read_result

    if out.suffix.lower() not in (".gif", ".mp4"):
        fail(f"out = {str(out)!r}: the extension must be .gif or .mp4")
    try:
        silo_diameter = load_silo(silo).cylinder.diameter
    except DescriptionError as error:
        fail(str(error))
    for name, value in (("speed", speed), ("fps", fps)):
        if not (math.isfinite(value) and value > 0):
            fail(f"{name} = {value!r}: must be positive")
    try:
        result = read_result(result_path)
        draw(result, out, silo_diameter=silo_diameter, fps=fps, speed=speed)
    except (ValueError, RuntimeError) as error:
        fail(str(error))
    typer.echo(f"wrote {out}")


mujoco_commands.register(app)
sweep_commands.register(app)
plan_commands.register(app)


def main() -> None:  # pragma: no cover - console entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
