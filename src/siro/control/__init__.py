"""Ways out of the swing: actuators' models, controllers and input shapers (issue 13).

A library layer above the simulation and the analysis: :mod:`~siro.control.plant`
(the actuated robot linearised about the hanging equilibrium),
:mod:`~siro.control.feedback` (LQR scheduled along the opening),
:mod:`~siro.control.shaping` (ZV, ZVD and EI input shapers, their residual vibration
and insensitivity curves, and a shaper for the robot's linear modes),
:mod:`~siro.control.references` (planned motions), :mod:`~siro.control.strategies`
(the strategies a designer compares: ``design(robot, name)`` gives the law that
``siro.simulate(..., controller=law)`` runs) and :mod:`~siro.control.tuning` (a robust
CMA-ES pass). The names below are imported on first use, so importing the package
stays cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from siro._lazy import lazy_names

if TYPE_CHECKING:
    from siro.control.strategies import STRATEGIES, Strategy, design
    from siro.control.tuning import robust_tuning

#: Each public name and the module that defines it.
_HOMES: dict[str, str] = {
    "STRATEGIES": "siro.control.strategies",
    "Strategy": "siro.control.strategies",
    "design": "siro.control.strategies",
    "robust_tuning": "siro.control.tuning",
}

__all__ = ["STRATEGIES", "Strategy", "design", "robust_tuning"]

__getattr__, __dir__ = lazy_names(__name__, _HOMES)
