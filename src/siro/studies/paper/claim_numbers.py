"""The numbers the paper's claims rest on, read from a computed study.

:func:`claim_numbers` gathers them into a :class:`ClaimNumbers`, which
:mod:`siro.studies.paper.claims` judges without looking at the study again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.simulation import SimulationResult
from siro.studies.paper.study import DEG, FIGURE_THETA0, VARIANTS, Case, PaperStudy


@dataclass(frozen=True)
class VariantNumbers:
    """What the figure claims read from the runs of one arm mode and stop model.

    Times in s, angles in rad, rates in rad/s; NaN where the run does not give the
    number (an arm that does not reach its shoulder within the run).

    Attributes
    ----------
    opening_time : float
        The later arm's first shoulder hit, theta0 = 0.4 deg.
    arm_openings : tuple of float
        Each arm's first shoulder hit, theta0 = 0.4 deg.
    small_swing, larger_swing : float
        Largest |psi| after the opening, theta0 = 0.4 and 2.5 deg.
    rate_during_opening : float
        Largest |psi_dot| before the first shoulder hit, theta0 = 2.5 deg.
    rate_after_impact : float
        |psi_dot| just after the first shoulder impact, theta0 = 2.5 deg.
    """

    opening_time: float
    arm_openings: tuple[float, float]
    small_swing: float
    larger_swing: float
    rate_during_opening: float
    rate_after_impact: float


@dataclass(frozen=True)
class ClaimNumbers:
    """Every number the claims rest on (SI units, angles in rad).

    Attributes
    ----------
    variants : dict of (arms, contact) to VariantNumbers
        The figure runs of each variant of :data:`VARIANTS`.
    paper_model_opening : float
        Opening time with the paper's eq (6), symmetric arms, theta0 = 0.4 deg, s.
    small_swing_sweep : dict of str to float
        Largest |psi| after the opening over theta0 < 0.5 deg, per arm mode, the robot's stops
        (free space, as every number here: the paper modelled no wall).
    lyapunov_theta0, exponent, spread : ndarray
        The largest Lyapunov exponent (1/s) and its spread (1/s) against theta0 (rad).
    largest_tilt_beyond : float
        Largest |psi| after the opening over the free-space sweep's theta0 > 3 deg, independent arms.
    locked_by : float
        When both arms of the independent-arm figure runs are locked on their shoulders
        for good, s; NaN if an arm does not end locked there.
    attenuation, damped_attenuation : float
        :func:`attenuation_ratio` of the theta0 = 2.5 deg run, without and with the preset.
    fixed_swing, fixed_theta : float
        Largest |psi| and |theta| with the arms fixed open, theta0 = 2.5 deg.
    stops : str
        The robot file's contact model, which the sweeps and the exponents use.
    damping : tuple of float
        The robot file's pivot, hook and arm damping, N m s/rad.
    damping_ratio, figure_duration, damped_duration : float
        The preset's damping ratio; the figure and damped runs' durations, s.
    """

    variants: dict[tuple[str, str], VariantNumbers]
    paper_model_opening: float
    small_swing_sweep: dict[str, float]
    lyapunov_theta0: np.ndarray
    exponent: np.ndarray
    spread: np.ndarray
    largest_tilt_beyond: float
    locked_by: float
    attenuation: float
    damped_attenuation: float
    fixed_swing: float
    fixed_theta: float
    stops: str
    damping: tuple[float, float, float]
    damping_ratio: float
    figure_duration: float
    damped_duration: float


def attenuation_ratio(result: SimulationResult) -> float:
    """Largest |psi| over the last 5 s over that over the 5 s after the opening.

    NaN when the arms do not both open or the run ends less than 10 s after the opening
    (the two windows would overlap).
    """
    opening = result.opened_at()
    time, psi = result.time, np.abs(result["psi"])
    if not time[-1] >= opening + 10.0:
        return math.nan
    first = psi[(time >= opening) & (time < opening + 5.0)].max()
    return float(psi[time >= time[-1] - 5.0].max() / first)


def _variant_numbers(study: PaperStudy, arms: str, contact: str) -> VariantNumbers:
    small = study.run_metrics[Case(FIGURE_THETA0[0], arms, contact)]
    larger = study.run_metrics[Case(FIGURE_THETA0[1], arms, contact)]
    run = study.runs[Case(FIGURE_THETA0[1], arms, contact)]
    opening = run.time < np.fmin(larger.opening_time_arm1, larger.opening_time_arm2)  # none if neither opens
    return VariantNumbers(
        opening_time=small.opening_time, arm_openings=(small.opening_time_arm1, small.opening_time_arm2),
        small_swing=small.peak_psi_after_opening, larger_swing=larger.peak_psi_after_opening,
        rate_during_opening=float(np.abs(run["psi_dot"][opening]).max()) if opening.any() else math.nan,
        rate_after_impact=abs(larger.psi_dot_after_impact))


def _locked_by(results: list[SimulationResult]) -> float:
    """When every run's arms are last locked on their shoulders, s; NaN if an arm does not end so."""
    times = []
    for result in results:
        for arm in (1, 2):
            last = [e for e in result.events if e.involves(arm)][-1:]
            if not (last and last[0].kind == "lock" and last[0].stop == "shoulder"):
                return math.nan
            times.append(last[0].time)
    return max(times)


def claim_numbers(study: PaperStudy) -> ClaimNumbers:
    """Read the numbers every claim rests on from the study."""
    robot, sweep, stops = study.robot, study.free_theta_sweep, study.robot.contact.model
    below = sweep.theta0 < 0.5 * DEG
    # the sweep's points below 0.5 deg and the figure case at 0.4 deg, whichever of them exist
    small_swing_sweep = {
        arms: float(np.fmax(sweep.peak_psi_after_opening.sel(arms=arms).where(below).max(),
                            study.run_metrics[Case(FIGURE_THETA0[0], arms, stops)].peak_psi_after_opening))
        for arms in ("independent", "symmetric")}
    beyond = sweep.peak_psi_after_opening.sel(arms="independent").where(sweep.theta0 > 3.0 * DEG)
    fixed = study.run_metrics[Case(FIGURE_THETA0[1], "fixed", "rigid")]
    return ClaimNumbers(
        variants={(arms, contact): _variant_numbers(study, arms, contact) for arms, contact in VARIANTS},
        paper_model_opening=study.run_metrics[Case(FIGURE_THETA0[0], "symmetric", "rigid", "paper")].opening_time,
        small_swing_sweep=small_swing_sweep,
        lyapunov_theta0=study.lyapunov.theta0.values, exponent=study.lyapunov.exponent.values,
        spread=study.lyapunov.spread.values,
        largest_tilt_beyond=float(beyond.max()) if bool(beyond.notnull().any()) else math.nan,
        locked_by=_locked_by([study.runs[Case(theta0, "independent", stops)] for theta0 in FIGURE_THETA0]),
        attenuation=attenuation_ratio(study.damped_runs["undamped"]),
        damped_attenuation=attenuation_ratio(study.damped_runs["damped"]),
        fixed_swing=fixed.peak_psi_after_opening, fixed_theta=fixed.peak_theta_after_opening,
        stops=stops, damping=(robot.damping.pivot, robot.damping.hook, robot.damping.arms),
        damping_ratio=study.settings.damping_ratio, figure_duration=study.settings.figure_duration,
        damped_duration=study.settings.damped_duration)
