"""``siro animate RESULT --out FILE.gif``: a result drawn in 2-D in the silo, with theta and psi beside it."""

from __future__ import annotations

import functools
import math
import pathlib
from typing import Annotated

import typer

from siro.cli.common import (
    FpsOption,
    ResultArgument,
    SiloOption,
    check_suffix,
    claim_files,
    fail,
    load_silo,
    out_option,
    progress_bars,
)

EXTENSIONS = (".gif", ".mp4")


def command(
    result_path: ResultArgument,
    out: Annotated[pathlib.Path, out_option("Animation file: .gif or .mp4.")],
    silo: SiloOption = None,
    fps: FpsOption = 25.0,
    speed: Annotated[float, typer.Option(help="Playback speed (0.5 = slow motion).")] = 1.0,
) -> None:
    """Draw a simulation result in 2-D in its silo, with theta and psi beside it.

    A result that ran in a silo is drawn in that silo, whose wall it met: --silo may
    only repeat it. A free-space result (siro simulate --no-wall) is drawn in --silo,
    or in the built-in 4 m silo.
    """
    from siro.presentation.animation import animate as draw
    from siro.simulation.result import read_result

    # before reading the result; presentation.animation checks it too but names the file "path"
    check_suffix(out, EXTENSIONS)
    claim_files(out, inputs=[result_path, silo])
    # a result that ran in a silo is drawn in it: animation.drawn_silo refuses another
    drawn = None if silo is None else load_silo(silo)
    for name, value in (("speed", speed), ("fps", fps)):
        if not (math.isfinite(value) and value > 0):
            fail(f"{name} = {value!r}: must be positive")
    try:
        result = read_result(result_path)
        with progress_bars() as progress:
            draw(result, out, silo=drawn, fps=fps, speed=speed,
                 progress=functools.partial(progress, "frames"))
    except (ValueError, RuntimeError) as error:
        fail(str(error))
    typer.echo(f"wrote {out}")
