"""The paper's dynamic study (§4), reproduced on a robot description and extended to its silo.

:func:`run_study` computes everything the report of ``siro paper`` shows. In the silo,
where the robot works: sweeps of the initial swing for each arm mode with the wall's
clearance and impacts, and maps of the conditions that keep the tilt below a limit and
the robot off the wall. In free space, as the paper (its ADAMS model had no wall): the
time histories of its Figs 4-7 for each arm mode and contact model, its eq (6) against
the rigid-body model, Lyapunov exponents and Poincare sections, a damping preset; the
claims are judged there, like against like. Modes along the opening are linear and
touch nothing. It returns data only; the presentation layer draws it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from siro.analysis import damping, modes, poincare, swing_lyapunov
from siro.analysis.metrics import SwingMetrics, swing_metrics
from siro.description import Robot
from siro.description.keys import tables_of
from siro.description.silo import Silo, default_silo
from siro.model.contact_points import contact_positions
from siro.model.parameters import parameter_vector
from siro.simulation import SimulationResult, simulate
from siro.sweeps.backends import Progress, default_workers, map_parallel
from siro.sweeps.grid import RunSpec
from siro.sweeps.in_memory import sweep

if TYPE_CHECKING:
    import xarray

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
    robot, silo, settings
        What was studied, in which silo, and how.
    runs : dict of Case to SimulationResult
        The figures' time histories (and the paper-model runs), in free space.
    run_metrics : dict of Case to SwingMetrics
    silo_runs : dict of Case to SimulationResult
        The rigid-body figure cases again, in the silo.
    theta_sweep : xarray.Dataset
        Swing metrics against theta0 in the silo, dimension ``arms`` (:data:`ARM_MODES`)
        too; NaN and an ``error`` where a run fails or starts in the wall.
    start_clearance : xarray.DataArray
        The robot's clearance to the wall at the start of each run of ``theta_sweep``,
        m (negative: it starts in the wall, which only fixed arms, held open, can).
    free_theta_sweep : xarray.Dataset
        Against theta0 in free space, independent and symmetric arms (the claims').
    psi_sweep : xarray.Dataset
        Against psi0 in the silo, independent and symmetric arms.
    lyapunov : xarray.Dataset
        Largest exponent against theta0 with its spread (free space).
    sections : dict of float to poincare section
    modes_alpha, modes_length : xarray.Dataset
    damped_robot : Robot
        The robot with the damping preset.
    damped_runs : dict of str to SimulationResult
        ``"undamped"`` and ``"damped"`` at theta0 = 2.5 deg (free space).
    damped_sweep : xarray.Dataset
    maps : dict of str to xarray.Dataset
        Swing and wall metrics in the silo over theta0 and one design parameter each,
        whose grid holds the robot's own value.
    """

    robot: Robot
    silo: Silo
    settings: StudySettings
    runs: dict
    run_metrics: dict
    silo_runs: dict
    theta_sweep: object
    start_clearance: object
    free_theta_sweep: object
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
#: The arm modes of the theta0 sweep and the wall: each arm free (the robot as built),
#: coupled (the paper's assumption) and held open (its Fig 6).
ARM_MODES: tuple[str, ...] = ("independent", "symmetric", "fixed")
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


def silo_words(silo: Silo) -> str:
    """The silo in a few words: ``"the 4 m silo, the cable's pivot on its axis"``."""
    offset = silo.lifting_arm.pivot_offset
    where = ("on its axis" if offset == 0.0 else
             f"{abs(offset):g} m off its axis towards the {'right' if offset > 0 else 'left'} wall")
    return f"the {silo.cylinder.diameter:g} m silo, the cable's pivot {where}"


def is_safe(data: xarray.Dataset, tilt_limit: float) -> xarray.DataArray:
    """Where a run is safe: the largest tilt after the opening below ``tilt_limit`` (rad) and no wall contact.

    ``data`` holds swing metrics (a sweep's dataset); a run that failed, started in the
    wall or never opened has NaN metrics and is not safe.
    """
    return (data.peak_psi_after_opening < tilt_limit) & (data.wall_contacts == 0)


def safe_range(theta0: np.ndarray, safe: np.ndarray) -> tuple[float, float]:
    """``(largest_safe, first_unsafe)``: the safe range of initial swings from the smallest one, rad.

    ``largest_safe`` is the last theta0 before the first unsafe one (NaN when the
    smallest is unsafe); ``first_unsafe`` is inf when every theta0 is safe.
    """
    order = np.argsort(theta0)
    angles, ok = np.asarray(theta0, dtype=float)[order], np.asarray(safe, dtype=bool)[order]
    unsafe = np.flatnonzero(~ok)
    first = int(unsafe[0]) if unsafe.size else angles.size
    return (float(angles[first - 1]) if first else math.nan,
            float(angles[first]) if first < angles.size else math.inf)


def figure_cases() -> list[Case]:
    """The paper's Figs 4-7 cases for each arm mode and contact model, and eq (6)'s."""
    cases = [Case(theta0, arms, contact) for theta0 in FIGURE_THETA0 for arms, contact in VARIANTS]
    cases += [Case(theta0, "fixed", "rigid") for theta0 in FIGURE_THETA0]
    cases += [Case(theta0, "symmetric", "rigid", "paper") for theta0 in FIGURE_THETA0]
    return cases


def starting_angle(robot: Robot, arms: str) -> float:
    """The arms' initial opening angle, rad: fixed arms are held open at the stop, others start released."""
    return robot.arms.stop_angle if arms == "fixed" else robot.arms.release_angle


def _case_run(robot: Robot, duration: float, silo: Silo | None, case: Case) -> SimulationResult:
    """One figure case, in ``silo`` (None: free space)."""
    variant = robot.replace(**{"contact.model": case.contact})
    return simulate(variant, theta0=case.theta0, arms=case.arms, model=case.model,
                    alpha0=starting_angle(robot, case.arms), duration=duration, sample_rate=500.0, silo=silo,
                    wall=silo is not None)


def start_clearance(robot: Robot, silo: Silo, theta0: float, alpha0: float) -> float:
    """The robot's smallest gap to the wall at rest at ``theta0`` with both arms at ``alpha0``, m.

    Negative when a point starts beyond a wall line (the engine refuses that start).
    """
    x = contact_positions(np.array([theta0, 0.0, alpha0, alpha0]), parameter_vector(robot))[:, 0]
    right, left = silo.wall_distances()
    return float(min(np.min(right - x), np.min(x + left)))


def _lyapunov_point(robot: Robot, settings: StudySettings, theta0: float) -> dict[str, float]:
    # free space: the paper's chaos claim is on a robot without a wall
    estimate = swing_lyapunov.swing_lyapunov(robot, theta0=theta0, duration=settings.lyapunov_duration,
                                             interval=settings.lyapunov_interval,
                                             perturbation=settings.lyapunov_perturbation, wall=False)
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


def _over_arms(robot: Robot, axes: dict, arm_modes: tuple[str, ...], spec: RunSpec, workers: int,
               stage: Callable[[str], Progress | None]) -> object:
    """The sweep of ``axes`` for each arm mode, stacked along ``arms``."""
    import xarray as xr

    where = "in free space" if not spec.wall else "in the silo"
    name = "/".join(axes)
    runs = [sweep(robot, axes, spec=replace(spec, arms=arms, alpha0=starting_angle(robot, arms)),
                  workers=workers, progress=stage(f"{name} sweep, {arms} arms, {where}")) for arms in arm_modes]
    return xr.concat(runs, dim=xr.DataArray(list(arm_modes), dims="arms", name="arms"))


def map_grid(robot: Robot, key: str, points: int) -> np.ndarray:
    """The design values of a map: :data:`MAP_AXES`' range in ``points`` values and the robot's own value.

    In the robot file's units, sorted; the robot's value is kept so that the map says
    what its design gives and what a change would.
    """
    _, (low, high) = MAP_AXES[key]
    section, _, name = key.rpartition(".")
    own = robot.to_dict()[section][name]
    return np.union1d(np.linspace(low, high, points), [own])


def run_study(robot: Robot, settings: StudySettings = StudySettings(), *, silo: Silo | None = None,
              progress: StageProgress | None = None) -> PaperStudy:
    """Compute the whole study.

    Parameters
    ----------
    robot : Robot
    settings : StudySettings
    silo : Silo, optional
        Where the robot swings (default :func:`siro.description.silo.default_silo`).
    progress : callable, optional
        ``progress(stage, done, total)`` after each unit of work.
    """
    import xarray as xr

    def stage(name: str) -> Progress | None:
        return None if progress is None else functools.partial(progress, name)

    silo = default_silo() if silo is None else silo
    workers = settings.workers
    cases = figure_cases()
    results = map_parallel(functools.partial(_case_run, robot, settings.figure_duration, None), cases,
                           workers=workers, progress=stage("time histories (Figs 4-7), free space"))
    runs = dict(zip(cases, results))
    run_metrics: dict[Case, SwingMetrics] = {case: swing_metrics(result) for case, result in runs.items()}
    # the paper's eq (6) stays in free space, as the paper: it modelled no wall
    rigid_body = [case for case in cases if case.model == "rigid-body"]
    silo_runs = dict(zip(rigid_body, map_parallel(
        functools.partial(_case_run, robot, settings.figure_duration, silo), rigid_body, workers=workers,
        progress=stage("time histories in the silo"))))

    in_silo = RunSpec(duration=settings.duration, silo=silo)
    theta_sweep = _over_arms(robot, {"theta0": settings.theta0_values}, ARM_MODES, in_silo, workers, stage)
    clearance = [[start_clearance(robot, silo, theta0, starting_angle(robot, arms))
                  for theta0 in settings.theta0_values] for arms in ARM_MODES]
    start = xr.DataArray(clearance, coords={"arms": list(ARM_MODES), "theta0": theta_sweep.theta0},
                         dims=("arms", "theta0"), name="start_clearance", attrs={"units": "m"})
    free_theta_sweep = _over_arms(robot, {"theta0": settings.theta0_values}, ARM_MODES[:2],
                                  RunSpec(duration=settings.duration, wall=False), workers, stage)
    psi_sweep = _over_arms(robot, {"psi0": settings.psi0_values}, ARM_MODES[:2], in_silo, workers, stage)

    exponents = map_parallel(functools.partial(_lyapunov_point, robot, settings),
                             list(settings.lyapunov_theta0), workers=workers,
                             progress=stage("Lyapunov exponents, free space"))
    lyapunov_data = xr.Dataset(
        {
            "exponent": ("theta0", [e["exponent"] for e in exponents], {"units": "1/s"}),
            "spread": ("theta0", [e["spread"] for e in exponents], {"units": "1/s"}),
        },
        coords={"theta0": ("theta0", settings.lyapunov_theta0, {"units": "rad"})},
    )
    lyapunov_data.attrs["method"] = lyapunov_method(settings)

    long_runs = map_parallel(
        functools.partial(_case_run, robot, settings.poincare_duration, None),
        [Case(theta0, "independent", "rigid") for theta0 in settings.poincare_theta0],
        workers=workers, progress=stage("Poincare sections, free space"))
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
        progress=stage("damping preset, free space"))
    damped_runs = dict(zip(damped_cases, damped_results))
    damped_sweep = sweep(damped_robot, {"theta0": settings.theta0_values[::4]},
                         spec=RunSpec(duration=settings.damped_duration, wall=False), workers=workers,
                         progress=stage("theta0 sweep with damping, free space"))

    maps = {}
    theta_grid = np.linspace(0.0, 6.0, settings.map_points) * DEG
    for key in MAP_AXES:
        maps[key] = sweep(robot, {"theta0": theta_grid, key: map_grid(robot, key, settings.map_points)},
                          spec=in_silo, workers=workers, progress=stage(f"map in the silo: theta0 x {key}"))
    return PaperStudy(robot=robot, silo=silo, settings=settings, runs=runs, run_metrics=run_metrics,
                      silo_runs=silo_runs, theta_sweep=theta_sweep, start_clearance=start,
                      free_theta_sweep=free_theta_sweep, psi_sweep=psi_sweep, lyapunov=lyapunov_data,
                      sections=sections, modes_alpha=modes_alpha, modes_length=modes_length,
                      damped_robot=damped_robot, damped_runs=damped_runs, damped_sweep=damped_sweep, maps=maps)


def _damped_run(duration: float, robot: Robot) -> SimulationResult:
    return simulate(robot, theta0=2.5 * DEG, duration=duration, sample_rate=200.0, wall=False)
