"""What one simulation says about the swing: the numbers a designer compares.

All angles in rad, rates in rad/s, times in s, energies in J.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from siro.simulation.result import SimulationResult

METRIC_UNITS: dict[str, str] = {
    "opening_time_arm1": "s",
    "opening_time_arm2": "s",
    "opening_time": "s",
    "peak_theta_after_opening": "rad",
    "peak_psi_after_opening": "rad",
    "peak_psi_during_opening": "rad",
    "psi_dot_before_impact": "rad/s",
    "psi_dot_after_impact": "rad/s",
    "largest_psi_dot_jump": "rad/s",
    "energy_lost": "J",
    "final_psi_amplitude": "rad",
    "impacts": "1",
}


@dataclass(frozen=True)
class SwingMetrics:
    """Summary of one run.

    Attributes
    ----------
    opening_time_arm1, opening_time_arm2 : float
        First shoulder hit of each arm, s (NaN if it never opens).
    opening_time : float
        The later of the two: the robot is open, s (0 with fixed arms).
    peak_theta_after_opening, peak_psi_after_opening : float
        Largest ``|theta|`` and ``|psi|`` from the opening to the end, rad.
    peak_psi_during_opening : float
        Largest ``|psi|`` before the opening, rad.
    psi_dot_before_impact, psi_dot_after_impact : float
        ``psi_dot`` across the first shoulder impact, rad/s (NaN without one).
    largest_psi_dot_jump : float
        Largest ``|Delta psi_dot|`` over all impacts, rad/s (0 without impacts).
    energy_lost : float
        Initial minus final energy, J (impacts and damping).
    final_psi_amplitude : float
        Largest ``|psi|`` over the last ``final_window`` seconds, rad.
    impacts : int
        Number of ``stop_hit`` events.
    """

    opening_time_arm1: float
    opening_time_arm2: float
    opening_time: float
    peak_theta_after_opening: float
    peak_psi_after_opening: float
    peak_psi_during_opening: float
    psi_dot_before_impact: float
    psi_dot_after_impact: float
    largest_psi_dot_jump: float
    energy_lost: float
    final_psi_amplitude: float
    impacts: int

    def as_dict(self) -> dict[str, float]:
        """Plain mapping, for tables and datasets."""
        return asdict(self)


def _nan_if_none(value: float | None) -> float:
    return math.nan if value is None else float(value)


def swing_metrics(result: SimulationResult, *, final_window: float = 2.0) -> SwingMetrics:
    """Compute :class:`SwingMetrics` of a result.

    Parameters
    ----------
    result : SimulationResult
    final_window : float
        Length of the closing window for ``final_psi_amplitude``, s.
    """
    openings = result.opening_times()
    opened_at = result.opened_at()
    time, theta, psi = result.time, result["theta"], result["psi"]
    after = time >= opened_at  # all False while not open (NaN)
    before = ~after
    hits = [e for e in result.events if e.kind == "stop_hit"]
    shoulder = [e for e in hits if e.stop == "shoulder"]
    jumps = [abs(e.state_after["psi_dot"] - e.state_before["psi_dot"]) for e in hits]
    closing = time >= time[-1] - final_window
    return SwingMetrics(
        opening_time_arm1=_nan_if_none(openings[1]),
        opening_time_arm2=_nan_if_none(openings[2]),
        opening_time=opened_at,
        peak_theta_after_opening=float(np.abs(theta[after]).max()) if after.any() else math.nan,
        peak_psi_after_opening=float(np.abs(psi[after]).max()) if after.any() else math.nan,
        peak_psi_during_opening=float(np.abs(psi[before]).max()) if before.any() else 0.0,
        psi_dot_before_impact=shoulder[0].state_before["psi_dot"] if shoulder else math.nan,
        psi_dot_after_impact=shoulder[0].state_after["psi_dot"] if shoulder else math.nan,
        largest_psi_dot_jump=max(jumps, default=0.0),
        energy_lost=float(result.energy[0] - result.energy[-1]),
        final_psi_amplitude=float(np.abs(psi[closing]).max()),
        impacts=len(hits),
    )
