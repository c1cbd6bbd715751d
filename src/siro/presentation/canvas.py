"""Figures without pyplot: built from :class:`matplotlib.figure.Figure`, written atomically.

A library module never chooses matplotlib's backend (a notebook keeps its own) and
never leaves figures behind in pyplot's registry: every figure that goes to a file is
a plain ``Figure``, which renders through the Agg canvas it creates for itself.
"""

from __future__ import annotations

import os
from typing import Any

from matplotlib.figure import Figure

from siro._files import atomic_path

__all__ = ["subplots", "write_png"]


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **kwargs: Any) -> tuple[Figure, Any]:
    """A new constrained-layout figure and its grid of axes, outside pyplot.

    Parameters
    ----------
    nrows, ncols : int
        The grid.
    figsize : (float, float)
        Width and height, in.
    **kwargs
        Passed to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ``subplot_kw``, ...).

    Returns
    -------
    (Figure, Axes or ndarray of Axes)
    """
    figure = Figure(figsize=figsize, layout="constrained")
    return figure, figure.subplots(nrows, ncols, **kwargs)


def write_png(figure: Figure, path: str | os.PathLike[str], *, dpi: float = 120) -> None:
    """Write ``figure`` to ``path`` as PNG through a temporary file and a rename."""
    with atomic_path(path) as temporary:
        figure.savefig(temporary, dpi=dpi, format="png")
