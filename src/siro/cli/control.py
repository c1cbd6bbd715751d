"""``siro control [ROBOT.toml] --strategy NAME|all --theta0 DEG --out DIR``: the strategies that calm the
swing, compared on the same scenarios, as a self-contained report with the designed controllers."""

from __future__ import annotations

import math
import time
from typing import Annotated

import typer

from siro.cli.common import (
    ForceOption,
    ReportFolder,
    RobotArgument,
    SiloOption,
    WorkersOption,
    claim_folder,
    fail,
    load_robot,
    load_silo,
    progress_bars,
    workers_or_all,
)


def command(
    robot: RobotArgument = None,
    out: ReportFolder = ...,
    strategy: Annotated[str, typer.Option(
        "--strategy", help="A strategy of siro.control.strategies by name (docs/control.md lists them; an unknown "
                           "name is refused with the list), or all; the passive baseline always runs too.")] = "all",
    theta0: Annotated[float, typer.Option(
        "--theta0", help="Initial cable swing of the goal, the time plots and the controllers written, deg "
                         "(the scenarios 0.5, 2.5 and 6 deg are run as well).")] = 2.5,
    silo: SiloOption = None,
    workers: WorkersOption = None,
    quick: Annotated[bool, typer.Option(
        "--quick", help="Three strategies, one scenario, three robustness cases (a check, not a study).")] = False,
    force: ForceOption = False,
) -> None:
    """Compare the strategies that stabilise the swing and write report.html, report.md, data and controllers.

    Every controller is designed on the robot given and run in the silo from psi0 = 0 with
    independent arms; the robustness cases change one parameter of the robot or the law
    at a time while the controller keeps its nominal design.
    """
    # before the study and its heavy imports: a refused folder costs nothing
    claim_folder(out, inputs=[robot, silo], force=force)
    if not (math.isfinite(theta0) and 0.0 <= theta0 < 90.0):
        fail(f"theta0 = {theta0!r}: must lie in [0, 90) deg")

    from siro._files import OutputError
    from siro.control.strategies import STRATEGIES
    from siro.studies.control.report import write_report
    from siro.studies.control.study import ControlSettings, quick_settings, run_study

    if strategy != "all" and strategy not in STRATEGIES:
        fail(f"strategy = {strategy!r}: must be one of {', '.join(STRATEGIES)} or all")
    description = load_robot(robot)
    where = load_silo(silo)
    from siro.cli.plan import check_start

    check_start(description, where, theta0)
    chosen = {} if strategy == "all" else {"strategies": (strategy,)}
    options = dict(focus=math.radians(theta0), workers=workers_or_all(workers), **chosen)
    settings = quick_settings(**options) if quick else ControlSettings(**options)
    started = time.perf_counter()
    with progress_bars() as progress:
        study = run_study(description, settings, silo=where, progress=progress)
        stages: list[str] = []

        def next_stage(stage: str) -> None:
            if stages:
                progress(stages[-1], 1, 1)
            stages.append(stage)
            progress(stage, 0, 1)

        try:
            report = write_report(study, out, force=force, progress=next_stage)
        except OutputError as error:  # checked again when written: the folder may have changed meanwhile
            fail(str(error))
        progress(stages[-1], 1, 1)
    best = study.best()
    verdict = study.verdict(best)
    typer.echo(f"best: {best} ({'meets' if all(c.passed for c in verdict) else 'does not meet'} the goal: "
               + "; ".join(f"{c.name} {'yes' if c.passed else 'no'}" for c in verdict) + ")")
    typer.echo(f"{study.timings['runs']:.0f} runs in {study.timings['simulation']:.1f} s on {settings.workers} "
               f"worker(s); wrote {report} (and report.md, figures/, data/, controllers/) in "
               f"{time.perf_counter() - started:.0f} s")
