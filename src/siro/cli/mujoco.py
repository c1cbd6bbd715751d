"""Commands of the 3-D MuJoCo engine: ``siro render`` and the body of ``siro simulate --engine mujoco``.

:func:`register` adds ``render`` to a typer app; :func:`simulate_mujoco_files` is what
``siro simulate --engine mujoco`` calls (options in the CLI's units, degrees). Both
exit with code 2 and one line naming the field, the value and the rule on bad input,
and write nothing then.
"""

from __future__ import annotations

import math
import os
import pathlib
from typing import Annotated

import typer

from siro.cli.common import fail

def simulate_mujoco_files(
    robot_path: pathlib.Path | None,
    out: pathlib.Path,
    *,
    theta0: float,
    psi0: float,
    theta_rate0: float = 0.0,
    psi_rate0: float = 0.0,
    alpha0: float | None = None,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    planar_equivalent: bool = False,
    silo_path: pathlib.Path | None = None,
):
    """Load a robot with its 3-D sections, run MuJoCo, write ``out``, ``FILE.events.json`` and ``FILE.3d.nc``.

    Parameters
    ----------
    robot_path : pathlib.Path or None
        Robot file (planar sections plus optional 3-D ones); ``None``: the default robot.
    out : pathlib.Path
        ``.csv``, ``.nc`` or ``.parquet``, the planar engine's columns.
    theta0, psi0 : float
        Initial cable angle and top-platform tilt in the swing plane, deg.
    theta_rate0, psi_rate0 : float
        Their rates, deg/s.
    alpha0 : float, optional
        Initial opening angle of every arm, deg (default: the release angle).
    duration, sample_rate : float
        s and Hz.
    planar_equivalent : bool
        Run the planar-equivalent model (one platform, two arms, in the plane)
        instead of the full robot.
    silo_path : pathlib.Path or None
        Silo description (TOML) whose wall the full robot may touch; ``None``: the
        built-in default silo.

    Returns
    -------
    siro.engines.mujoco.MujocoRun
        What was written. Raises :class:`typer.Exit` (code 2) on bad input.
    """
    from siro.description import DescriptionError
    from siro.description.robot3d import load_robot3d
    from siro.description.silo import load_silo
    from siro.engines.mujoco import simulate_mujoco, write_run
    from siro.simulation.result import SUFFIXES

    if out.suffix.lower() not in SUFFIXES:
        fail(f"out = {str(out)!r}: the extension must be one of {', '.join(SUFFIXES)}")
    try:
        robot, body = load_robot3d(robot_path)
        silo = load_silo(silo_path)
        run = simulate_mujoco(
            robot, None if planar_equivalent else body, theta0=math.radians(theta0), psi0=math.radians(psi0),
            theta_rate0=math.radians(theta_rate0), psi_rate0=math.radians(psi_rate0),
            alpha0=None if alpha0 is None else math.radians(alpha0), duration=duration, sample_rate=sample_rate,
            silo=silo)
    except (DescriptionError, ValueError) as error:
        fail(str(error))
    events_path, state_path = write_run(run, out)
    typer.echo(f"wrote {out} ({len(run.result.time)} rows), {events_path} ({len(run.result.events)} events) "
               f"and {state_path}")
    return run


def register(app: typer.Typer) -> None:
    """Add ``render`` to ``app``."""

    @app.command()
    def render(
        result3d: Annotated[pathlib.Path, typer.Argument(metavar="RESULT3D",
                                                         help="FILE.3d.nc written by simulate --engine mujoco.")],
        out: Annotated[pathlib.Path, typer.Option("--out", help="FILE.mp4 (the motion) or FILE.png (a still).")] = ...,
        time: Annotated[float | None, typer.Option(
            help="Instant of a PNG still, s [default: the end of the run].", show_default=False)] = None,
        fps: Annotated[float, typer.Option(help="Frames per second of the video.")] = 30.0,
        width: Annotated[int, typer.Option(help="Image width, pixels.")] = 640,
        height: Annotated[int, typer.Option(help="Image height, pixels.")] = 480,
    ) -> None:
        """Render the 3-D motion offscreen with MuJoCo, the silo wall cut away."""
        if out.suffix.lower() not in (".mp4", ".png"):
            fail(f"out = {str(out)!r}: the extension must be .mp4 or .png")
        try:
            from siro.engines.mujoco.render import render as draw

            frames = draw(result3d, out, fps=fps, width=width, height=height, time=time)
        except ValueError as error:
            fail(str(error))
        except Exception as error:  # an OpenGL context that cannot be created is reported, not dumped
            if "gl" not in type(error).__name__.lower() and "GL" not in str(error):
                raise
            fail(f"MUJOCO_GL = {os.environ['MUJOCO_GL']!r}: no offscreen OpenGL context ({error}); "
                  "install libegl1 libegl-mesa0 libgl1-mesa-dri (egl) or libosmesa6 (MUJOCO_GL=osmesa)", code=1)
        typer.echo(f"wrote {out} ({frames} frame{'s' if frames != 1 else ''})")
