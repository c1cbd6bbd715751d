"""Where the robot stops: its working range in the silo and the stops of each cleaning pass.

Heights are those of the top platform's hinges, m above the bottom of the cylinder.
The top platform rises at most until its top face, where the suspension cable holds
it, reaches the pivot on the lifting arm's tip. The bottom platform, a step lower,
goes down until its pads reach the bottom of the cylindrical wall, or its nozzle
(which must keep its standoff from the cylinder) reaches ``z = 0``, or, on a flat
floor, its body touches the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from siro.description.robot import Robot
from siro.description.silo import Silo
from siro.studies.operation.layout import Layout

#: Heights closer than this are the same stop, m.
_SAME = 1e-9


@dataclass(frozen=True)
class WorkingRange:
    """The heights the top platform grips at.

    Attributes
    ----------
    highest, lowest : float
        Top platform's hinges at the highest and lowest stop, m.
    unfolding : float
        Top platform's hinges where the robot opens, on the full cable below the pivot, m.
    """

    highest: float
    lowest: float
    unfolding: float


def working_range(robot: Robot, layout: Layout, silo: Silo, contact_angle: float) -> WorkingRange:
    """The working range of ``layout`` in ``silo`` with the arms at ``contact_angle`` (rad) on the wall.

    Parameters
    ----------
    robot : Robot
        For the cable length of the unfolding.
    layout : Layout
    silo : Silo
    contact_angle : float
        rad.

    Returns
    -------
    WorkingRange
    """
    pivot = silo.cylinder.height - silo.lifting_arm.depth
    # the pad's centre sits (R - b) cot(alpha) above the hinges (below them for alpha > 90 deg)
    pad_rise = (silo.radius - layout.hinge_radius) / math.tan(contact_angle)
    bottom_lowest = max(layout.operation.pad_height / 2.0 - pad_rise, layout.tool_below_hinge)
    if silo.hopper is None:
        bottom_lowest = max(bottom_lowest, layout.body_height - layout.hinge_depth)
    return WorkingRange(highest=pivot - layout.hinge_depth, lowest=bottom_lowest + layout.step,
                        unfolding=pivot - robot.cable.length - layout.hinge_depth)


def passes_needed(band_height: float, step: float) -> int:
    """Passes, each offset by ``step / passes``, whose bands close the gaps between stops a step apart."""
    return max(1, math.ceil(step / band_height - _SAME)) if band_height > 0.0 else 1


def pass_stops(reach: WorkingRange, step: float, passes: int) -> list[list[float]]:
    """The stops of each pass, in the order the robot visits them.

    Pass ``j`` stops every ``step`` from ``highest - j * step / passes`` down to the
    lowest stop; the first pass also stops at the lowest (a shorter last step), so
    it reaches the whole range. Even passes go down, odd ones up.

    Parameters
    ----------
    reach : WorkingRange
    step : float
        m.
    passes : int

    Returns
    -------
    list of list of float
        Top platform heights, m.
    """
    plan = []
    for j in range(passes):
        top = reach.highest - j * step / passes
        count = math.floor((top - reach.lowest) / step + _SAME) + 1 if top >= reach.lowest - _SAME else 0
        stops = [top - k * step for k in range(count)]
        if j == 0 and stops and stops[-1] > reach.lowest + _SAME:
            stops.append(reach.lowest)
        plan.append(stops if j % 2 == 0 else stops[::-1])
    return plan
