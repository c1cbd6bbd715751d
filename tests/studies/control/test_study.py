"""The control study: the goal's verdict from the numbers, the robustness cases, a quick study's tables."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from siro.control.strategies import design
from siro.description import default_robot
from siro.studies.control.cases import DEG, robustness_cases
from siro.studies.control.goal import Goal, goal_verdict
from siro.studies.control.study import insensitivity, quick_settings, run_study

GOAL = Goal()
MEETS = {"peak_psi": 1.9 * DEG, "settle_time": 9.5}


def _verdict(values=MEETS, robust=(3.9 * DEG, 1.0 * DEG), passed=(), **options):
    return {check.name: check.passed for check in goal_verdict(values, np.array(robust), list(passed), GOAL,
                                                               **options)}


def test_the_goal_is_met_when_every_number_is_inside():
    assert all(_verdict().values())


@pytest.mark.parametrize("change, failed", [
    ({"peak_psi": 2.01 * DEG}, "peak |psi|"),
    ({"settle_time": 10.01}, "settled below 1 deg"),
    ({"settle_time": math.inf}, "settled below 1 deg"),
])
def test_the_goal_flips_when_a_number_crosses_its_limit(change, failed):
    verdict = _verdict({**MEETS, **change})
    assert [name for name, ok in verdict.items() if not ok] == [failed]


def test_a_passed_limit_a_bad_robustness_case_or_a_failed_run_fails_the_goal():
    assert not _verdict(passed=["peak_hinge_speed"])["actuator limits"]
    assert not _verdict(robust=(4.01 * DEG,))["peak |psi| in every robustness case"]
    assert not _verdict(robust=(1.0 * DEG, math.nan))["peak |psi| in every robustness case"]
    assert not _verdict(robust=())["peak |psi| in every robustness case"]  # nothing shown, nothing met
    assert not any(_verdict(design_error="cannot be designed").values())


def _leaves(table: dict, prefix: str = "") -> dict:
    """``{"section.key": value}`` of a nested description."""
    flat = {}
    for key, value in table.items():
        if isinstance(value, dict):
            flat.update(_leaves(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def test_each_case_changes_one_thing_and_keeps_the_design():
    robot = default_robot()
    law = design(robot, "combined")
    cases = robustness_cases(robot)
    assert len({case.name for case in cases}) == len(cases) == 19
    nominal = _leaves(robot.to_dict())
    for case in cases:
        plant, controller = case.plant(robot), case.controller(law)
        changed = [key for key, value in _leaves(plant.to_dict()).items() if value != nominal[key]]
        assert len(changed) + len(case.law) == 1, case.name
        if changed:
            assert changed[0] in case.name
            assert controller is law  # the controller keeps its nominal design
        else:
            field = case.law[0][0]
            assert getattr(controller, field) != getattr(law, field)
            assert controller.gains is law.gains and controller.reference is law.reference
        assert case.controller(None) is None  # the passive robot has no law to perturb
    mass = next(case for case in cases if case.name == "platform.mass +20%")
    assert mass.plant(robot).platform.mass == pytest.approx(1.2 * robot.platform.mass)


@pytest.fixture(scope="module")
def quick():
    return run_study(default_robot(), quick_settings(workers=1))


def test_a_quick_study_fills_every_table(quick):
    settings = quick.settings
    assert settings.strategies == ("passive", "driven-opening", "combined")
    assert quick.metrics.sizes == {"strategy": 3, "theta0": 1}
    assert quick.robustness.sizes == {"strategy": 3, "theta0": 1, "case": 3}
    assert set(quick.runs) == set(settings.strategies) and not quick.errors
    # the passive robot is run on the robot cases only
    passive = quick.robustness["peak_psi"].sel(strategy="passive", theta0=settings.focus)
    assert np.isnan(passive.sel(case="delay 20 ms = 2 ticks")) and np.isfinite(passive.sel(case="platform.mass +20%"))
    assert quick.timings["runs"] == 3 + 3 * 3 - 1


def test_the_table_holds_what_the_runs_say(quick):
    """The metrics table is the focus runs' own numbers (the time histories plotted)."""
    for name, run in quick.runs.items():
        assert quick.row(name)["peak_psi"] == pytest.approx(float(np.abs(run["psi"]).max()), rel=1e-12)


def test_the_best_strategy_meets_most_of_the_goal(quick):
    best = quick.best()
    passed = {name: sum(check.passed for check in quick.verdict(name)) for name in quick.settings.strategies}
    assert passed[best] == max(passed.values())
    assert quick.row("passive")["peak_psi"] > 10 * DEG > quick.row(best)["peak_psi"]


def test_an_unknown_strategy_is_refused():
    with pytest.raises(ValueError, match="strategy = 'hover'"):
        dataclasses.replace(quick_settings(), strategies=("hover",))


def test_the_insensitivity_curves_vanish_at_the_model_frequency():
    """ZV and ZVD cancel their mode exactly at ratio 1 (undamped robot); away from it they do not."""
    data = insensitivity(default_robot(), np.array([0.7, 1.0, 1.3]))
    residual = data.residual_vibration
    for shaper in ("ZV", "ZVD"):
        np.testing.assert_allclose(residual.sel(shaper=shaper, ratio=1.0), 0.0, atol=1e-9)
    assert float(residual.sel(shaper="ZV", ratio=0.7).min()) > 0.05
    # the closed-form ZV of one mode: |cos(pi r / 2)| times the other mode's factor (at most 1)
    assert float(residual.sel(shaper="ZV", ratio=1.3, mode="lower (cable)")) <= abs(math.cos(math.pi * 1.3 / 2)) + 1e-9


def test_two_workers_give_the_numbers_of_one(quick):
    """The pool only moves the runs: the tables are bit for bit those of a serial study."""
    parallel = run_study(default_robot(), quick_settings(workers=2))
    assert parallel.metrics.identical(quick.metrics) and parallel.robustness.identical(quick.robustness)
