"""The swing metrics, declared once: name, unit, meaning and column.

Every reader takes the metrics from here: the compiled reduction
(:mod:`siro.simulation.engine.reduction`) writes a row in this order, the batch engine
returns it (:attr:`siro.simulation.batch.BatchResult.metrics`), ``SwingMetrics``
(:mod:`siro.analysis.metrics`) has these fields, and
:meth:`siro.simulation.SimulationResult.summary` reports them under these names.
:func:`metric_values` is the plain-Python computation from a result that the compiled
reduction reproduces bit for bit.

Units: rad, rad/s, s and J; m, m/s and N for the wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Metric:
    """One swing metric.

    Attributes
    ----------
    name : str
        Its name everywhere (a column, a field, a summary key).
    unit : str
        SI unit, ``"1"`` for a count.
    description : str
        What it measures, one sentence.
    """

    name: str
    unit: str
    description: str


#: The metrics in column order.
METRICS: tuple[Metric, ...] = (
    Metric("opening_time_arm1", "s", "First shoulder hit of arm 1 (NaN if it never opens)."),
    Metric("opening_time_arm2", "s", "First shoulder hit of arm 2 (NaN if it never opens)."),
    Metric("opening_time", "s", "The later of the two: the robot is open (0 with fixed arms, NaN if not open)."),
    Metric("peak_theta_after_opening", "rad", "Largest |theta| over the samples from the opening to the end."),
    Metric("peak_psi_after_opening", "rad", "Largest |psi| over the samples from the opening to the end."),
    Metric("peak_psi_during_opening", "rad", "Largest |psi| over the samples before the opening."),
    Metric("psi_dot_before_impact", "rad/s", "psi_dot just before the first shoulder impact (NaN without one)."),
    Metric("psi_dot_after_impact", "rad/s", "psi_dot just after the first shoulder impact (NaN without one)."),
    Metric("largest_psi_dot_jump", "rad/s", "Largest |Delta psi_dot| over all impacts (0 without impacts)."),
    Metric("energy_lost", "J", "Initial minus final energy (impacts and damping)."),
    Metric("final_psi_amplitude", "rad", "Largest |psi| over the samples of the last final_window seconds."),
    Metric("impacts", "1", "Number of stop_hit events."),
    Metric("min_wall_clearance", "m", "Smallest gap between a point of the robot (hook, hinges, arm tips) and the "
           "silo wall, over the samples and the wall events (negative: inside it; NaN in free space)."),
    Metric("first_wall_contact", "s", "Time of the first wall_hit (NaN if the robot never touches the wall)."),
    Metric("peak_wall_impact_speed", "m/s", "Largest speed of a point into the wall at a wall_hit (0 without one)."),
    Metric("peak_wall_force", "N", "Largest normal force of the wall on a point resting or pressed on it "
           "(0 without one; a rigid impact's impulse is not a force)."),
    Metric("wall_contacts", "1", "Number of wall_hit events."),
)
METRIC_NAMES: tuple[str, ...] = tuple(metric.name for metric in METRICS)
#: The metrics of the robot against the silo wall (every engine with a wall reports them).
WALL_METRIC_NAMES: tuple[str, ...] = ("min_wall_clearance", "first_wall_contact", "peak_wall_impact_speed",
                                      "peak_wall_force", "wall_contacts")
METRIC_UNITS: dict[str, str] = {metric.name: metric.unit for metric in METRICS}
N_METRICS = len(METRICS)

# Column of each metric, for the compiled code (numba reads module integers as constants).
OPENING_TIME_ARM1 = METRIC_NAMES.index("opening_time_arm1")
OPENING_TIME_ARM2 = METRIC_NAMES.index("opening_time_arm2")
OPENING_TIME = METRIC_NAMES.index("opening_time")
PEAK_THETA_AFTER_OPENING = METRIC_NAMES.index("peak_theta_after_opening")
PEAK_PSI_AFTER_OPENING = METRIC_NAMES.index("peak_psi_after_opening")
PEAK_PSI_DURING_OPENING = METRIC_NAMES.index("peak_psi_during_opening")
PSI_DOT_BEFORE_IMPACT = METRIC_NAMES.index("psi_dot_before_impact")
PSI_DOT_AFTER_IMPACT = METRIC_NAMES.index("psi_dot_after_impact")
LARGEST_PSI_DOT_JUMP = METRIC_NAMES.index("largest_psi_dot_jump")
ENERGY_LOST = METRIC_NAMES.index("energy_lost")
FINAL_PSI_AMPLITUDE = METRIC_NAMES.index("final_psi_amplitude")
IMPACTS = METRIC_NAMES.index("impacts")
MIN_WALL_CLEARANCE = METRIC_NAMES.index("min_wall_clearance")
FIRST_WALL_CONTACT = METRIC_NAMES.index("first_wall_contact")
PEAK_WALL_IMPACT_SPEED = METRIC_NAMES.index("peak_wall_impact_speed")
PEAK_WALL_FORCE = METRIC_NAMES.index("peak_wall_force")
WALL_CONTACTS = METRIC_NAMES.index("wall_contacts")

#: Length of the closing window of ``final_psi_amplitude`` unless told, s.
FINAL_WINDOW = 2.0


def _nan_if_none(value: float | None) -> float:
    return math.nan if value is None else float(value)


def metric_values(result: Any, *, final_window: float = FINAL_WINDOW) -> dict[str, float]:
    """The metrics of a :class:`~siro.simulation.SimulationResult`, keyed by :data:`METRIC_NAMES`.

    Parameters
    ----------
    result : SimulationResult
    final_window : float
        Length of the closing window for ``final_psi_amplitude``, s.

    Returns
    -------
    dict
        Floats in the units of :data:`METRIC_UNITS` (``impacts`` an int); NaN where a
        metric does not exist for the run (see each :class:`Metric`).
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
    wall_hits = [e for e in result.events if e.kind == "wall_hit"]
    return {
        "opening_time_arm1": _nan_if_none(openings[1]),
        "opening_time_arm2": _nan_if_none(openings[2]),
        "opening_time": opened_at,
        "peak_theta_after_opening": float(np.abs(theta[after]).max()) if after.any() else math.nan,
        "peak_psi_after_opening": float(np.abs(psi[after]).max()) if after.any() else math.nan,
        "peak_psi_during_opening": float(np.abs(psi[before]).max()) if before.any() else 0.0,
        "psi_dot_before_impact": shoulder[0].state_before["psi_dot"] if shoulder else math.nan,
        "psi_dot_after_impact": shoulder[0].state_after["psi_dot"] if shoulder else math.nan,
        "largest_psi_dot_jump": max(jumps, default=0.0),
        "energy_lost": float(result.energy[0] - result.energy[-1]),
        "final_psi_amplitude": float(np.abs(psi[closing]).max()),
        "impacts": len(hits),
        "min_wall_clearance": _min_clearance(result),
        "first_wall_contact": wall_hits[0].time if wall_hits else math.nan,
        "peak_wall_impact_speed": max((e.normal_speed for e in wall_hits), default=0.0),
        "peak_wall_force": max((e.peak_force for e in wall_hits), default=0.0),
        "wall_contacts": len(wall_hits),
    }


def _min_clearance(result: Any) -> float:
    """``min_wall_clearance`` of a result: the compiled gaps of its samples and wall events."""
    if result.silo is None:
        return math.nan
    # local: the compiled engine imports this module for its constants
    from siro.model.parameters import parameter_vector
    from siro.simulation.engine.wall import smallest_gaps

    right, left = result.silo.wall_distances()
    p = parameter_vector(result.robot)
    touching = [e for e in result.events if e.point is not None]
    events = np.array([list(e.state_before.values()) for e in touching]).reshape(-1, 8)
    times = np.array([e.time for e in touching])
    # a trolley moves the hanging point, and the walls with it relative to the robot
    if result.actuation is None:
        shifts, event_shifts = np.zeros(len(result.time)), np.zeros(len(times))
    else:
        shifts, event_shifts = result.actuation.hanging_point(result.time), result.actuation.hanging_point(times)
    return float(min(smallest_gaps(result.states, p, right, left, shifts).min(initial=math.inf),
                     smallest_gaps(events, p, right, left, event_shifts).min(initial=math.inf)))
