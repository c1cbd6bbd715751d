"""A robust tuning pass: CMA-ES on the hybrid engine over sampled errors of the model.

The controller is designed on the nominal robot, as always; what the pass chooses are
the design's own parameters (the LQR's tolerances and the opening's duration), so that
the law does well on robots that differ from its model. Each candidate is designed
once and simulated on ``samples`` robots whose masses and inertias differ by up to
``mass_error`` and whose cable differs by up to ``length_error`` (uniform, seeded; the
nominal robot among them); its cost is the worst peak ``|psi|`` over them plus a
penalty for a swing still above 1 deg after ``settle_by`` seconds. CMA-ES (the ``cma``
package) searches the parameters' logarithms, so every candidate is positive.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from siro.control.feedback import Tolerances
from siro.control.strategies import STRATEGIES, Strategy
from siro.description import Robot

__all__ = ["TuningResult", "perturbed_robots", "robust_tuning"]

#: The robot keys a mass error scales together, and the cable's.
_MASS_KEYS = ("cable.hook_mass", "platform.mass", "platform.inertia", "arms.mass", "arms.inertia")
_LENGTH_KEY = "cable.length"
#: Settling: |theta| and |psi| below this, rad, from some time on.
SETTLED = math.radians(1.0)


@dataclass(frozen=True)
class TuningResult:
    """What the pass found.

    Attributes
    ----------
    strategy : Strategy
        The tuned strategy (named ``<name>-tuned``).
    cost, nominal_cost : float
        The worst-case cost of the tuned and of the untuned strategy over the samples, rad.
    evaluations : int
        Candidates simulated.
    history : tuple of float
        The best cost after each generation, rad.
    """

    strategy: Strategy
    cost: float
    nominal_cost: float
    evaluations: int
    history: tuple[float, ...]


def perturbed_robots(robot: Robot, samples: int, *, mass_error: float = 0.2, length_error: float = 0.1,
                     seed: int = 0) -> list[Robot]:
    """``robot`` and ``samples - 1`` robots with masses, inertias and cable length off by
    uniform factors within the errors (each mass key drawn on its own)."""
    rng = np.random.default_rng(seed)
    robots = [robot]
    for _ in range(samples - 1):
        changes = {key: _value(robot, key) * (1.0 + rng.uniform(-mass_error, mass_error)) for key in _MASS_KEYS}
        changes[_LENGTH_KEY] = robot.cable.length * (1.0 + rng.uniform(-length_error, length_error))
        robots.append(robot.replace(**changes))
    return robots


def _value(robot: Robot, dotted: str) -> float:
    section, name = dotted.split(".")
    return float(getattr(getattr(robot, section), name))


def _cost(strategy: Strategy, nominal: Robot, robots: list[Robot], theta0: float, duration: float,
          settle_by: float) -> float:
    """Worst peak |psi| over ``robots`` of the law designed on ``nominal``, plus the swing left at ``settle_by``."""
    from siro.simulation import SimulationError, simulate

    law = strategy.law(nominal)
    worst = 0.0
    for robot in robots:
        try:
            result = simulate(robot, theta0=theta0, duration=duration, sample_rate=50.0, controller=law)
        except SimulationError:
            return math.inf
        late = result.time >= settle_by
        left = max(float(np.abs(result["theta"][late]).max()), float(np.abs(result["psi"][late]).max()))
        worst = max(worst, float(np.abs(result["psi"]).max()) + max(0.0, left - SETTLED))
    return worst


def _candidate(strategy: Strategy, x: np.ndarray) -> Strategy:
    swing, arm, rate_time, opening = np.exp(x)
    return dataclasses.replace(strategy, name=f"{strategy.name}-tuned", opening=float(opening),
                               tolerances=Tolerances(swing=float(swing), arm=float(arm), rate_time=float(rate_time)))


def robust_tuning(robot: Robot, strategy: str | Strategy = "combined", *, theta0: float = math.radians(2.5),
                  samples: int = 6, generations: int = 6, population: int = 6, duration: float = 15.0,
                  settle_by: float = 10.0, seed: int = 0,
                  progress: Callable[[int, int], None] | None = None) -> TuningResult:
    """Tune a strategy's design parameters for the worst of sampled model errors.

    Parameters
    ----------
    robot : Robot
        The nominal robot (the controller's model).
    strategy : str or Strategy
        A strategy with hinge motors and/or the trolley's LQR (:data:`STRATEGIES`).
    theta0 : float
        The release angle of the cable, rad.
    samples, generations, population : int
        Robots per candidate (the nominal one included), CMA-ES generations and
        candidates per generation.
    duration, settle_by : float
        Simulated time and the time by which the swing should be below 1 deg, s.
    seed : int
        Of the sampled robots and of CMA-ES.
    progress : callable, optional
        ``progress(done, total)`` after each candidate.

    Returns
    -------
    TuningResult
    """
    import cma

    base = STRATEGIES[strategy] if isinstance(strategy, str) else strategy
    if base.hinges == "none" and base.trolley != "lqr":
        raise ValueError(f"strategy = {base.name!r}: has no LQR to tune (it needs hinge motors or the trolley's LQR)")
    robots = perturbed_robots(robot, samples, seed=seed)
    start = base.tolerances
    x0 = np.log([start.swing, start.arm, start.rate_time, base.opening])
    nominal_cost = _cost(base, robot, robots, theta0, duration, settle_by)
    search = cma.CMAEvolutionStrategy(x0, 0.4, {"popsize": population, "maxiter": generations, "seed": seed + 1,
                                                "verbose": -9})
    total, done, history = population * generations, 0, []
    best_x, best_cost = x0, nominal_cost
    while not search.stop():
        candidates = search.ask()
        costs = []
        for x in candidates:
            opening = math.exp(x[3])
            try:
                cost = _cost(_candidate(base, x), robot, robots, theta0, duration, settle_by)
            except ValueError:  # an opening too fast for the hinge motors, a singular design
                cost = math.inf
            costs.append(cost if math.isfinite(cost) else 1e3 + opening)
            done += 1
            if progress is not None:
                progress(done, total)
            if cost < best_cost:
                best_x, best_cost = np.array(x), cost
        search.tell(candidates, costs)
        history.append(best_cost)
    return TuningResult(strategy=_candidate(base, best_x) if best_cost < nominal_cost else base,
                        cost=min(best_cost, nominal_cost), nominal_cost=nominal_cost, evaluations=done,
                        history=tuple(history))
