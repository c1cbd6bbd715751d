"""Issue 13's goal, judged from the numbers of a strategy's runs in one place."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from siro.studies.control.cases import DEG

__all__ = ["Goal", "GoalCheck", "goal_verdict"]


@dataclass(frozen=True)
class Goal:
    """Issue 13's goal for the best strategy (angles in rad, times in s)."""

    peak_psi: float = 2.0 * DEG
    settle_time: float = 10.0
    robust_peak_psi: float = 4.0 * DEG


@dataclass(frozen=True)
class GoalCheck:
    """One criterion of the goal: the value found, the limit, whether it is met."""

    name: str
    value: float
    limit: float
    passed: bool
    note: str = ""


def goal_verdict(values: dict[str, float], robust_peaks: np.ndarray, passed_limits: list[str], goal: Goal,
                 *, design_error: str | None = None) -> tuple[GoalCheck, ...]:
    """Each criterion of the goal judged from a run's metrics and its robustness cases' peak |psi|.

    Parameters
    ----------
    values : dict
        :func:`~siro.studies.control.metrics.control_metrics` of the nominal run.
    robust_peaks : ndarray
        Peak |psi| of every robustness case, rad (NaN: a failed run, which fails the criterion).
    passed_limits : list of str
        The actuator metrics past their limit (:func:`~siro.studies.control.metrics.exceeded`).
    goal : Goal
    design_error : str, optional
        The strategy could not be designed: every criterion fails with this note.

    Returns
    -------
    tuple of GoalCheck
        Peak |psi|, settling time, actuator limits, robustness, in that order.
    """
    peaks = np.asarray(robust_peaks, dtype=float)
    worst = float(np.max(peaks)) if peaks.size and not np.isnan(peaks).any() else (
        math.nan if peaks.size else math.inf)
    checks = (
        GoalCheck("peak |psi|", values["peak_psi"], goal.peak_psi, bool(values["peak_psi"] <= goal.peak_psi)),
        GoalCheck("settled below 1 deg", values["settle_time"], goal.settle_time,
                  bool(values["settle_time"] <= goal.settle_time)),
        GoalCheck("actuator limits", float(len(passed_limits)), 0.0, not passed_limits,
                  ", ".join(passed_limits) + " past the limit" if passed_limits else ""),
        GoalCheck("peak |psi| in every robustness case", worst, goal.robust_peak_psi,
                  bool(peaks.size and worst <= goal.robust_peak_psi),
                  "" if peaks.size else "no robustness case was run"),
    )
    if design_error is not None:
        return tuple(dataclasses.replace(check, passed=False, note=design_error) for check in checks)
    return checks
