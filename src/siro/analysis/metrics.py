"""What one simulation says about the swing: the numbers a designer compares.

The metrics are declared once, in :mod:`siro.simulation.metric_layout` (names, units,
meanings and column order); :class:`SwingMetrics` has one field per metric, in that
order, and is checked against the declaration when this module is imported.

All angles in rad, rates in rad/s, times in s, energies in J; the wall's
clearance in m, speeds in m/s, forces in N.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from siro.simulation.metric_layout import (
    FINAL_WINDOW,
    METRIC_NAMES,
    METRIC_UNITS,
    METRICS,
    metric_values,
)
from siro.simulation.result import SimulationResult

__all__ = ["METRIC_NAMES", "METRIC_UNITS", "SwingMetrics", "swing_metrics"]


@dataclass(frozen=True)
class SwingMetrics:
    """Summary of one run (the attributes are listed below, from the declaration)."""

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
    min_wall_clearance: float
    first_wall_contact: float
    peak_wall_impact_speed: float
    peak_wall_force: float
    wall_contacts: int

    def as_dict(self) -> dict[str, float]:
        """Plain mapping, for tables and datasets."""
        return asdict(self)


def _check_against_layout() -> None:
    """The fields are typed out for readers and type checkers; the layout rules."""
    names = tuple(field.name for field in fields(SwingMetrics))
    if names != METRIC_NAMES:
        raise ImportError(f"SwingMetrics fields {names} differ from siro.simulation.metric_layout {METRIC_NAMES}")


_check_against_layout()
SwingMetrics.__doc__ = "Summary of one run.\n\nAttributes\n----------\n" + "".join(
    f"{metric.name} : {'int' if metric.unit == '1' else 'float'}\n    {metric.description} [{metric.unit}]\n"
    for metric in METRICS)


def swing_metrics(result: SimulationResult, *, final_window: float = FINAL_WINDOW) -> SwingMetrics:
    """Compute :class:`SwingMetrics` of a result.

    Parameters
    ----------
    result : SimulationResult
    final_window : float
        Length of the closing window for ``final_psi_amplitude``, s.
    """
    return SwingMetrics(**metric_values(result, final_window=final_window))
