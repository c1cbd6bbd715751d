"""``siro plot RESULT``: theta, psi, psi_dot and the arms against time, impacts marked (PNG)."""

from __future__ import annotations

import pathlib
from typing import Annotated

import typer

from siro.cli.common import ResultArgument, check_suffix, claim_files, fail


def command(
    result_path: ResultArgument,
    out: Annotated[pathlib.Path | None, typer.Option(
        "--out", help="PNG file [default: RESULT with .png].", show_default=False)] = None,
) -> None:
    """Plot theta, psi, psi_dot and the arms against time with the impacts marked (PNG)."""
    from siro.simulation.result import read_result

    target = out if out is not None else result_path.with_suffix(".png")
    check_suffix(target, (".png",))
    claim_files(target, inputs=[result_path])
    try:
        result = read_result(result_path)
    except ValueError as error:
        fail(str(error))
    result.plot(target)
    typer.echo(f"wrote {target}")
