"""The scenarios and the robustness cases of issue 13: what differs from the controller's nominal model.

A :class:`Perturbation` changes one parameter of the robot (the plant) or of the
sampled law (the controller's sensing and actuation) while the controller keeps the
design it got on the nominal robot.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from siro.description import Robot
from siro.simulation.sampled_law import SampledLaw

__all__ = ["DEG", "SCENARIOS", "Perturbation", "robustness_cases"]

DEG = math.pi / 180

#: The initial swings of issue 13, rad.
SCENARIOS: tuple[float, ...] = (0.5 * DEG, 2.5 * DEG, 6.0 * DEG)


@dataclass(frozen=True)
class Perturbation:
    """One robustness case: the plant or the law differs from what the controller was designed for.

    Attributes
    ----------
    name : str
        Short, for tables (``"platform.mass +20%"``).
    robot : tuple of (str, float)
        Robot keys and their values (SI, as :meth:`siro.description.Robot.replace` takes them).
    law : tuple of (str, object)
        Fields of the :class:`~siro.simulation.sampled_law.SampledLaw` changed.
    """

    name: str
    robot: tuple[tuple[str, float], ...] = ()
    law: tuple[tuple[str, Any], ...] = ()

    def plant(self, robot: Robot) -> Robot:
        """The robot the run simulates."""
        return robot.replace(**dict(self.robot)) if self.robot else robot

    def controller(self, law: SampledLaw | None) -> SampledLaw | None:
        """The law the run applies (a passive run has none to change)."""
        return dataclasses.replace(law, **dict(self.law)) if law is not None and self.law else law


def robustness_cases(robot: Robot) -> tuple[Perturbation, ...]:
    """Issue 13's cases, one parameter at a time, about ``robot``'s own values."""
    def scaled(key: str, factor: float) -> Perturbation:
        section, name = key.split(".")
        value = getattr(getattr(robot, section), name)
        # an arm's inertia left out of a file follows its mass: held, so that one thing changes
        held = (("arms.inertia", robot.arms.inertia),) if key == "arms.mass" else ()
        return Perturbation(f"{key} {factor - 1:+.0%}", robot=((key, value * factor), *held))

    cases = [scaled(key, factor) for key in ("cable.hook_mass", "platform.mass", "platform.inertia", "arms.mass",
                                             "arms.inertia") for factor in (0.8, 1.2)]
    cases += [scaled("cable.length", factor) for factor in (0.9, 1.1)]
    cases += [Perturbation(f"damping.arms = {c:g} N m s/rad", robot=(("damping.arms", c),)) for c in (5.0, 20.0)]
    cases += [Perturbation(f"contact.restitution = {e:g}", robot=(("contact.restitution", e),)) for e in (0.25, 0.5)]
    cases += [Perturbation("sensor noise 0.1 deg, 0.5 deg/s", law=(("noise", (0.1 * DEG, 0.5 * DEG)),)),
              Perturbation("delay 20 ms = 2 ticks", law=(("delay", 2),)),
              Perturbation("actuator lag 50 ms", law=(("lag", 0.05),))]
    return tuple(cases)
