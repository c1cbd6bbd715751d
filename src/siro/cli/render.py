"""``siro render RESULT3D --out FILE.mp4``: the 3-D motion rendered offscreen by MuJoCo, the wall cut away."""

from __future__ import annotations

import functools
import os
import pathlib
from typing import Annotated

import typer

from siro.cli.common import FpsOption, claim_files, fail, out_option, progress_bars


def command(
    result3d: Annotated[pathlib.Path, typer.Argument(
        metavar="RESULT3D", help="FILE.3d.nc written by simulate --engine mujoco.")],
    out: Annotated[pathlib.Path, out_option("FILE.mp4 (the motion) or FILE.png (a still).")],
    time: Annotated[float | None, typer.Option(
        help="Instant of a PNG still, s [default: the end of the run].", show_default=False)] = None,
    fps: FpsOption = 30.0,
    width: Annotated[int, typer.Option(help="Image width, pixels.")] = 640,
    height: Annotated[int, typer.Option(help="Image height, pixels.")] = 480,
) -> None:
    """Render the 3-D motion offscreen with MuJoCo, the silo wall cut away."""
    # before importing mujoco and rendering, which takes a minute for a long run
    claim_files(out, inputs=[result3d])
    from siro._video import VideoUnavailable

    try:
        # imported here: importing mujoco picks the OpenGL backend (siro.engines.mujoco sets MUJOCO_GL)
        from siro.engines.mujoco.render import render as draw

        # the renderer checks the extension, size and fps before it reads or writes anything
        with progress_bars() as progress:
            frames = draw(result3d, out, fps=fps, width=width, height=height, time=time,
                          progress=functools.partial(progress, "frames"))
    except (ValueError, VideoUnavailable) as error:
        fail(str(error))
    except Exception as error:  # an OpenGL context that cannot be created is reported, not dumped
        if "gl" not in type(error).__name__.lower() and "GL" not in str(error):
            raise
        fail(f"MUJOCO_GL = {os.environ['MUJOCO_GL']!r}: no offscreen OpenGL context ({error}); "
             "install libegl1 libegl-mesa0 libgl1-mesa-dri (egl) or libosmesa6 (MUJOCO_GL=osmesa)", code=1)
    typer.echo(f"wrote {out} ({frames} frame{'s' if frames != 1 else ''})")
