"""The largest Lyapunov exponent of any flow or map (Benettin's method).

:func:`largest_lyapunov` follows two nearby trajectories and renormalises their
separation at regular intervals (Benettin, Galgani, Giorgilli & Strelcyn 1980);
:func:`largest_lyapunov_map` does the same for an iterated map. The robot's own
estimate, on its hybrid motion, is :mod:`siro.analysis.swing_lyapunov`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["Advance", "LyapunovEstimate", "largest_lyapunov", "largest_lyapunov_map"]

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
