"""The largest Lyapunov exponent of the swinging robot, opening and impacts included.

:func:`swing_lyapunov` runs the generic estimator of :mod:`siro.analysis.lyapunov` on
the robot's hybrid motion, each step a restart of :func:`siro.simulation.simulate` from
a full state (:func:`swing_advance`), the separation measured in the norm of
:func:`swing_norm_weights`.
"""

from __future__ import annotations

import math

import numpy as np

from siro.analysis.lyapunov import Advance, LyapunovEstimate, largest_lyapunov
from siro.description import Robot
from siro.description.silo import Silo
from siro.simulation import SolverSettings, simulate

__all__ = ["swing_advance", "swing_lyapunov", "swing_norm_weights"]


def swing_norm_weights(robot: Robot) -> np.ndarray:
    """Weights of the robot's separation norm over the 8 states.

    ``(1, 1, 0, 0, 1/omega, 1/omega, 0, 0)`` for ``(theta, psi, alpha1, alpha2,
    theta_dot, psi_dot, alpha1_dot, alpha2_dot)`` with ``omega = sqrt(g / l)`` (rad/s)
    the cable's pendulum frequency, ``l`` the cable length.

    Parameters
    ----------
    robot : Robot

    Returns
    -------
    ndarray, shape (8,)
        Dimensionless for the angles, s for the rates, so that the weighted separation
        is in rad.

    Notes
    -----
    Dividing a rate by a frequency turns it into an angle: for an oscillation at
    ``omega`` the angle and rate terms are then equally large. The cable's frequency
    is used for both rates because the swing is what is studied; the body's own
    frequency ``sqrt(M g r / I_O1)`` is about twice it on the default robot, so its rate
    counts about twice its angle. Any positive choice gives the same exponent in the
    limit of a long run; it only changes how fast the estimate settles. The arms carry
    zero weight: they are slaved to the reference (see :func:`swing_lyapunov`).
    """
    omega = math.sqrt(robot.gravity / robot.cable.length)
    return np.array([1.0, 1.0, 0.0, 0.0, 1.0 / omega, 1.0 / omega, 0.0, 0.0])


def swing_advance(
    robot: Robot, *, arms: str = "independent", solver: SolverSettings | None = None, silo: Silo | None = None,
    wall: bool = True,
) -> Advance:
    """A propagator of the robot's full state for :func:`largest_lyapunov`.

    Parameters
    ----------
    robot : Robot
    arms : {"independent", "symmetric", "fixed"}
        Arm kinematics, as in :func:`siro.simulation.simulate`.
    solver : SolverSettings, optional
        Integrator settings (default ``SolverSettings()``).
    silo, wall
        The silo whose wall the robot meets, as in :func:`siro.simulation.simulate`.

    Returns
    -------
    callable ``(x, dt) -> x_new``
        ``x`` and ``x_new`` of shape (8,): ``(theta, psi, alpha1, alpha2)`` in rad and
        their rates in rad/s; ``dt`` in s. Each call is one
        ``simulate(robot, state0=x, duration=dt, sample_rate=1/dt)``, whose last row is
        the state at ``dt``; an arm at rest on a stop that presses on it restarts
        locked, so chained calls follow the same hybrid motion as one long run (to the
        integrator's tolerance).
    """
    settings = SolverSettings() if solver is None else solver

    def advance(x: np.ndarray, dt: float) -> np.ndarray:
        # sample_rate = 1/dt gives exactly the two rows t = 0 and t = dt.
        result = simulate(robot, state0=x, arms=arms, duration=dt, sample_rate=1.0 / dt, solver=settings, silo=silo,
                          wall=wall)
        return result.states[-1].copy()

    return advance


def swing_lyapunov(
    robot: Robot,
    *,
    theta0: float,
    psi0: float = 0.0,
    arms: str = "independent",
    duration: float = 60.0,
    interval: float = 0.5,
    perturbation: float = 1e-8,
    solver: SolverSettings | None = None,
    silo: Silo | None = None,
    wall: bool = True,
) -> LyapunovEstimate:
    """Largest Lyapunov exponent of the robot's motion, opening included, 1/s.

    The robot starts from rest with the arms at their release angle (as
    :func:`siro.simulation.simulate` does) and the motion is followed for
    ``duration``, opening and swinging alike, with :func:`largest_lyapunov` over
    :func:`swing_advance`.

    The separation is measured in ``(theta, psi, theta_dot, psi_dot)`` with the
    weights of :func:`swing_norm_weights` (rates divided by ``sqrt(g/l)``, so that the
    norm is in rad), and only these four components are perturbed and renormalised.
    The arms' angles and rates of the perturbed run are reset to the reference's at
    every renormalisation. Why: the engine infers each arm's hybrid phase (free,
    or locked on a stop) from the state it restarts from, so an arm off its stop by
    1e-9 rad, or moving at 1e-9 rad/s, would restart free where the reference's is
    locked, and the two runs would follow different equations; sharing the arms
    keeps both in the same phase. Once the arms are locked they are no degrees of
    freedom at all and the four measured components are the whole phase space; while
    they are moving (the opening, or an arm bouncing off a stop) their part of the
    perturbation is dropped at each renormalisation, so that stretch of the run
    measures the growth within the swing's coordinates only.

    Parameters
    ----------
    robot : Robot
    theta0, psi0 : float
        Initial cable angle and body tilt, rad.
    arms : {"independent", "symmetric", "fixed"}
        Arm kinematics (fixed arms are held at the release angle).
    duration : float
        Measured time, s; rounded to a whole number of intervals.
    interval : float
        Time between renormalisations, s.
    perturbation : float
        Separation after each renormalisation, rad (weighted norm).
    solver : SolverSettings, optional
        Integrator settings; keep the tolerance well below ``perturbation``.
    silo, wall
        The silo whose wall the robot meets, as in :func:`siro.simulation.simulate`
        (the default silo; ``wall=False``: free space). A restart on the wall
        restarts the point free of it, so with rigid contact a resting contact is
        re-entered at the next step.

    Returns
    -------
    LyapunovEstimate
        Exponent in 1/s; ``elapsed`` is the simulated time at the end of each
        interval, s.

    Raises
    ------
    ValueError
        On an invalid argument, or (compliant contact) if an interval ends during a
        contact, where the penetrated arm angle is not a valid restart state.
    siro.simulation.SimulationError
        When a piece of the run cannot be integrated.

    Notes
    -----
    The impacts make the flow non-smooth: its linearisation jumps at every impact
    (the saltation matrix), and a perturbation that shifts an impact in time changes
    the state by an amount proportional to that shift. The exponent is therefore a
    finite-time estimate of the growth of small separations over this run, not the
    limit of a smooth ergodic system; with the default undamped robot and plastic
    stops the arms lock after the opening and the later swing is smooth.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration!r}: must be positive and finite")
    if not (math.isfinite(interval) and 0 < interval <= duration):
        raise ValueError(f"interval = {interval!r}: must be positive and at most the duration")
    release = robot.arms.release_angle
    x0 = np.array([theta0, psi0, release, release, 0.0, 0.0, 0.0, 0.0])
    return largest_lyapunov(
        swing_advance(robot, arms=arms, solver=solver, silo=silo, wall=wall),
        x0,
        perturbation=perturbation,
        interval=interval,
        n_intervals=max(1, round(duration / interval)),
        norm_weights=swing_norm_weights(robot),
    )
