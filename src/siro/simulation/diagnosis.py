"""Why a run stopped, in one line, and which robot key most likely made it too stiff.

A robot the rules accept can still be impossible to integrate in reasonable time: a
cable of 1e-12 m, arms of 1e6 m, a joint damping of 1e12 N m s/rad, a contact damping
of 1e30 or a mass of 1e16 kg. DOP853 is explicit, so its step follows the shortest time
scale of the motion, and in floating point an ill-conditioned mass matrix turns
rounding into an error the step control cannot meet.

:func:`likely_cause` measures both at a state of the run: the shortest time scale
``1 / max |lambda|`` of the linearised right-hand side (a finite-difference Jacobian;
it holds the pendulum, tilt and arm modes, ``I / c`` of a joint damper and, past a
stop, ``sqrt(I / k)`` of the compliant contact) and the condition number of the mass
matrix. A compliant stop adds the time scales of its spring and damper at a
penetration of 1 deg, ``sqrt(I / (n k d^(n-1)))`` and ``I / (c d^n)`` with ``I`` the
arm's inertia about its hinge, since the state reached may lie just outside the stop
that stiffens the motion. It then puts each key back to the built-in robot's value, one at a time; the
key whose return helps most is named.
"""

from __future__ import annotations

import math

import numpy as np

from siro.description import Robot, default_robot
from siro.description.keys import tables_of
from siro.model.equations import mass_and_forcing
from siro.model.parameters import PARAMETER_NAMES, PARAMETERS, parameter_vector
from siro.simulation.engine.dynamics import derivative
from siro.simulation.engine.records import (
    STATUS_MESSAGES,
    STEP_TOO_SMALL,
    TIME_BUDGET,
    TOO_MANY_STEPS,
    System,
    new_mode,
)

__all__ = ["STIFF_STATUSES", "likely_cause", "stop_message"]

#: The statuses of a run that the model's stiffness can explain.
STIFF_STATUSES = frozenset({STEP_TOO_SMALL, TOO_MANY_STEPS, TIME_BUDGET})
#: A key is named only when putting it back shortens the run's work by this factor.
_CLEAR_CULPRIT = 10.0
#: A condition number worth naming: rounding (2.2e-16 times it) then lies far above any tolerance.
_ILL_CONDITIONED = 1e10
#: The penetration at which a compliant stop's time scales are taken, rad (1 deg).
_CONTACT_DEPTH = math.radians(1.0)
_ARM = {name: PARAMETER_NAMES.index(f"arm_{name}") for name in ("mass", "length", "inertia")}


def _time_scale(system: System, y: np.ndarray) -> float:
    """Shortest time scale of the motion linearised at ``y``, s (0 if it is not finite)."""
    mode = new_mode(np.ones(system.basis.shape[1], dtype=np.bool_), np.zeros(2, dtype=np.int64))
    rate = derivative(y, system, mode)
    jacobian = np.empty((8, 8))
    for column in range(8):
        shift = 1e-7 * max(1.0, abs(y[column]))
        moved = y.copy()
        moved[column] += shift
        jacobian[:, column] = (derivative(moved, system, mode) - rate) / shift
    if not np.all(np.isfinite(jacobian)):
        return 0.0
    fastest = float(np.max(np.abs(np.linalg.eigvals(jacobian))))
    return math.inf if fastest == 0.0 else 1.0 / fastest


def _contact_time_scale(system: System) -> float:
    """Shortest time scale of a compliant stop at :data:`_CONTACT_DEPTH`, s (inf for rigid contact)."""
    contact = system.contact
    if not contact.compliant:
        return math.inf
    p = system.p
    inertia = p[_ARM["inertia"]] + p[_ARM["mass"]] * (p[_ARM["length"]] / 2.0) ** 2
    spring = contact.exponent * contact.stiffness * _CONTACT_DEPTH ** (contact.exponent - 1.0)
    damper = contact.damping * _CONTACT_DEPTH ** contact.exponent
    return min(math.sqrt(inertia / spring), inertia / damper if damper > 0.0 else math.inf)


def _condition(system: System, y: np.ndarray) -> float:
    """Condition number of the mass matrix at ``y`` (inf if singular or not finite)."""
    mass, _ = mass_and_forcing(system.model, y[:4], y[4:], system.p)
    if not np.all(np.isfinite(mass)):
        return math.inf
    return float(np.linalg.cond(mass))


def _work(system: System, y: np.ndarray) -> float:
    """How hard ``system`` is to integrate at ``y``: steps per second times the rounding, log scale."""
    scale = min(_time_scale(system, y), _contact_time_scale(system))
    condition = _condition(system, y)
    if scale <= 0.0 or not math.isfinite(condition):
        return math.inf
    return -math.log(min(scale, 1e300)) + math.log(max(condition, 1.0))


def _with_default(system: System, key: str, index: int, reference: System) -> System:
    """``system`` with one key (a parameter index, or a contact field) put back to ``reference``'s."""
    if index >= 0:
        p = system.p.copy()
        p[index] = reference.p[index]
        return system._replace(p=p)
    field = key.partition(".")[2]
    return system._replace(contact=system.contact._replace(**{field: getattr(reference.contact, field)}))


def _reference(system: System) -> System:
    """The built-in robot's values in ``system``'s shape (its contact law's numbers for the contact)."""
    robot = default_robot()
    contact = system.contact._replace(stiffness=float(robot.contact.stiffness), damping=float(robot.contact.damping))
    return system._replace(p=parameter_vector(robot), contact=contact)


def _value(system: System, key: str, index: int) -> float:
    return float(system.p[index]) if index >= 0 else float(getattr(system.contact, key.partition(".")[2]))


def likely_cause(system: System, y: np.ndarray) -> str | None:
    """The robot key that most likely makes ``system`` too stiff at the state ``y``, as a phrase.

    Parameters
    ----------
    system : System
        The engine's record of the run.
    y : ndarray, shape (8,)
        A state of the run (the last one reached), rad and rad/s.

    Returns
    -------
    str or None
        ``"the model is too stiff to integrate: KEY = VALUE UNIT gives a time scale of
        T s"`` (and the mass matrix's condition number when it is above 1e10), or
        ``None`` when no key stands out (putting none back to the built-in robot's
        value makes the run ten times easier).
    """
    y = np.asarray(y, dtype=np.float64)
    reference = _reference(system)
    keys = [(key, index) for index, (_, key) in enumerate(PARAMETERS)]
    if system.contact.compliant:
        keys += [("contact.stiffness", -1), ("contact.damping", -1)]
    work = _work(system, y)
    gains = []
    for key, index in keys:
        if _value(system, key, index) == _value(reference, key, index):
            continue
        gains.append((work - _work(_with_default(system, key, index, reference), y), key, index))
    if not gains:
        return None
    gain, key, index = max(gains, key=lambda entry: (entry[0], entry[1]))
    if not gain > math.log(_CLEAR_CULPRIT):
        return None
    section, _, name = key.rpartition(".")
    scale = min(_time_scale(system, y), _contact_time_scale(system))
    unit = tables_of(Robot)[section][name].unit
    shown = f"{_value(system, key, index):.3g}" + (f" {unit}" if unit else "")
    phrase = f"the model is too stiff to integrate: {key} = {shown} gives a time scale of {scale:.2g} s"
    condition = _condition(system, y)
    if condition > _ILL_CONDITIONED:
        phrase += f" and a mass matrix of condition number {condition:.2g}"
    return phrase


def stop_message(status: int, t: float, system: System, y: np.ndarray, wall_time: float | None) -> str:
    """The one line of a run that stopped early: when, why, and the likely cause.

    Parameters
    ----------
    status : int
        The engine's status (not OK).
    t : float
        The last sample time reached, s.
    system : System
    y : ndarray, shape (8,)
        The last state reached.
    wall_time : float or None
        The run's wall-time budget, s (quoted for TIME_BUDGET).

    Returns
    -------
    str
        ``integration stopped at t = T s: REASON[: CAUSE]``; for a spent budget,
        ``integration stopped at t = T s after W s: CAUSE`` (or the reason when no
        key stands out).
    """
    cause = likely_cause(system, y) if status in STIFF_STATUSES else None
    if status == TIME_BUDGET:
        return f"integration stopped at t = {t:.6g} s after {wall_time:g} s: " + (
            cause or f"{STATUS_MESSAGES[TIME_BUDGET]} (a long run? a larger wall_time, or None; siro simulate --wall-time 0 for no limit)")
    text = f"integration stopped at t = {t:.6g} s: {STATUS_MESSAGES[int(status)]}"
    return f"{text}: {cause}" if cause else text
