"""Operation in a silo: deployment, holding on the wall, the crawling gait, cleaning coverage.

Each module does one part, on the robot and silo descriptions; none needs MuJoCo:

* :mod:`~siro.studies.operation.layout` what operation reads from the robot descriptions;
* :mod:`~siro.studies.operation.deployment` through the hole and to the axis;
* :mod:`~siro.studies.operation.opening` the arms opening in the planar engine with the silo's wall;
* :mod:`~siro.studies.operation.holding` the push force that lets friction carry the robot;
* :mod:`~siro.studies.operation.gait` the crawling gait as a timed state machine with its invariants;
* :mod:`~siro.studies.operation.schedule` the working range and the stops of each pass;
* :mod:`~siro.studies.operation.coverage` the unrolled-wall map of what the jet cleans;
* :mod:`~siro.studies.operation.plan` all of it with a verdict per check (``siro plan``).

SI units and radians throughout.
"""

from siro.studies.operation.plan import Check, Plan, PlanSettings, make_plan

__all__ = ["Check", "Plan", "PlanSettings", "make_plan"]
