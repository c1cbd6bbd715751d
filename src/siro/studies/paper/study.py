"""The paper's dynamic study (§4), reproduced on a robot description and extended.

:func:`run_study` computes everything the report of ``siro paper`` shows: the time
histories of the paper's Figs 4-7 for each arm mode and contact model, the paper's
model against the rigid-body one, sweeps of the initial swing, Lyapunov exponents and
Poincare sections, modes along the opening, a damping preset, and maps of the
conditions that keep the tilt below a limit. It returns data only; the presentation
layer draws it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from siro.analysis import damping, modes, poincare, swing_lyapunov
from siro.analysis.metrics import SwingMetrics, swing_metrics
from siro.description import Robot
from siro.description.keys import tables_of
from siro.simulation import SimulationResult, simulate
from siro.sweeps.backends import default_workers, map_parallel
from siro.sweeps.grid import RunSpec
from siro.sweeps.in_memory import sweep

DEG = math.pi / 180

StageProgress = Callable[[str, int, int], None]
"""``progress(stage, done, total)``."""


@dataclass(frozen=True)
class StudySettings:
    """How much the study computes (angles in rad, times in s).

    The defaults take a few minutes on two cores.
    """

    theta0_values: np.ndarray = field(default_factory=lambda: np.linspace(0.0, 6.0, 121) * DEG)
    psi0_values: np.ndarray = field(default_factory=lambda: np.linspace(-10.0, 10.0, 41) * DEG)
    duration: float = 20.0
    figure_duration: float = 10.0
    lyapunov_theta0: np.ndarray = field(default_factory=lambda: np.linspace(0.0, 6.0, 61) * DEG)
    lyapunov_duration: float = 60.0
    lyapunov_interval: float = 0.5
    lyapunov_perturbation: float = 1e-8
    poincare_theta0: tuple[float, ...] = (0.4 * DEG, 2.5 * DEG, 4.0 * DEG, 6.0 * DEG)
    poincare_duration: float = 300.0
    map_points: int = 41
    tilt_limit: float = 5.0 * DEG
    damping_ratio: float = 0.02
    damped_duration: float = 60.0
    workers: int = field(default_factory=default_workers)


def quick_settings() -> StudySettings:
    """Coarse grids and short runs: checks the whole pipeline in well under a minute."""
    return StudySettings(
        theta0_values=np.linspace(0.0, 6.0, 13) * DEG, psi0_values=np.linspace(-10.0, 10.0, 5) * DEG,
        duration=10.0, figure_duration=6.0, lyapunov_theta0=np.array([1.0, 4.0]) * DEG, lyapunov_duration=10.0,
        lyapunov_interval=1.0,
        poincare_theta0=(2.5 * DEG, 4.0 * DEG), poincare_duration=30.0, map_points=5, damped_duration=20.0,
    )


@dataclass(frozen=True)
class Case:
    """One time-history case of the paper's figures."""

    theta0: float
    arms: str
    contact: str
    model: str = "rigid-body"

    @property
    def label(self) -> str:
        model = "" if self.model == "rigid-body" else f", {self.model} model"
        return f"theta0 = {self.theta0 / DEG:g} deg, {self.arms} arms, {self.contact} stops{model}"


@dataclass(frozen=True)
class PaperStudy:
    """Everything the report shows; see :func:`run_study`.

    Attributes
    ----------
    robot, settings
        What was studied and how.
    runs : dict of Case to SimulationResult
        The figures' time histories (and the paper-model runs).
    run_metrics : dict of Case to SwingMetrics
    theta_sweep, psi_sweep : xarray.Dataset
        Swing metrics against theta0 (and psi0), dimension ``arms`` too.
    lyapunov : xarray.Dataset
        Largest exponent against theta0 with its spread.
    sections : dict of float to poincare section
    modes_alpha, modes_length : xarray.Dataset
    damped_robot : Robot
        The robot with the damping preset.
    damped_runs : dict of str to SimulationResult
        ``"undamped"`` and ``"damped"`` at theta0 = 2.5 deg.
    damped_sweep : xarray.Dataset
    maps : dict of str to xarray.Dataset
        Peak tilt after opening over theta0 and one design parameter each.
    """

    robot: Robot
    settings: StudySettings
    runs: dict
    run_metrics: dict
    theta_sweep: object
    psi_sweep: object
    lyapunov: object
    sections: dict
    modes_alpha: object
    modes_length: object
    damped_robot: Robot
    damped_runs: dict
    damped_sweep: object
    maps: dict


FIGURE_THETA0 = (0.4 * DEG, 2.5 * DEG)
#: The arm modes and stop models of the figures, (arms, contact).
VARIANTS: tuple[tuple[str, str], ...] = (
    ("independent", "rigid"), ("independent", "compliant"), ("symmetric", "rigid"), ("symmetric", "compliant"),
)
#: The design parameter of each map: its name in words and its range in robot file units.
MAP_AXES = {
    "arms.release_angle": ("release angle", (0.5, 20.0)),
    "cable.length": ("cable length", (1.0, 10.0)),
    "contact.restitution": ("restitution", (0.0, 0.9)),
}


def design_unit(key: str) -> str:
    """The unit of a robot key as its file gives it (``"deg"``, ``"m"``; ``""`` for a ratio)."""
    section, _, name = key.rpartition(".")
    return tables_of(Robot)[section][name].unit


def figure_cases() -> list[Case]:
    """The paper's Figs 4-7 cases for each arm mode and contact model, and eq (6)'s."""
    cases = [Case(theta0, arms, contact) for theta0 in FIGURE_THETA0 for arms, contact in VARIANTS]
    cases += [Case(theta0, "fixed", "rigid") for theta0 in FIGURE_THETA0]
    cases += [Case(theta0, "symmetric", "rigid", "paper") for theta0 in FIGURE_THETA0]
    return cases


def _case_run(robot: Robot, duration: float, case: Case) -> SimulationResult:
    variant = robot.replace(**{"contact.model": case.contact})
    alpha0 = robot.arms.stop_angle if case.arms == "fixed" else None
    return simulate(variant, theta0=case.theta0, arms=case.arms, model=case.model, alpha0=alpha0,
                    duration=duration, sample_rate=500.0)


def _lyapunov_point(robot: Robot, settings: StudySettings, theta0: float) -> dict[str, float]:
    estimate = swing_lyapunov.swing_lyapunov(robot, theta0=theta0, duration=settings.lyapunov_duration,
                                       interval=settings.lyapunov_interval,
                                       perturbation=settings.lyapunov_perturbation)
    return {"exponent": estimate.exponent, "spread": estimate.spread}


def lyapunov_method(settings: StudySettings) -> str:
    """How the exponents of the study are estimated, in one paragraph."""
    return (
        "Benettin's method: a reference run and a perturbed run start "
        f"{settings.lyapunov_perturbation:g} apart; their separation is measured in (theta, psi, "
        "theta_dot/w, psi_dot/w) with w = sqrt(g/l), and the perturbed run is pulled back to that distance "
        f"every {settings.lyapunov_interval:g} s over {settings.lyapunov_duration:g} s, opening included; the "
        "exponent is the mean log-stretch per second. The perturbed run's arms are kept equal to the "
        "reference's so that both stay in the same hybrid phase. The spread is the batch-means standard error "
        "over the second half. Impacts make the flow non-smooth, so this is a finite-time estimate."
    )


def run_study(robot: Robot, settings: StudySettings = StudySettings(), *,
              progress: StageProgress | None = None) -> PaperStudy:
    """Compute the whole study.

    Parameters
    ----------
    robot : Robot
    settings : StudySettings
    progress : callable, optional
        ``progress(stage, done, total)`` after each unit of work.
    """
    import xarray as xr

    def stage(name: str):
        return None if progress is None else functools.partial(progress, name)

    workers = settings.workers
    cases = figure_cases()
    results = map_parallel(functools.partial(_case_run, robot, settings.figure_duration), cases, workers=workers,
                           progress=stage("time histories (Figs 4-7)"))
    runs = dict(zip(cases, results))
    run_metrics: dict[Case, SwingMetrics] = {case: swing_metrics(result) for case, result in runs.items()}

    arms_modes = ("independent", "symmetric")
    theta_sweep = xr.concat(
        [sweep(robot, {"theta0": settings.theta0_values}, spec=RunSpec(arms=arms, duration=settings.duration),
               workers=workers, progress=stage(f"theta0 sweep, {arms} arms")) for arms in arms_modes],
        dim=xr.DataArray(list(arms_modes), dims="arms", name="arms"),
    )
    psi_sweep = xr.concat(
        [sweep(robot, {"psi0": settings.psi0_values}, spec=RunSpec(arms=arms, duration=settings.duration),
               workers=workers, progress=stage(f"psi0 sweep, {arms} arms")) for arms in arms_modes],
        dim=xr.DataArray(list(arms_modes), dims="arms", name="arms"),
    )

    exponents = map_parallel(functools.partial(_lyapunov_point, robot, settings),
                             list(settings.lyapunov_theta0), workers=workers, progress=stage("Lyapunov exponents"))
    lyapunov_data = xr.Dataset(
        {
            "exponent": ("theta0", [e["exponent"] for e in exponents], {"units": "1/s"}),
            "spread": ("theta0", [e["spread"] for e in exponents], {"units": "1/s"}),
        },
        coords={"theta0": ("theta0", settings.lyapunov_theta0, {"units": "rad"})},
    )
    lyapunov_data.attrs["method"] = lyapunov_method(settings)

    long_runs = map_parallel(
        functools.partial(_case_run, robot, settings.poincare_duration),
        [Case(theta0, "independent", "rigid") for theta0 in settings.poincare_theta0],
        workers=workers, progress=stage("Poincare sections"))
    sections = {theta0: poincare.poincare_section(result)
                for theta0, result in zip(settings.poincare_theta0, long_runs)}

    arms = robot.arms
    alphas = np.linspace(arms.release_angle, arms.stop_angle, 99)
    modes_alpha = modes.modes_along_opening(robot, alphas)
    modes_length = modes.modes_against_cable_length(robot, np.linspace(1.0, 10.0, 46), arms.stop_angle)

    damped_robot = damping.damping_preset(robot, damping_ratio=settings.damping_ratio)
    damped_cases = {"undamped": robot, "damped": damped_robot}
    damped_results = map_parallel(
        functools.partial(_damped_run, settings.damped_duration), list(damped_cases.values()), workers=workers,
        progress=stage("damping preset"))
    damped_runs = dict(zip(damped_cases, damped_results))
    damped_sweep = sweep(damped_robot, {"theta0": settings.theta0_values[::4]},
                         spec=RunSpec(duration=settings.damped_duration), workers=workers,
                         progress=stage("theta0 sweep with damping"))

    maps = {}
    theta_grid = np.linspace(0.0, 6.0, settings.map_points) * DEG
    for key, (_, (low, high)) in MAP_AXES.items():
        maps[key] = sweep(robot, {"theta0": theta_grid, key: np.linspace(low, high, settings.map_points)},
                          spec=RunSpec(duration=settings.duration), workers=workers,
                          progress=stage(f"map: theta0 x {key}"))
    return PaperStudy(robot=robot, settings=settings, runs=runs, run_metrics=run_metrics, theta_sweep=theta_sweep,
                      psi_sweep=psi_sweep, lyapunov=lyapunov_data, sections=sections, modes_alpha=modes_alpha,
                      modes_length=modes_length, damped_robot=damped_robot, damped_runs=damped_runs,
                      damped_sweep=damped_sweep, maps=maps)


def _damped_run(duration: float, robot: Robot) -> SimulationResult:
    return simulate(robot, theta0=2.5 * DEG, duration=duration, sample_rate=200.0)
