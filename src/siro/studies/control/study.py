"""The strategies of :mod:`siro.control` compared on the same scenarios, with the same metrics.

:func:`run_study` designs every strategy on the nominal robot (:func:`siro.control.design`),
runs it from each initial swing of :attr:`ControlSettings.theta0_values` (psi0 = 0,
independent arms, the silo's wall on), and again on the robustness cases: one
parameter of the robot (masses, inertias, the cable, hinge friction, restitution) or of
the sampled law (sensor noise, delay, actuator lag) changed while the controller keeps
its nominal design. Every run gives the :data:`~siro.studies.control.metrics.CONTROL_METRICS`;
:func:`goal_verdict` judges each strategy against the goal of issue 13 from those
numbers alone. The runs go to a pool of worker processes; the study returns data only.
"""

from __future__ import annotations

import functools
import itertools
import math
import time as clock
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from siro.control.shaping import robot_shaper
from siro.control.strategies import STRATEGIES, design
from siro.description import Robot
from siro.description.silo import Silo, default_silo
from siro.simulation import SimulationResult, simulate
from siro.simulation.sampled_law import SampledLaw
from siro.studies.control.cases import DEG, SCENARIOS, Perturbation, robustness_cases
from siro.studies.control.goal import Goal, GoalCheck, goal_verdict
from siro.studies.control.metrics import (
    CONTROL_METRICS,
    METRIC_NAMES,
    control_metrics,
    exceeded,
)
from siro.sweeps.backends import default_workers, map_parallel

StageProgress = Callable[[str, int, int], None]
"""``progress(stage, done, total)``."""

@dataclass(frozen=True)
class ControlSettings:
    """What the study compares and how (angles in rad, times in s).

    Attributes
    ----------
    strategies : tuple of str
        Names of :data:`siro.control.strategies.STRATEGIES`; ``passive`` is always added first.
    theta0_values : tuple of float
        The scenarios' initial swings.
    focus : float
        The scenario of the goal, the time plots and the controllers written.
    duration, sample_rate
        Of every run, s and 1/s.
    robustness : bool
        Run the robustness cases (:func:`robustness_cases`), or only the nominal runs.
    case_names : tuple of str or None
        Only the robustness cases of these names (None: all).
    workers : int
        Worker processes.
    goal : Goal
    """

    strategies: tuple[str, ...] = tuple(STRATEGIES)
    theta0_values: tuple[float, ...] = SCENARIOS
    focus: float = 2.5 * DEG
    duration: float = 20.0
    sample_rate: float = 100.0
    robustness: bool = True
    case_names: tuple[str, ...] | None = None
    workers: int = field(default_factory=default_workers)
    goal: Goal = field(default_factory=Goal)

    def __post_init__(self) -> None:
        unknown = [name for name in self.strategies if name not in STRATEGIES]
        if unknown:
            raise ValueError(f"strategy = {unknown[0]!r}: must be one of {', '.join(STRATEGIES)} or all")
        names = ("passive", *(name for name in self.strategies if name != "passive"))
        object.__setattr__(self, "strategies", names)
        scenarios = tuple(sorted({*self.theta0_values, self.focus}))
        object.__setattr__(self, "theta0_values", scenarios)


def quick_settings(**changes: Any) -> ControlSettings:
    """Three strategies, the focus scenario only and three robustness cases: a check of the pipeline."""
    settings = {"strategies": ("passive", "driven-opening", "combined"), "theta0_values": (), "duration": 12.0,
                "case_names": ("platform.mass +20%", "delay 20 ms = 2 ticks", "contact.restitution = 0.5")}
    return ControlSettings(**{**settings, **changes})


@dataclass(frozen=True)
class ControlStudy:
    """Everything the report shows; see :func:`run_study`.

    Attributes
    ----------
    robot, silo, settings
        What was compared, where and how.
    laws : dict of (str, float) to SampledLaw or None
        Each strategy's design for each scenario (None: passive).
    design_errors : dict of (str, float) to str
        Why a strategy could not be designed for a scenario (it is then not run).
    metrics : xarray.Dataset
        Every metric, dimensions ``strategy`` and ``theta0`` (rad); NaN where not run.
    robustness : xarray.Dataset
        The same metrics for each robustness case, dimension ``case`` added.
    runs : dict of str to SimulationResult
        The nominal runs of the focus scenario, by strategy.
    cases : tuple of Perturbation
    errors : dict of str to str
        A run that failed: its label and the one-line error.
    timings : dict of str to float
        Wall-clock seconds of each stage, and ``runs``: how many simulations.
    """

    robot: Robot
    silo: Silo
    settings: ControlSettings
    laws: dict[tuple[str, float], SampledLaw | None]
    design_errors: dict[tuple[str, float], str]
    metrics: xr.Dataset
    robustness: xr.Dataset
    runs: dict[str, SimulationResult]
    cases: tuple[Perturbation, ...]
    errors: dict[str, str]
    timings: dict[str, float]

    def row(self, strategy: str, theta0: float | None = None, case: str | None = None) -> dict[str, float]:
        """The metrics of one run as floats, by name (the focus scenario by default)."""
        data = self.metrics if case is None else self.robustness.sel(case=case)
        point = data.sel(strategy=strategy, theta0=self.settings.focus if theta0 is None else theta0)
        return {name: float(point[name]) for name in METRIC_NAMES}

    def hinges(self, strategy: str) -> str:
        """What the strategy's hinge actuators are."""
        return STRATEGIES[strategy].hinges

    def verdict(self, strategy: str) -> tuple[GoalCheck, ...]:
        """:func:`goal_verdict` of a strategy at the focus scenario."""
        # a passive robot has no law for a law's case to perturb: those were not run
        passive = self.laws.get((strategy, self.settings.focus)) is None
        cases = [case.name for case in self.cases if not (passive and case.law)]
        robust = self.robustness["peak_psi"].sel(strategy=strategy, theta0=self.settings.focus, case=cases).values
        error = self.design_errors.get((strategy, self.settings.focus))
        return goal_verdict(self.row(strategy), robust, exceeded(self.row(strategy), self.robot,
                                                                 hinges=self.hinges(strategy)),
                            self.settings.goal, design_error=error)

    def best(self) -> str:
        """A strategy that meets the goal, then the smallest peak |psi| (focus scenario): when none meets
        it, the one that tilts least (not the passive robot for passing the limits it has none of)."""
        def rank(name: str) -> tuple[bool, float]:
            peak = self.row(name)["peak_psi"]
            return (not all(check.passed for check in self.verdict(name)), peak if math.isfinite(peak) else math.inf)

        return min(self.settings.strategies, key=rank)


# -- the runs -----------------------------------------------------------------------


@dataclass(frozen=True)
class _Task:
    """One simulation for a worker."""

    label: str
    robot: Robot
    silo: Silo
    law: SampledLaw | None
    theta0: float
    duration: float
    sample_rate: float
    keep: bool  # return the result too (the focus scenario's nominal runs)


def _design(task: tuple[Robot, str]) -> SampledLaw | None | str:
    """A strategy's law, or the one line saying why it cannot be designed."""
    robot, name = task
    try:
        return design(robot, name)
    except ValueError as error:
        return str(error)


def _run(task: _Task) -> tuple[dict[str, float] | str, SimulationResult | None]:
    """The metrics of one run (or its error line) and, if asked, the result."""
    try:
        result = simulate(task.robot, theta0=task.theta0, duration=task.duration, sample_rate=task.sample_rate,
                          silo=task.silo, controller=task.law)
    except (ValueError, RuntimeError) as error:
        return f"{type(error).__name__}: {error}", None
    return control_metrics(result), (result if task.keep else None)


def _dataset(values: np.ndarray, coords: dict[str, Any]) -> xr.Dataset:
    """Metrics of shape ``(*coords, metric)`` as a dataset with units and meanings."""
    dims = tuple(coords)
    return xr.Dataset({metric.name: (dims, values[..., i], {"units": metric.unit, "description": metric.description})
                       for i, metric in enumerate(CONTROL_METRICS)}, coords=coords)


def run_study(robot: Robot, settings: ControlSettings = ControlSettings(), *, silo: Silo | None = None,
              progress: StageProgress | None = None) -> ControlStudy:
    """Design, run and measure every strategy on every scenario and robustness case.

    Parameters
    ----------
    robot : Robot
        The nominal robot: every controller is designed on it.
    settings : ControlSettings
    silo : Silo, optional
        Default: the built-in silo.
    progress : callable, optional
        ``progress(stage, done, total)`` after each unit of work.

    Returns
    -------
    ControlStudy
    """
    where = default_silo() if silo is None else silo

    def stage(name: str) -> Callable[[int, int], None] | None:
        return None if progress is None else functools.partial(progress, name)

    timings: dict[str, float] = {}
    started = clock.perf_counter()
    # a law is designed on the nominal robot once, whatever the scenario
    designed = dict(zip(settings.strategies, map_parallel(_design, [(robot, name) for name in settings.strategies],
                                                          workers=settings.workers,
                                                          progress=stage("designing the controllers"))))
    keys = [(name, theta0) for name in settings.strategies for theta0 in settings.theta0_values]
    laws = {key: designed[key[0]] for key in keys if not isinstance(designed[key[0]], str)}
    design_errors = {key: designed[key[0]] for key in keys if isinstance(designed[key[0]], str)}
    timings["design"] = clock.perf_counter() - started

    cases = tuple(case for case in robustness_cases(robot) if settings.robustness
                  and (settings.case_names is None or case.name in settings.case_names))
    tasks: list[_Task] = []
    slots: list[tuple[int, ...]] = []  # (strategy, theta0[, case]) index of each task
    for (i, name), (j, theta0) in itertools.product(enumerate(settings.strategies),
                                                    enumerate(settings.theta0_values)):
        if (name, theta0) not in laws:
            continue
        law = laws[name, theta0]
        label = f"{name}, theta0 = {theta0 / DEG:g} deg"
        tasks.append(_Task(label, robot, where, law, theta0, settings.duration, settings.sample_rate,
                           keep=theta0 == settings.focus))
        slots.append((i, j))
        for k, case in enumerate(cases):
            if law is None and case.law:
                continue  # the passive robot has no law to perturb
            tasks.append(_Task(f"{label}, {case.name}", case.plant(robot), where, case.controller(law), theta0,
                               settings.duration, settings.sample_rate, keep=False))
            slots.append((i, j, k))
    started = clock.perf_counter()
    outcomes = map_parallel(_run, tasks, workers=settings.workers, progress=stage("simulating"))
    timings["simulation"] = clock.perf_counter() - started
    timings["runs"] = float(len(tasks))

    shape = (len(settings.strategies), len(settings.theta0_values))
    nominal = np.full((*shape, len(CONTROL_METRICS)), np.nan)
    perturbed = np.full((*shape, len(cases), len(CONTROL_METRICS)), np.nan)
    runs: dict[str, SimulationResult] = {}
    errors: dict[str, str] = {}
    for task, slot, (values, result) in zip(tasks, slots, outcomes):
        if isinstance(values, str):
            errors[task.label] = values
            continue
        (nominal if len(slot) == 2 else perturbed)[slot] = [values[name] for name in METRIC_NAMES]
        if result is not None:
            runs[settings.strategies[slot[0]]] = result
    coords = {"strategy": list(settings.strategies),
              "theta0": ("theta0", np.array(settings.theta0_values), {"units": "rad"})}
    return ControlStudy(robot=robot, silo=where, settings=settings, laws=laws, design_errors=design_errors,
                        metrics=_dataset(nominal, coords),
                        robustness=_dataset(perturbed, {**coords, "case": [case.name for case in cases]}),
                        runs=runs, cases=cases, errors=errors, timings=timings)


#: The true/model frequency ratios of the insensitivity curves.
RATIOS = np.linspace(0.5, 1.5, 201)


def insensitivity(robot: Robot, ratios: np.ndarray = RATIOS) -> xr.Dataset:
    """Residual vibration of each shaper design against the true/model frequency ratio, at both modes.

    The shapers are those of the shaped trolley move: for the robot's two linear modes
    with the arms at their stop (:func:`siro.control.shaping.robot_shaper`, ZV, ZVD and
    EI); each mode's frequency is scaled by the ratio while the shaper keeps the model's.
    """
    from siro.analysis.damping import modal_damping_ratios
    from siro.analysis.modes import linear_modes

    alpha = robot.arms.stop_angle
    modes = linear_modes(robot, alpha)
    damping = modal_damping_ratios(robot, alpha)
    designs = ("zv", "zvd", "ei")
    values = np.array([[robot_shaper(robot, alpha, design=name).insensitivity(w, ratios, zeta)
                        for w, zeta in zip(modes.angular_frequencies, damping)] for name in designs])
    return xr.Dataset(
        {"residual_vibration": (("shaper", "mode", "ratio"), values,
                                {"units": "1", "description": "residual swing over the unshaped command's"})},
        coords={"shaper": [name.upper() for name in designs], "mode": ["lower (cable)", "higher (body)"],
                "ratio": ("ratio", ratios, {"units": "1", "description": "true over model frequency"}),
                "model_frequency": ("mode", np.asarray(modes.angular_frequencies), {"units": "rad/s"})})
