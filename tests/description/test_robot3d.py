"""The 3-D sections: defaults derived from the planar robot, rules and one-line errors."""

from __future__ import annotations

import math

import pytest

import siro
from siro.description import DescriptionError, load_robot
from siro.description.body3d import (
    ARM_COUNT,
    body3d_from_dict,
    check_fits,
    default_body3d,
)
from siro.description.mass_properties import body_mass
from siro.description.robot import SECTIONS_3D
from siro.description.robot3d import load_robot3d
from siro.description.silo import default_silo, silo_from_dict


@pytest.fixture(scope="module")
def planar():
    return siro.default_robot()


def test_the_default_keeps_the_robot_mass_and_the_arms(planar):
    body = default_body3d(planar)
    total = body.top.mass + body.bottom.mass + body.tool.mass + 2 * ARM_COUNT * body.arms.mass
    assert total == pytest.approx(body_mass(planar), rel=1e-12)
    assert body.arms.length == planar.arms.length and body.arms.stop_angle == planar.arms.stop_angle
    assert body.arms.azimuths() == pytest.approx((0.0, 2 * math.pi / 3, 4 * math.pi / 3))
    assert body.step == pytest.approx(2.5)


def test_to_dict_rebuilds_an_equal_body(planar):
    body = body3d_from_dict({"arms3d": {"azimuth": 30.0, "mass": 4.0}, "tool": {"mass": 0.0}}, planar)
    assert body3d_from_dict(body.to_dict(), planar) == body


@pytest.mark.parametrize(("data", "message"), [
    ({"platforms": {"step": 1.0}},
     "<dict>: platforms.step = 1.0 m: the platforms intersect"),
    ({"platforms": {"step": 2.0}},
     "<dict>: platforms.step = 2.0 m: the platforms intersect: the bottom platform (its top face at the step, "
     "its folded arm tips at 1.1 m) must stay below the top platform's bottom face at 1.2 m"),
    ({"attachment": {"x": 0.3, "y": 0.1}},
     "<dict>: attachment.x = 0.3 (y = 0.1): the cable is attached outside the body: 0.316228 m from the axis, "
     "more than the platform radius 0.3 m"),
    ({"arms3d": {"mass": -1}}, "<dict>: arms3d.mass = -1: must be a positive finite number"),
    ({"arms3d": {"stop_angle": 1.0}}, "<dict>: arms3d.release_angle = 2.0 deg: angles must satisfy"),
    ({"tool": {"mass": "heavy"}}, '<dict>: tool.mass = "heavy": must be a number, not a string'),
    ({"silo": {"diameter": 3.0}}, "<dict>: silo = {...}: unknown section (expected [platforms], [arms3d]"),
    ({"wheels": {}}, "<dict>: wheels = {...}: unknown section (expected [platforms], [arms3d], [tool]"),
])
def test_bad_3d_descriptions_give_one_line_naming_key_value_and_rule(planar, data, message):
    with pytest.raises(DescriptionError) as error:
        body3d_from_dict(data, planar)
    assert str(error.value).startswith(message)
    assert "\n" not in str(error.value)


def test_a_file_with_3d_sections_loads_both_parts(tmp_path, planar):
    path = tmp_path / "robot.toml"
    path.write_text(planar.to_toml() + "\n[arms3d]\nazimuth = 15\n")
    robot, body = load_robot3d(path)
    assert robot.body3d == body and body.arms.azimuth == pytest.approx(math.radians(15))
    assert robot.replace(**{"cable.length": 4.0}).body3d == body  # the 3-D part survives a change
    assert load_robot(path) == robot and "[arms3d]" in robot.to_toml()
    path.write_text(planar.to_toml() + "\n[arms3d]\nmass = -1\n")
    with pytest.raises(DescriptionError, match=f"^{path}: arms3d.mass = -1"):
        load_robot(path)


def _silo(**cylinder):
    data = default_silo().to_dict()
    data["cylinder"].update(cylinder)
    return silo_from_dict(data)


@pytest.mark.parametrize(("cylinder", "message"), [
    ({"diameter": 3.5},
     "<silo>: arms3d.length = 1.5 m: the arms do not fit inside the silo: they reach 1.84 m from the axis, "
     "the silo radius is 1.75 m"),
    ({"height": 8.0},
     "<silo>: cylinder.height = 8.0 m: the robot does not fit in the silo: it hangs down to 8.7 m below the roof"),
])
def test_a_robot_that_does_not_fit_the_silo_is_named(planar, cylinder, message):
    with pytest.raises(DescriptionError) as error:
        check_fits(default_body3d(planar), planar, _silo(**cylinder))
    assert str(error.value).startswith(message)


def test_the_default_robot_fits_the_default_silo(planar):
    check_fits(default_body3d(planar), planar, default_silo())


def test_robot_py_and_robot3d_name_the_same_sections(planar):
    assert tuple(default_body3d(planar).to_dict()) == SECTIONS_3D
