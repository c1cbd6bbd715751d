"""``siro paper [ROBOT.toml] [--silo SILO.toml] --out DIR``: the paper's dynamic study on a robot in its silo, as a
self-contained report."""

from __future__ import annotations

import dataclasses
import math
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
    silo: SiloOption = None,
    workers: WorkersOption = None,
    tilt_limit: Annotated[float, typer.Option("--tilt-limit", help="Tilt limit for the maps, deg.")] = 5.0,
    quick: Annotated[bool, typer.Option("--quick", help="Coarse grids and short runs (a check, not a study).")] = (
        False),
    force: ForceOption = False,
) -> None:
    """Run the paper's dynamic study on a robot in its silo and write report.html, report.md, figures and data.

    The robot swings in the silo (--silo, default the built-in 4 m silo) for the summary,
    the wall, the sweeps and the maps; the paper's own figures, claims and equations are
    recomputed in free space, as the paper modelled no wall.
    """
    import time

    # before the study, which takes minutes, and before its heavy imports
    claim_folder(out, inputs=[robot, silo], force=force)

    from siro._files import OutputError
    from siro.studies.paper.report import write_report
    from siro.studies.paper.study import StudySettings, quick_settings, run_study

    description = load_robot(robot)
    where = load_silo(silo)
    # StudySettings takes any float: the tilt limit is checked here, where it is in degrees
    if not (math.isfinite(tilt_limit) and 0 < tilt_limit < 90):
        fail(f"tilt_limit = {tilt_limit!r}: must be between 0 and 90 deg")
    settings = dataclasses.replace(quick_settings() if quick else StudySettings(),
                                   tilt_limit=math.radians(tilt_limit), workers=workers_or_all(workers))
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
            report = write_report(study, out, elapsed=time.perf_counter() - started, progress=next_stage,
                                  force=force)
        except OutputError as error:  # checked again when written: the folder may have changed meanwhile
            fail(str(error))
        progress(stages[-1], 1, 1)
    typer.echo(f"wrote {report} (and report.md, figures/, data/) in {time.perf_counter() - started:.0f} s")
