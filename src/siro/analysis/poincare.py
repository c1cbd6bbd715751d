"""Poincaré section of the swing at the cable's turning points.

The section is taken where the cable reaches its largest angle to one side:
``theta_dot`` crossing zero from positive to negative. Once the arms are locked the
undamped swing is a conservative two-degree-of-freedom motion: on the section
``theta_dot = 0`` and the energy fixes ``theta`` from the rest, so each crossing is
one point in the body's plane ``(psi, psi_dot)``. A periodic swing gives a single
point (or a few), a quasi-periodic one a closed curve, a chaotic one a scattered
cloud.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.simulation import SimulationResult
from siro.simulation.result import STATE_NAMES

__all__ = ["PoincareSection", "poincare_section"]

_THETA, _PSI, _THETA_DOT, _PSI_DOT = 0, 1, 4, 5


@dataclass(frozen=True)
class PoincareSection:
    """The crossings of a run through ``theta_dot = 0`` with ``theta`` at a maximum.

    Attributes
    ----------
    time : ndarray, shape (m,)
        Crossing times, s, increasing.
    theta : ndarray, shape (m,)
        Cable angle at each crossing (its turning value), rad.
    psi : ndarray, shape (m,)
        Body tilt at each crossing, rad.
    psi_dot : ndarray, shape (m,)
        Body tilt rate at each crossing, rad/s.
    after : float
        Only crossings at or after this time were kept, s.
    """

    time: np.ndarray
    theta: np.ndarray
    psi: np.ndarray
    psi_dot: np.ndarray
    after: float

    def __len__(self) -> int:
        return int(self.time.size)

    def return_times(self) -> np.ndarray:
        """Time between consecutive crossings, s, shape (m - 1,)."""
        return np.diff(self.time)


def _default_after(result: SimulationResult) -> float:
    """The later arm's opening time (s), or the start for fixed arms."""
    opened = result.opened_at()
    if math.isnan(opened):
        raise ValueError(
            f"after = None: the arms did not both open in this run (opening times {result.opening_times()}); "
            "pass `after` explicitly")
    return opened


def _hermite_turning_point(y0: np.ndarray, y1: np.ndarray, v0: np.ndarray, v1: np.ndarray,
                           h: np.ndarray) -> np.ndarray:
    """Where the derivative of the cubic Hermite interpolant changes sign, s in [0, 1].

    The cubic through ``(0, y0)``, ``(h, y1)`` with slopes ``v0 > 0 >= v1`` has the
    derivative ``(a s^2 + b s + c) / h`` on the unit interval ``s = (t - t0) / h``; since
    the quadratic is positive at 0 and non-positive at 1 it has exactly one root there.
    """
    a = 6.0 * (y0 - y1) + 3.0 * h * (v0 + v1)
    b = 6.0 * (y1 - y0) - h * (4.0 * v0 + 2.0 * v1)
    c = h * v0
    discriminant = np.maximum(b * b - 4.0 * a * c, 0.0)  # >= 0 by the sign change
    # The cancellation-free pair of roots: q / a and c / q. q cannot vanish: that would
    # need b = 0 and a c = 0, but c > 0 and a = b = 0 contradict the sign change.
    q = -0.5 * (b + np.where(b >= 0.0, 1.0, -1.0) * np.sqrt(discriminant))
    with np.errstate(divide="ignore", invalid="ignore"):
        near = c / q
        far = np.where(a != 0.0, q / a, np.inf)
    s = np.where((near >= 0.0) & (near <= 1.0), near, far)
    # Round-off can put the root a few ulps outside the bracket.
    return np.clip(s, 0.0, 1.0)


def _hermite(y0: np.ndarray, y1: np.ndarray, v0: np.ndarray, v1: np.ndarray, h: np.ndarray,
             s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Value and time derivative of the cubic Hermite interpolant at ``s`` in [0, 1]."""
    s2, s3 = s * s, s * s * s
    value = ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * v0
             + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * v1)
    slope = ((6 * s2 - 6 * s) * y0 + (3 * s2 - 4 * s + 1) * h * v0
             + (-6 * s2 + 6 * s) * y1 + (3 * s2 - 2 * s) * h * v1) / h
    return value, slope


def _with_event_states(result: SimulationResult) -> tuple[np.ndarray, np.ndarray]:
    """The samples with each rigid event's states spliced in, shapes (n',) and (n', 8).

    A rigid impact makes the rates jump: no polynomial through two samples around it
    is right. Every event records the full state just before and just after itself,
    so inserting both rows at its time splits the bracket into two smooth pieces and
    a zero-length one that holds the jump. A sample taken exactly at an event time is
    dropped, since it duplicates one of the two rows and could sit on the wrong side.
    A compliant contact keeps the rates continuous, and its event's "after" state is
    taken at the end of the rebound, not at the event time: nothing is spliced.
    """
    time = np.asarray(result.time, dtype=np.float64)
    states = np.asarray(result.states, dtype=np.float64)
    if result.robot.contact.model != "rigid" or not result.events:
        return time, states
    events = result.events
    event_times = np.array([event.time for event in events], dtype=np.float64)
    before = [[event.state_before[name] for name in STATE_NAMES] for event in events]
    after = [[event.state_after[name] for name in STATE_NAMES] for event in events]
    count = event_times.size
    keep = ~np.isin(time, event_times)
    all_times = np.concatenate([time[keep], event_times, event_times])
    all_states = np.concatenate([states[keep], np.array(before + after, dtype=np.float64)])
    # Rows at one instant go: event 1 before, event 1 after, event 2 before, ... which
    # chains simultaneous events (a stop hit, then its lock) in their recorded order.
    rank = np.concatenate([np.full(int(keep.sum()), -1), 2 * np.arange(count), 2 * np.arange(count) + 1])
    order = np.lexsort((rank, all_times))
    return all_times[order], all_states[order]


def poincare_section(result: SimulationResult, *, after: float | None = None) -> PoincareSection:
    """The section ``theta_dot = 0``, ``theta`` at a maximum, of a simulated run.

    Parameters
    ----------
    result : SimulationResult
        A run; ``result.states`` (shape (n, 8)) at ``result.time`` (shape (n,)).
    after : float, optional
        Keep crossings at or after this time, s. Default: the later arm's opening
        time (its first shoulder hit), or the run's start for fixed arms, so that the
        section shows the swing of the opened robot.

    Returns
    -------
    PoincareSection

    Raises
    ------
    ValueError
        When ``after`` is left to default and an arm never opens in the run.

    Notes
    -----
    A crossing is a pair of consecutive rows at different times with
    ``theta_dot[k] > 0 >= theta_dot[k + 1]``. It is located on the cubic Hermite
    interpolant of each angle through the two rows: ``theta`` and ``psi`` at the rows
    with their stored rates as slopes. The crossing time is where the derivative of the
    ``theta`` cubic vanishes; ``theta`` and ``psi`` are the cubics' values there and
    ``psi_dot`` is the ``psi`` cubic's slope. This needs no second derivative (which is
    not stored) and is more accurate than interpolating ``theta_dot`` linearly (error
    O(h^3) against O(h^2)).

    Accuracy with the sample step ``h = 1 / sample_rate``: the slope of a cubic Hermite
    interpolant is within ``(sqrt(3) / 216) h^3 max|theta''''|`` of the true rate, so the
    crossing time is off by about that over ``|theta''|``. For a swing of frequency
    ``omega`` that is ``0.008 omega^2 h^3`` s, e.g. 1.6e-8 s at 100 Hz on the default
    robot's cable mode (1.4 rad/s); ``theta`` and ``psi`` are within
    ``h^4 max|q''''| / 384`` and ``psi_dot`` within ``0.008 h^3 max|psi''''|``, plus the
    change over the time error (``psi_dot`` times it, and so on).

    Impacts: with rigid stops the states just before and after each event are spliced
    into the samples (the events' ``state_before`` and ``state_after``), so the accuracy
    above holds up to the impact. An impact that flips ``theta_dot`` from positive to
    negative (a kinked maximum of ``theta``) gives no point: the state jumps over the
    section without lying on it. Taken as a point, its ``(theta, psi, psi_dot)`` with
    ``theta_dot = 0`` would lack the energy of the cable's rate just after the jump and
    lie off the others' curve (3.7 J short of 5.6 kJ for the later arm's shoulder impact
    on the default robot at theta0 = 2.5 deg). With compliant contact the rates are
    continuous and nothing is spliced, but inside a contact (milliseconds) the
    accelerations are large and the estimate above does not hold there.
    """
    time, states = _with_event_states(result)
    start = _default_after(result) if after is None else float(after)

    rate = states[:, _THETA_DOT]
    # A zero-length bracket (an impact's two spliced rows) that turns theta_dot negative is
    # a jump over the section, not a point on it: see the Notes.
    rows = np.flatnonzero((rate[:-1] > 0.0) & (rate[1:] <= 0.0) & (time[1:] > time[:-1]))
    width = time[rows + 1] - time[rows]
    theta0, theta1 = states[rows, _THETA], states[rows + 1, _THETA]
    theta_rate0, theta_rate1 = states[rows, _THETA_DOT], states[rows + 1, _THETA_DOT]
    s = _hermite_turning_point(theta0, theta1, theta_rate0, theta_rate1, width)
    theta, _ = _hermite(theta0, theta1, theta_rate0, theta_rate1, width, s)
    psi, psi_dot = _hermite(states[rows, _PSI], states[rows + 1, _PSI], states[rows, _PSI_DOT],
                            states[rows + 1, _PSI_DOT], width, s)
    crossing = time[rows] + s * width

    keep = crossing >= start
    arrays = [crossing[keep], theta[keep], psi[keep], psi_dot[keep]]
    for array in arrays:
        array.setflags(write=False)
    return PoincareSection(time=arrays[0], theta=arrays[1], psi=arrays[2], psi_dot=arrays[3], after=start)
