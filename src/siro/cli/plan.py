"""``siro plan [ROBOT.toml] --silo SILO.toml --out DIR``: deployment, holding, crawling and cleaning, with a report.

The command parses, calls :func:`siro.studies.operation.plan.make_plan` and
:func:`siro.studies.operation.report.write_report`, and prints a verdict per check.
Bad input (a description or an option) is one line ``error: ...`` on stderr and exit
code 2, with nothing written; failed checks are results, not errors. The silo came
first and positional before the robot-first order of every other command: that old
form is refused with one line saying what to use.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated

import typer

from siro.cli.common import (
    ForceOption,
    ReportFolder,
    RobotArgument,
    SiloOption,
    claim_folder,
    fail,
    load_robot3d,
    load_silo,
)

if TYPE_CHECKING:
    from siro.description import Robot
    from siro.description.silo import Silo

#: app.py registers the command with these: a second file lands in ``context.args``, so
#: that the old form ``siro plan SILO ROBOT`` gets its own one-line error, not click's usage.
CONTEXT_SETTINGS = {"allow_extra_args": True}


def command(
    context: typer.Context,
    robot: RobotArgument = None,
    silo: SiloOption = None,
    out: ReportFolder = ...,
    safety_factor: Annotated[float, typer.Option(
        "--safety-factor", help="Safety factor on the friction that holds the robot.")] = 2.0,
    theta0: Annotated[float, typer.Option(
        "--theta0", help="Initial cable swing when the arms are released, deg.")] = 0.5,
    coverage_target: Annotated[float, typer.Option(
        "--coverage-target", help="Share of the wall the cleaning must reach, in (0, 1].")] = 0.9,
    force: ForceOption = False,
) -> None:
    """Check deployment, holding and crawling of a robot in a silo; plan its cleaning; write report.html.

    The robot file may carry [operation] and 3-D sections.
    """
    if context.args:
        fail(f"plan takes [ROBOT.toml] then --silo SILO.toml; got two files: {' '.join(map(str, [robot, *context.args]))}")
    # before the plan and its heavy imports: `--out my` beside my/robot.toml once deleted the inputs
    claim_folder(out, inputs=[robot, silo], force=force)

    from siro._files import OutputError
    from siro.studies.operation.plan import PlanSettings, make_plan
    from siro.studies.operation.report import quantity, write_report

    try:
        settings = PlanSettings(safety_factor=safety_factor, theta0=math.radians(theta0),
                                coverage_target=coverage_target)
    except ValueError as error:
        fail(str(error))
    silo_description = load_silo(silo)
    planar, body = load_robot3d(robot)
    check_start(planar, silo_description, theta0)
    result = make_plan(silo_description, planar, body, settings)
    try:
        report = write_report(result, out, force=force)
    except OutputError as error:  # checked again when written: the folder may have changed meanwhile
        fail(str(error))
    for check in result.checks:
        verdict = "pass" if check.passed else "FAIL"
        note = f"; {check.advice}" if check.advice else ""
        typer.echo(f"{verdict}  {check.name}: margin {quantity(check.margin, check.unit)}{note}")
    cover = result.coverage
    typer.echo(f"push force per ball screw {result.holding.push_force:.0f} N of "
               f"{result.holding.available_force:.0f} N; crawling {result.travel_time['down'] / 60:.1f} min down, "
               f"{result.travel_time['up'] / 60:.1f} min up; {cover.fraction:.1%} of the wall cleaned in "
               f"{len(cover.stops)} pass(es); the whole job {result.cleaning_time / 60:.1f} min")
    typer.echo(f"wrote {report} (and report.md, plan.json, figures/)")


def check_start(robot: Robot, silo: Silo, theta0: float) -> None:
    """:func:`fail` on an initial swing (deg) that starts the robot outside the silo, before any work."""
    from siro.simulation.simulate import prepare_run

    try:
        prepare_run(robot, theta0=math.radians(theta0), silo=silo, duration=1.0)
    except ValueError as error:
        fail(f"theta0 = {theta0:g} deg: {error}")
