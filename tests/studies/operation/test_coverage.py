"""Coverage of the wall: known answers, the jet's band, the arms' shadows, the missed regions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.description import default_robot
from siro.description.body3d import body3d_from_dict, default_body3d
from siro.description.silo import default_silo, silo_from_dict
from siro.studies.operation.coverage import (
    CLASSES,
    PressedArm,
    band_half_height,
    coverage,
    hidden,
    jet_band,
    wall_grid,
)
from siro.studies.operation.holding import contact_angle
from siro.studies.operation.layout import layout_of

STEP = 2.5  # the default 3-D robot's crawling step


def thin_armed_layout(band_height: float):
    """The default robot with arms and pads too thin to shade a cell, and a jet cleaning ``band_height``."""
    standoff = 1.0
    spread = 2.0 * math.degrees(math.atan(band_height / 2.0 / standoff))
    robot = default_robot().replace(**{"operation.jet_standoff": standoff, "operation.jet_spread": spread,
                                       "operation.jet_reach": 3.0, "operation.pad_width": 1e-7,
                                       "operation.pad_height": 1e-7})
    body = body3d_from_dict({"arms3d": {"thickness": 1e-7}}, robot)
    assert body.step == STEP
    return layout_of(robot, body)


def flat_silo(height: float):
    data = default_silo().to_dict()
    del data["hopper"]
    data["cylinder"]["height"] = height
    return silo_from_dict(data)


@pytest.mark.parametrize(("band", "fraction"), [(STEP, 1.0), (STEP / 2, 0.5)])
def test_band_against_step_gives_the_known_coverage(band: float, fraction: float) -> None:
    layout = thin_armed_layout(band)
    silo = flat_silo(4 * STEP)
    # nozzles at the middle of each step-high slice of the wall
    tops = [STEP / 2 + k * STEP + layout.step + layout.tool_below_hinge for k in range(4)]
    result = coverage(layout, silo, [tops], contact_angle(layout, silo.radius))
    assert result.fraction == pytest.approx(fraction, abs=0.005)
    assert result.band_half_height == pytest.approx(band / 2, rel=1e-12)
    if fraction < 1:  # three gaps a half step high between the bands, a quarter step at each end
        missed = (1 - fraction) * result.total_area
        assert result.area("between bands") == pytest.approx(0.75 * missed, rel=0.02)
        assert result.area("near the roof") == pytest.approx(0.125 * missed, rel=0.04)
        assert result.area("near the bottom") == pytest.approx(0.125 * missed, rel=0.04)


def test_band_half_height_is_set_by_the_fan_or_by_the_reach() -> None:
    assert band_half_height(0.5, 2.0, math.radians(90.0)) == pytest.approx(0.5, rel=1e-12)
    assert band_half_height(0.6, 1.0, math.radians(170.0)) == pytest.approx(0.8, rel=1e-12)
    assert band_half_height(1.5, 1.0, math.radians(90.0)) == 0.0


def test_jet_band_on_the_cylinder_matches_the_half_height() -> None:
    grid = wall_grid(flat_silo(10.0), height_cell=0.001)
    band = jet_band(grid, 5.0, 2.0 - 0.8, 1.5, math.radians(80.0))
    covered = grid.height[band]
    h = band_half_height(0.8, 1.5, math.radians(80.0))
    assert covered.min() == pytest.approx(5.0 - h, abs=1e-3) and covered.max() == pytest.approx(5.0 + h, abs=1e-3)


def test_wall_area_is_the_cylinder_plus_the_cone() -> None:
    silo = default_silo()
    grid = wall_grid(silo)
    r, big, depth = 0.25, 2.0, silo.hopper_depth
    expected = 2 * math.pi * big * 20.0 + math.pi * (big + r) * math.hypot(big - r, depth)
    assert grid.area.sum() * grid.azimuth.size == pytest.approx(expected, rel=1e-3)


def test_an_arm_hides_the_wall_beyond_its_pad_from_a_nozzle_below_it() -> None:
    grid = wall_grid(flat_silo(2.0), azimuth_cells=360, height_cell=0.01)
    arm = PressedArm(azimuth=math.radians(90.0), hinge_radius=0.3, hinge_height=1.0, pad_height=0.7)
    mask = hidden(grid, [arm], nozzle_height=0.4, nozzle_radius=1.2, pad_width=0.15, pad_height=0.1,
                  thickness=0.04, wall_radius=2.0)
    column = mask[:, 89]  # the cell centred at 89.5 deg, inside the arm's sector
    assert column[grid.height > 0.75].all()  # above the pad: the ray from below crosses the arm
    assert column[(grid.height > 0.66) & (grid.height < 0.74)].all()  # under the pad
    assert not column[grid.height < 0.64].any()  # below the pad the ray passes under the arm
    assert not mask[:, 80].any()  # 10 deg away nothing is hidden


def test_default_plan_stops_leave_gaps_that_the_fill_pass_closes() -> None:
    robot = default_robot()
    layout = layout_of(robot, default_body3d(robot))
    silo = default_silo()
    first = [18.9 - k * STEP for k in range(7)] + [3.1]
    fill = [17.65 - k * STEP for k in range(6)][::-1]
    result = coverage(layout, silo, [first, fill], contact_angle(layout, silo.radius))
    band = 2 * result.band_half_height
    # six full gaps of (step - band) all round the circumference; the last two stops overlap
    gaps = 6 * (STEP - band) * 2 * math.pi * silo.radius
    assert result.first_pass_missed["between bands"] == pytest.approx(gaps, rel=0.03)
    assert result.area("between bands") == 0.0
    assert set(np.unique(result.classes)) <= set(range(len(CLASSES)))
    assert 0.0 < result.area("behind the arm pads") < result.first_pass_missed["behind the arm pads"] + 1.0
