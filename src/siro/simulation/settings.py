"""The integrator's settings, declared and validated as every description key is."""

from __future__ import annotations

import math
from dataclasses import dataclass

from siro.description.errors import DescriptionError, line, require
from siro.description.keys import setting, validate_settings
from siro.description.rules import FINITE, POSITIVE, POSITIVE_INTEGER, Rule, broken_rule

__all__ = ["WALL_TIME", "SolverSettings", "check_between_stops", "check_initial"]

#: Wall-clock seconds a run may take by default (the ``wall_time`` of
#: :func:`siro.simulation.simulate.simulate`): the default robot's 10 s take about 10 ms,
#: so only a model too stiff to integrate (or a very long run) reaches it. Declared here,
#: with the other settings, so that the command line reads it without loading the engine.
WALL_TIME = 60.0

#: DOP853 cannot meet a relative tolerance near the float's epsilon, nor is one >= 1 a tolerance.
_RTOL_RANGE = Rule(lambda v: 1e-14 <= v < 1, "must lie in [1e-14, 1)")


@dataclass(frozen=True)
class SolverSettings:
    """Integrator settings.

    Attributes
    ----------
    rtol, atol : float
        Relative and absolute local error tolerances of DOP853 (states in rad, rad/s).
    first_step, max_step : float
        Initial step, and the largest step where an event function is checked only
        at a step's ends or sampled inside it (a point on or near the silo wall), s.
        While an arm is locked its stop force is watched at every node of a step,
        and the step may be ``max_step / (4/15)``: the force is still seen at least
        every ``max_step``. Elsewhere the step is bounded by the tolerances alone: an
        arm's crossings of its stops are isolated exactly on each step's
        interpolant, however short an excursion past a stop and back.
    max_steps : int
        Accepted plus rejected steps before giving up.
    lock_velocity : float
        Rigid contact: a rebound slower than this (rad/s) is made plastic and the arm
        locks on the stop, ending a Zeno sequence of bounces.
    event_capacity : int
        Most events recorded in one run.
    rest_speed : float
        Rigid contact with the silo wall: a rebound slower than this (m/s) is made
        plastic and the point stays on the wall, ending a Zeno sequence of bounces.
    slip_speed : float
        Compliant contact with the silo wall: the sliding speed (m/s) over which the
        regularised friction reaches its Coulomb value.

    Raises
    ------
    DescriptionError
        (a ``ValueError``) ``solver.<name> = <value>: <rule>`` for a value that breaks
        its rule.
    """

    rtol: float = setting(1e-10, POSITIVE, _RTOL_RANGE)
    atol: float = setting(1e-12, POSITIVE)
    first_step: float = setting(1e-4, POSITIVE, unit="s")
    max_step: float = setting(0.1, POSITIVE, unit="s")
    max_steps: int = setting(10_000_000, POSITIVE_INTEGER)
    lock_velocity: float = setting(1e-3, POSITIVE, unit="rad/s")
    event_capacity: int = setting(10_000, POSITIVE_INTEGER)
    rest_speed: float = setting(1e-3, POSITIVE, unit="m/s")
    slip_speed: float = setting(1e-3, POSITIVE, unit="m/s")

    def __post_init__(self) -> None:
        validate_settings(self, "solver.")

    @classmethod
    def for_rtol(cls, rtol: float) -> SolverSettings:
        """The settings for a relative tolerance alone: ``atol = min(1e-12, rtol / 100)``.

        The absolute tolerance then stays two decades below the relative one on the
        angles (order 1 rad), the rule of ``siro simulate --rtol`` and of a sweep SPEC
        that gives ``rtol`` only.
        """
        return cls(rtol=rtol, atol=min(1e-12, rtol * 1e-2))


def check_initial(
    *, theta0: float, psi0: float, theta_rate0: float, psi_rate0: float, duration: float, sample_rate: float
) -> None:
    """Require finite initial conditions and a positive finite duration and sample rate.

    Shared by every engine that takes these arguments (the hybrid one, MuJoCo's).

    Raises
    ------
    DescriptionError
        (a ``ValueError``) ``<name> = <value>: <rule>`` for the first that breaks its rule
        (a boolean or a string is not a number).
    """
    for name, value, rule in (("theta0", theta0, FINITE), ("psi0", psi0, FINITE),
                              ("theta_rate0", theta_rate0, FINITE), ("psi_rate0", psi_rate0, FINITE),
                              ("duration", duration, POSITIVE), ("sample_rate", sample_rate, POSITIVE)):
        broken = broken_rule((rule,), value)
        require(broken is None, name, value, broken or "")


def check_between_stops(name: str, alpha: float, fold: float, stop: float) -> None:
    """Require an opening angle between the fold and stop angles (rad).

    Raises
    ------
    DescriptionError
        (a ``ValueError``) ``<name> = <deg> deg (<alpha> rad): must lie in [fold_angle, stop_angle] = [...] deg``.
    """
    if not (math.isfinite(alpha) and fold <= alpha <= stop):
        # quoted in degrees too: at the command line the user gave degrees
        shown = f"{math.degrees(alpha):g} deg ({alpha!r} rad)"
        rule = f"must lie in [fold_angle, stop_angle] = [{math.degrees(fold):g}, {math.degrees(stop):g}] deg"
        raise DescriptionError(line(name, shown, rule), key=name)
