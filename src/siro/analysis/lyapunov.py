"""The largest Lyapunov exponent: a generic estimator and the swinging robot's.

:func:`largest_lyapunov` follows two nearby trajectories of any flow or map and
renormalises their separation at regular intervals (Benettin, Galgani, Giorgilli &
Strelcyn 1980); :func:`swing_lyapunov` applies it to the robot's hybrid motion by
restarting :func:`siro.simulation.simulate` from full states.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from siro.description import Robot
from siro.simulation import SolverSettings, simulate

__all__ = [
    "LyapunovEstimate",
    "largest_lyapunov",
    "largest_lyapunov_map",
    "swing_advance",
    "swing_lyapunov",
    "swing_norm_weights",
]

#: ``advance(x, dt) -> x_new``: a state of shape (n,) propagated over ``dt``.
Advance = Callable[[np.ndarray, float], np.ndarray]

#: Most blocks of the batch-means spread (see :class:`LyapunovEstimate`).
_SPREAD_BLOCKS = 10


@dataclass(frozen=True)
class LyapunovEstimate:
    """A finite-time estimate of the largest Lyapunov exponent.

    Units are 1/s for a flow and 1/iteration for a map (``discrete``).

    Attributes
    ----------
    exponent : float
        The estimate: the mean of ``local`` over all measured intervals, which is
        ``running[-1]``.
    spread : float
        A standard-error-like uncertainty of ``exponent``: the batch-means standard
        error over the second half of the run. The second half's local exponents are
        cut into up to 10 contiguous blocks of equal length and ``spread`` is the
        standard deviation of the block means over the square root of their number.
        Blocks, rather than single intervals, absorb the correlation between
        neighbouring intervals. It measures the statistical scatter only, not the
        O(1/T) bias of a finite run of length T (for a bounded oscillation it is
        ``ln(norm ratio) / T``). NaN with fewer than 4 measured intervals.
    running : ndarray, shape (n_intervals,)
        The estimate after each interval: the mean of ``local[: k + 1]``; it should
        level off when the run is long enough (for convergence plots).
    local : ndarray, shape (n_intervals,)
        ``ln(d_k / d0) / interval`` per interval, with ``d_k`` the separation at the
        end of interval k and ``d0`` the renormalised separation at its start.
    elapsed : ndarray, shape (n_intervals,)
        End of each measured interval, counted from the end of the transient: s for a
        flow, iterations for a map.
    interval : float
        Between renormalisations: s for a flow, iterations for a map.
    perturbation : float
        ``d0``, the weighted-norm size of the separation after each renormalisation
        (in the units of the weighted state).
    discrete : bool
        Whether the system is a map.
    """

    exponent: float
    spread: float
    running: np.ndarray
    local: np.ndarray
    elapsed: np.ndarray
    interval: float
    perturbation: float
    discrete: bool


def _weights(norm_weights: npt.ArrayLike | None, size: int) -> np.ndarray:
    """The validated weights of the separation norm, shape (size,)."""
    if norm_weights is None:
        return np.ones(size)
    weights = np.array(norm_weights, dtype=np.float64).reshape(-1)
    if weights.shape != (size,):
        raise ValueError(f"norm_weights has {weights.size} entries: must have one per state "
                         f"component ({size})")
    if not np.all(np.isfinite(weights)) or np.any(weights < 0):
        raise ValueError(f"norm_weights = {weights.tolist()!r}: must be finite and non-negative")
    if not np.any(weights > 0):
        raise ValueError("norm_weights: at least one weight must be positive")
    return weights


def _batch_means_spread(values: np.ndarray) -> float:
    """Batch-means standard error of the mean of ``values``, shape (m,); NaN if m < 2."""
    if values.size < 2:
        return math.nan
    blocks = np.array_split(values, min(_SPREAD_BLOCKS, values.size))
    means = np.array([block.mean() for block in blocks])
    return float(np.std(means, ddof=1) / math.sqrt(means.size))


def largest_lyapunov(
    advance: Advance,
    x0: npt.ArrayLike,
    *,
    perturbation: float = 1e-8,
    interval: float,
    n_intervals: int,
    norm_weights: npt.ArrayLike | None = None,
    transient: int = 0,
    direction: npt.ArrayLike | None = None,
    discrete: bool = False,
) -> LyapunovEstimate:
    """Largest Lyapunov exponent by renormalised divergence of two trajectories.

    Method (Benettin, Galgani, Giorgilli & Strelcyn 1980): a reference trajectory
    ``x`` and a perturbed one ``y = x + d0 v`` (``||v|| = 1``) are advanced side by
    side. After each interval the separation ``d = ||y - x||`` is measured, its growth
    ``ln(d / d0)`` is recorded, and ``y`` is moved back along the same direction to
    distance ``d0``. Because the perturbation never grows past a few ``d0`` it stays in
    the linear regime, and its direction aligns with the most expanding one, so the
    mean growth rate tends to the largest exponent:

        lambda = 1 / (N tau) * sum_k ln(d_k / d0).

    ``||.||`` is the weighted norm ``sqrt(sum_i (w_i dx_i)^2)``. A component with zero
    weight is not measured, and at every renormalisation the perturbed trajectory's
    value of it is reset to the reference's (the component is *slaved* to the
    reference): only the positively weighted components carry the perturbation.

    Parameters
    ----------
    advance : callable ``(x, dt) -> x_new``
        Propagates a state ``x`` (ndarray, shape (n,)) over ``dt`` (s) for a flow; for
        a map (``discrete=True``) one call is one iteration and ``dt`` is passed as 1.
        It must not modify ``x`` in place.
    x0 : array_like, shape (n,) or scalar
        Initial state of the reference trajectory.
    perturbation : float
        ``d0``, the separation after each renormalisation, in weighted-norm units.
        Small enough to stay linear, large enough to dwarf the round-off and the
        integrator's error over one interval.
    interval : float
        Time between renormalisations, s; for a map a positive whole number of
        iterations.
    n_intervals : int
        Number of measured intervals.
    norm_weights : array_like, shape (n,), optional
        Non-negative weights ``w`` of the separation norm (default: all ones); they
        make components of different units comparable.
    transient : int
        Intervals run first and not measured. The perturbation is renormalised during
        them too, so they also turn it toward the most expanding direction.
    direction : array_like, shape (n,), optional
        Initial direction of the perturbation (scaled to ``d0``; zero-weight entries
        are ignored). Default: an equal share ``1 / (w_i sqrt(k))`` on each of the
        ``k`` measured components.
    discrete : bool
        Whether ``advance`` is a map rather than a flow.

    Returns
    -------
    LyapunovEstimate
        Exponent in 1/s (flow) or 1/iteration (map), running estimate and spread.

    Raises
    ------
    ValueError
        On an invalid argument.
    FloatingPointError
        When a state turns non-finite or the separation collapses to zero (the two
        trajectories merged, e.g. onto a superstable point of a map).

    Notes
    -----
    The result is a finite-time exponent: its bias falls off like 1/T with the
    measured time T = ``n_intervals * interval``, and ``spread`` is its statistical
    scatter. The exponent does not depend on the norm in the limit, but its
    convergence does.
    """
    if not (math.isfinite(perturbation) and perturbation > 0):
        raise ValueError(f"perturbation = {perturbation!r}: must be a positive finite number")
    if not (math.isfinite(interval) and interval > 0):
        raise ValueError(f"interval = {interval!r}: must be a positive finite number")
    if discrete and interval != int(interval):
        raise ValueError(f"interval = {interval!r}: a map needs a whole number of iterations")
    if int(n_intervals) != n_intervals or n_intervals < 1:
        raise ValueError(f"n_intervals = {n_intervals!r}: must be a positive integer")
    if int(transient) != transient or transient < 0:
        raise ValueError(f"transient = {transient!r}: must be a non-negative integer")
    n_intervals, transient = int(n_intervals), int(transient)

    reference = np.array(x0, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(reference)):
        raise ValueError(f"x0 = {reference.tolist()!r}: must be finite")
    weights = _weights(norm_weights, reference.size)
    measured = weights > 0

    if direction is None:
        # Equal weighted share on each measured component, so that no unit dominates.
        start = np.where(measured, 1.0 / np.where(measured, weights, 1.0), 0.0)
    else:
        start = np.array(direction, dtype=np.float64).reshape(-1)
        if start.shape != reference.shape or not np.all(np.isfinite(start)):
            raise ValueError(f"direction: must be {reference.size} finite numbers")
        start = np.where(measured, start, 0.0)
    size = float(np.linalg.norm(weights * start))
    if size == 0.0:
        raise ValueError("direction: must have a nonzero measured component")
    perturbed = reference + start * (perturbation / size)

    # A map is iterated ``interval`` times per renormalisation and a flow advanced once
    # over ``interval``: this one step serves both, so the loop below is shared.
    if discrete:
        iterations = int(interval)

        def step(x: np.ndarray) -> np.ndarray:
            for _ in range(iterations):
                x = np.asarray(advance(x, 1.0), dtype=np.float64).reshape(-1)
            return x
    else:

        def step(x: np.ndarray) -> np.ndarray:
            return np.asarray(advance(x, float(interval)), dtype=np.float64).reshape(-1)

    local = np.empty(n_intervals)
    for k in range(transient + n_intervals):
        reference = step(reference)
        perturbed = step(perturbed)
        if reference.shape != perturbed.shape or reference.size != weights.size:
            raise ValueError(f"advance returned shape {perturbed.shape}: must keep the state's shape")
        if not (np.all(np.isfinite(reference)) and np.all(np.isfinite(perturbed))):
            raise FloatingPointError(f"interval {k}: the state is no longer finite")
        separation = perturbed - reference
        distance = float(np.linalg.norm(weights * separation))
        if not distance > 0.0:
            raise FloatingPointError(f"interval {k}: the two trajectories merged (separation 0)")
        if k >= transient:
            local[k - transient] = math.log(distance / perturbation) / interval
        # Back to d0 along the grown separation; slaved components copy the reference.
        perturbed = np.where(measured, reference + separation * (perturbation / distance), reference)

    count = np.arange(1, n_intervals + 1)
    running = np.cumsum(local) / count
    spread = _batch_means_spread(local[n_intervals // 2:]) if n_intervals >= 4 else math.nan
    for array in (local, running):
        array.setflags(write=False)
    elapsed = count * float(interval)
    elapsed.setflags(write=False)
    return LyapunovEstimate(
        exponent=float(running[-1]),
        spread=spread,
        running=running,
        local=local,
        elapsed=elapsed,
        interval=float(interval),
        perturbation=float(perturbation),
        discrete=discrete,
    )


def largest_lyapunov_map(
    iterate: Callable[[np.ndarray], np.ndarray],
    x0: npt.ArrayLike,
    *,
    perturbation: float = 1e-8,
    n_iterations: int,
    iterations_per_interval: int = 1,
    norm_weights: npt.ArrayLike | None = None,
    transient: int = 0,
    direction: npt.ArrayLike | None = None,
) -> LyapunovEstimate:
    """Largest Lyapunov exponent of a map ``x -> iterate(x)``, per iteration.

    A thin adapter over :func:`largest_lyapunov` with ``discrete=True`` (the same
    method and loop).

    Parameters
    ----------
    iterate : callable ``x -> x_new``
        One iteration of the map on a state of shape (n,).
    x0 : array_like, shape (n,) or scalar
        Initial state.
    perturbation : float
        Separation after each renormalisation, weighted-norm units.
    n_iterations : int
        Measured iterations; rounded down to whole intervals.
    iterations_per_interval : int
        Iterations between renormalisations (keep ``d0 * growth`` linear).
    norm_weights, direction : array_like, shape (n,), optional
        As in :func:`largest_lyapunov`.
    transient : int
        Unmeasured intervals first.

    Returns
    -------
    LyapunovEstimate
        Exponent per iteration.
    """
    if int(iterations_per_interval) != iterations_per_interval or iterations_per_interval < 1:
        raise ValueError(f"iterations_per_interval = {iterations_per_interval!r}: must be a positive integer")
    return largest_lyapunov(
        lambda x, _dt: iterate(x),
        x0,
        perturbation=perturbation,
        interval=int(iterations_per_interval),
        n_intervals=int(n_iterations) // int(iterations_per_interval),
        norm_weights=norm_weights,
        transient=transient,
        direction=direction,
        discrete=True,
    )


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
    robot: Robot, *, arms: str = "independent", solver: SolverSettings | None = None
) -> Advance:
    """A propagator of the robot's full state for :func:`largest_lyapunov`.

    Parameters
    ----------
    robot : Robot
    arms : {"independent", "symmetric", "fixed"}
        Arm kinematics, as in :func:`siro.simulation.simulate`.
    solver : SolverSettings, optional
        Integrator settings (default ``SolverSettings()``).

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
        result = simulate(robot, state0=x, arms=arms, duration=dt, sample_rate=1.0 / dt, solver=settings)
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
        swing_advance(robot, arms=arms, solver=solver),
        x0,
        perturbation=perturbation,
        interval=interval,
        n_intervals=max(1, round(duration / interval)),
        norm_weights=swing_norm_weights(robot),
    )
