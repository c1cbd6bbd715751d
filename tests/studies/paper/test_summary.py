"""The report's opening summary: computed from the study's numbers, and it follows them."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from siro.description import default_robot
from siro.description.silo import default_silo, silo_from_dict
from siro.studies.paper.study import (
    ARM_MODES,
    DEG,
    MAP_AXES,
    StudySettings,
    is_safe,
    quick_settings,
    run_study,
    safe_range,
)
from siro.studies.paper.summary import summary_numbers, summary_sentences


def small_settings() -> StudySettings:
    """Just enough for the summary: the theta0 sweep every 0.5 deg and 4 x 4 maps; the rest minimal."""
    return dataclasses.replace(
        quick_settings(), psi0_values=np.array([0.0]), figure_duration=2.0, lyapunov_theta0=np.array([1.0]) * DEG,
        lyapunov_duration=1.0, poincare_theta0=(2.5 * DEG,), poincare_duration=5.0, map_points=4,
        damped_duration=3.0, workers=2)


@pytest.fixture(scope="module")
def studies():
    tables = default_silo().to_dict()
    wide = silo_from_dict({**tables, "cylinder": {**tables["cylinder"], "diameter": 6.0}})
    return {"default": run_study(default_robot(), small_settings()),
            "wide": run_study(default_robot(), small_settings(), silo=wide)}


def first_index(flags) -> int | None:
    """The first True, by hand: the reference the summary's numbers are held to."""
    for index, flag in enumerate(flags):
        if flag:
            return index
    return None


def test_safe_range_starts_at_the_smallest_swing_and_ends_at_the_first_unsafe_one():
    theta0 = np.array([3.0, 0.0, 1.0, 2.0])
    assert safe_range(theta0, np.array([True, True, True, False])) == (1.0, 2.0)  # 3.0 is safe, beyond a gap
    assert safe_range(theta0, np.ones(4, bool)) == (3.0, math.inf)
    largest, first = safe_range(theta0, np.array([True, False, True, True]))
    assert math.isnan(largest) and first == 0.0


def test_each_number_of_the_summary_is_the_studys(studies):
    study = studies["default"]
    sentences = summary_sentences(summary_numbers(study))
    assert len(sentences) == 1 + len(ARM_MODES) + 3
    limit = study.settings.tilt_limit
    for arms, sentence in zip(ARM_MODES, sentences[1:]):
        sweep = study.theta_sweep.sel(arms=arms)
        theta0 = sweep.theta0.values
        tilt = sweep.peak_psi_after_opening.values
        touches = sweep.wall_contacts.values > 0
        safe = [t < limit and not touch for t, touch in zip(tilt, touches)]
        unsafe = first_index([not ok for ok in safe])
        assert sentence.startswith(f"{arms.capitalize()} arms")
        if unsafe not in (None, 0):
            assert f"safe up to theta0 = {theta0[unsafe - 1] / DEG:.2f} deg" in sentence
        over = first_index(tilt >= limit)
        if over is not None:
            assert (f"from theta0 = {theta0[over] / DEG:.2f} deg the tilt after the opening reaches "
                    f"{limit / DEG:g} deg ({tilt[over] / DEG:.1f} deg there, up to {np.nanmax(tilt) / DEG:.1f} deg"
                    in sentence)
        hit = first_index(touches)
        if hit is not None:
            fastest = np.nanmax(np.where(touches, sweep.peak_wall_impact_speed.values, np.nan))
            assert (f"from theta0 = {theta0[hit] / DEG:.2f} deg the robot hits the wall, at up to {fastest:.2f} m/s"
                    in sentence)
    # separate arms hit their shoulders one after the other and kick the body: a narrower safe range than coupled ones
    numbers = summary_numbers(study)
    assert numbers.arms["independent"].safe_up_to < numbers.arms["symmetric"].safe_up_to
    # the lever: the map's best safe range, read again from the map
    levers = sentences[-2]
    best = {}
    for key in MAP_AXES:
        data = study.maps[key]
        best[key] = max(np.nan_to_num(safe_range(data.theta0.values, is_safe(data.sel({key: value}), limit).values)[0],
                                      nan=-1.0) for value in data[key].values)
    first = max(best, key=best.get)
    if best[first] > 0:
        assert levers.startswith(f"What to change: the {MAP_AXES[first][0]} moves the safe range")
        assert f"safe up to theta0 = {best[first] / DEG:.2f} deg" in levers


def test_the_summary_follows_the_silo(studies):
    default, wide = (summary_sentences(summary_numbers(studies[name])) for name in ("default", "wide"))
    assert "the 4 m silo" in default[0] and "the 6 m silo" in wide[0]
    # 6 m across, the walls 3 m from the pivot: no point gets further from the hook than hypot(0.6, 0.3) + 1.5 =
    # 2.17 m, nor the hook further than 5 sin(6 deg) = 0.52 m from the axis while |theta| <= 6 deg, so nothing
    # touches, and coupled arms are safe until their tilt passes the limit
    for sentence in wide[1:4]:
        assert "hits the wall" not in sentence and "start in the wall" not in sentence
    assert "hits the wall" in default[2]
    symmetric = summary_numbers(studies["wide"]).arms["symmetric"]
    assert symmetric.wall_from == math.inf and symmetric.first_unsafe == symmetric.tilt_from
    assert symmetric.safe_up_to > summary_numbers(studies["default"]).arms["symmetric"].safe_up_to


def test_the_summary_follows_its_numbers(studies):
    numbers = summary_numbers(studies["default"])
    independent = numbers.arms["independent"]
    calmer = dataclasses.replace(independent, safe_up_to=1.5 * DEG, first_unsafe=2.0 * DEG, tilt_from=math.inf,
                                 tilt_there=math.nan)
    changed = summary_sentences(dataclasses.replace(numbers, arms={**numbers.arms, "independent": calmer}))
    assert changed[1].startswith("Independent arms (the robot as described): safe up to theta0 = 1.50 deg; from "
                                 "theta0 = 2.50 deg the robot hits the wall")
    assert "tilt" not in changed[1]
    no_levers = [dataclasses.replace(lever, best=lever.own, safe_best=lever.safe_now) for lever in numbers.levers]
    words = summary_sentences(dataclasses.replace(numbers, levers=tuple(no_levers)))[-2]
    assert words.startswith("What to change: no single parameter of the maps")
