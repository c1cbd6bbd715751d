"""Designs as the engine runs them: a :class:`~siro.simulation.sampled_law.SampledLaw` from a design.

The engine's law has fixed columns (:data:`~siro.simulation.sampled_law.STATE_NAMES`)
and rows (:data:`~siro.simulation.sampled_law.INPUT_NAMES`); a design's gains name
their own states and inputs (:class:`~siro.control.feedback.ScheduledGain`). This
module places one in the other, once.
"""

from __future__ import annotations

import numpy as np

from siro.control.feedback import ScheduledGain
from siro.simulation.sampled_law import INPUT_NAMES, STATE_NAMES, SampledLaw

__all__ = ["feedback_law"]

#: A plant's state name -> the engine's column (an arm's angle is its error from the reference).
_COLUMN = {"theta": "theta", "psi": "psi", "alpha1": "alpha1_error", "alpha2": "alpha2_error", "x_p": "x_p"}


def _column(state: str) -> int:
    rate = state.endswith("_dot")
    base = _COLUMN[state[:-4] if rate else state]
    return STATE_NAMES.index(base.replace("_error", "_dot_error") if rate and "_error" in base
                             else (f"{base}_dot" if rate else base))


def feedback_law(schedule: ScheduledGain, *, reference: np.ndarray | None = None, period: float = 0.01,
                 name: str = "LQR", **options) -> SampledLaw:
    """The engine's law of a gain schedule, with an optional reference opening.

    Parameters
    ----------
    schedule : ScheduledGain
        The design (:func:`siro.control.feedback.design_lqr`).
    reference : ndarray, shape (r, 3), optional
        Rows ``(t, alpha_ref, alpha_ref')`` the arms follow.
    period : float
        Sampling period, s.
    name : str
        For reports.
    **options
        The other fields of :class:`SampledLaw` (``lag``, ``delay``, ``noise``, ...).

    Returns
    -------
    SampledLaw
    """
    k = len(schedule.alphas)
    gains = np.zeros((k, len(INPUT_NAMES), len(STATE_NAMES)))
    rows = [INPUT_NAMES.index(name) for name in schedule.inputs]
    columns = [_column(state) for state in schedule.states]
    gains[np.ix_(range(k), rows, columns)] = schedule.gains
    return SampledLaw(alphas=schedule.alphas, gains=gains, holding=schedule.holding_torques, reference=reference,
                      period=period, name=name, **options)
