"""Loading, validating and writing robot descriptions."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from siro.description import (
    DEFAULT_ROBOT_PATH,
    DescriptionError,
    Robot,
    default_robot,
    load_robot,
    robot_from_dict,
)


def default_data() -> dict[str, Any]:
    """A fresh, mutable copy of the default description in TOML units."""
    return copy.deepcopy(default_robot().to_dict())


def with_value(dotted: str, value: Any) -> dict[str, Any]:
    """The default description with one dotted key set (or removed for ``...``)."""
    data = default_data()
    section, _, key = dotted.rpartition(".")
    table = data.setdefault(section, {}) if section else data
    if value is ...:
        del table[key]
    else:
        table[key] = value
    return data


# --------------------------------------------------------------------------
# The shipped default
# --------------------------------------------------------------------------


def test_default_robot_has_the_documented_values() -> None:
    robot = default_robot()
    assert robot.gravity == 9.81
    assert (robot.cable.length, robot.cable.hook_mass) == (5.0, 3.0)
    p = robot.platform
    assert (p.mass, p.inertia, p.hinge_depth, p.hinge_offset) == (80.0, 12.0, 0.6, 0.3)
    assert p.cm_depth == p.hinge_depth == 0.6  # the documented default
    a = robot.arms
    assert (a.mass, a.length) == (10.0, 1.5)
    assert a.inertia == pytest.approx(10.0 * 1.5**2 / 12.0, rel=1e-15)
    # Angles are stored in radians.
    assert a.fold_angle == 0.0
    assert a.release_angle == pytest.approx(math.radians(2.0), rel=1e-15)
    assert a.stop_angle == pytest.approx(math.radians(100.0), rel=1e-15)
    c = robot.contact
    assert (c.model, c.restitution, c.stiffness, c.exponent, c.damping) == (
        "rigid",
        0.0,
        1.0e8,
        1.5,
        3.0e8,
    )
    d = robot.damping
    assert (d.pivot, d.hook, d.arms) == (0.0, 0.0, 0.0)


def test_default_is_a_100_kg_robot_that_fits_the_manhole() -> None:
    robot = default_robot()
    assert robot.platform.mass + 2 * robot.arms.mass == 100.0
    assert 2 * robot.platform.hinge_offset < 0.8


def test_default_file_documents_the_assumptions() -> None:
    text = DEFAULT_ROBOT_PATH.read_text(encoding="utf-8")
    assert "assumption" in text.lower()
    assert "manhole" in text
    assert "own centre of mass" in text.lower()


def test_load_robot_none_and_path_give_the_default() -> None:
    assert load_robot() == default_robot()
    assert load_robot(None) == default_robot()
    assert load_robot(DEFAULT_ROBOT_PATH) == default_robot()
    assert load_robot(str(DEFAULT_ROBOT_PATH)) == default_robot()


def test_robot_is_frozen() -> None:
    robot = default_robot()
    with pytest.raises(AttributeError):
        robot.gravity = 1.0  # type: ignore[misc]
    with pytest.raises(AttributeError):
        robot.arms.mass = 1.0  # type: ignore[misc]


# --------------------------------------------------------------------------
# Defaults of optional keys, and what is allowed
# --------------------------------------------------------------------------


def test_optional_keys_take_their_defaults() -> None:
    data = default_data()
    data["platform"]["hinge_depth"] = 0.7
    data["arms"]["mass"] = 12.0
    data["arms"]["length"] = 2.0
    for section, key in [
        ("platform", "cm_depth"),
        ("arms", "inertia"),
        ("contact", "stiffness"),
        ("contact", "exponent"),
        ("contact", "damping"),
    ]:
        del data[section][key]
    robot = robot_from_dict(data)
    assert robot.platform.cm_depth == 0.7
    assert robot.arms.inertia == pytest.approx(12.0 * 2.0**2 / 12.0, rel=1e-15)
    assert (robot.contact.stiffness, robot.contact.exponent, robot.contact.damping) == (
        1.0e8,
        1.5,
        3.0e8,
    )


@pytest.mark.parametrize(
    ("dotted", "value"),
    [
        ("platform.hinge_depth", 0.0),
        ("platform.cm_depth", 0.0),
        ("platform.hinge_offset", 0.0),
        ("contact.restitution", 1.0),
        ("contact.exponent", 1.0),
        ("contact.damping", 0.0),
        ("contact.model", "compliant"),
        ("arms.release_angle", 0.0),  # fold <= release: equality allowed
        ("arms.stop_angle", 179.9),
        ("cable.length", 4),  # ints are fine for floats
        ("damping.arms", 2.5),
    ],
)
def test_boundary_values_are_accepted(dotted: str, value: Any) -> None:
    robot = robot_from_dict(with_value(dotted, value))
    assert robot.to_dict()[dotted.split(".")[0]][dotted.split(".")[1]] == value


def test_integers_become_floats() -> None:
    robot = robot_from_dict(with_value("cable.length", 4))
    assert isinstance(robot.cable.length, float)


# --------------------------------------------------------------------------
# Every rule: one DescriptionError, one line, naming the key and the value
# --------------------------------------------------------------------------

REQUIRED_KEYS = [
    "gravity",
    "cable.length",
    "cable.hook_mass",
    "platform.mass",
    "platform.inertia",
    "platform.hinge_depth",
    "platform.hinge_offset",
    "arms.mass",
    "arms.length",
    "arms.fold_angle",
    "arms.release_angle",
    "arms.stop_angle",
    "contact.model",
    "contact.restitution",
    "damping.pivot",
    "damping.hook",
    "damping.arms",
]
POSITIVE_KEYS = [
    "gravity",
    "cable.length",
    "cable.hook_mass",
    "platform.mass",
    "platform.inertia",
    "arms.mass",
    "arms.length",
    "arms.inertia",
    "contact.stiffness",
]
NON_NEGATIVE_KEYS = [
    "platform.hinge_depth",
    "platform.hinge_offset",
    "platform.cm_depth",
    "contact.damping",
    "damping.pivot",
    "damping.hook",
    "damping.arms",
]
ANGLE_KEYS = ["arms.fold_angle", "arms.release_angle", "arms.stop_angle"]
NUMERIC_KEYS = [
    *POSITIVE_KEYS,
    *NON_NEGATIVE_KEYS,
    *ANGLE_KEYS,
    "contact.restitution",
    "contact.exponent",
]



def shown_number(dotted: str, text: str) -> str:
    """How a bad number is shown: angles carry their unit, degrees."""
    return f"{text} deg" if dotted in ANGLE_KEYS else text


# (dotted key, bad value, text the value is shown as, a fragment of the rule)
BAD_VALUES: list[tuple[str, Any, str, str]] = [
    *[(k, 0.0, "0.0", "positive finite") for k in POSITIVE_KEYS],
    *[(k, -1.0, "-1.0", "positive finite") for k in POSITIVE_KEYS],
    *[(k, -0.1, "-0.1", ">= 0") for k in NON_NEGATIVE_KEYS],
    *[(k, math.nan, shown_number(k, "nan"), "finite") for k in NUMERIC_KEYS],
    *[(k, math.inf, shown_number(k, "inf"), "finite") for k in NUMERIC_KEYS],
    *[(k, -math.inf, shown_number(k, "-inf"), "finite") for k in NUMERIC_KEYS],
    *[(k, True, "true", "not a boolean") for k in NUMERIC_KEYS],
    *[(k, "1.0", '"1.0"', "not a string") for k in NUMERIC_KEYS],
    ("cable.length", [1.0], "[1.0]", "not an array"),
    ("arms.mass", {"value": 1.0}, "{...}", "not a table"),
    ("contact.exponent", 0.5, "0.5", ">= 1"),
    ("contact.exponent", 0.0, "0.0", ">= 1"),
    ("contact.restitution", -0.01, "-0.01", "[0, 1]"),
    ("contact.restitution", 1.5, "1.5", "[0, 1]"),
    ("contact.model", "elastic", '"elastic"', '"rigid", "compliant"'),
    ("contact.model", "Rigid", '"Rigid"', '"rigid", "compliant"'),
    ("contact.model", 1, "1", '"rigid", "compliant"'),
    *[(k, -1.0, "-1.0 deg", "[0, 180) deg") for k in ANGLE_KEYS],
    *[(k, 180.0, "180.0 deg", "[0, 180) deg") for k in ANGLE_KEYS],
    *[(k, 250, "250 deg", "[0, 180) deg") for k in ANGLE_KEYS],
]


def assert_one_line_error(data: Any, *fragments: str) -> DescriptionError:
    """Validation fails with a one-line DescriptionError containing every fragment."""
    with pytest.raises(DescriptionError) as info:
        robot_from_dict(data, source="test.toml")
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("test.toml: ")
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return info.value


@pytest.mark.parametrize(("dotted", "value", "shown", "rule"), BAD_VALUES)
def test_bad_value_is_rejected(dotted: str, value: Any, shown: str, rule: str) -> None:
    error = assert_one_line_error(with_value(dotted, value), f"{dotted} = {shown}: ", rule)
    assert error.key == dotted
    assert isinstance(error, ValueError)


@pytest.mark.parametrize("dotted", REQUIRED_KEYS)
def test_missing_key_is_rejected(dotted: str) -> None:
    assert_one_line_error(with_value(dotted, ...), dotted, "missing")


@pytest.mark.parametrize("section", ["cable", "platform", "arms", "contact", "damping"])
def test_missing_section_is_rejected(section: str) -> None:
    data = default_data()
    del data[section]
    assert_one_line_error(data, f"[{section}]", "missing")


@pytest.mark.parametrize(
    ("dotted", "value", "shown"),
    [
        ("cable.lenght", 5.0, "5.0"),
        ("arms.colour", "red", '"red"'),
        ("damping.platform", 0.0, "0.0"),
        ("mass", 100.0, "100.0"),
    ],
)
def test_unknown_key_is_rejected(dotted: str, value: Any, shown: str) -> None:
    assert_one_line_error(with_value(dotted, value), f"{dotted} = {shown}", "unknown key")


def test_unknown_section_is_rejected() -> None:
    data = default_data()
    data["motor"] = {"power": 1.0}
    assert_one_line_error(data, "motor = {...}", "unknown section")


def test_section_that_is_not_a_table_is_rejected() -> None:
    data = default_data()
    data["cable"] = 5.0
    assert_one_line_error(data, "cable = 5.0", "must be a table")


def test_document_that_is_not_a_table_is_rejected() -> None:
    assert_one_line_error([1, 2], "must be a table")


@pytest.mark.parametrize(
    ("fold", "release", "stop", "shown"),
    [
        (2.0, 1.0, 100.0, "arms.release_angle = 1.0 deg"),  # release before fold
        (0.0, 100.0, 100.0, "arms.release_angle = 100.0 deg"),  # release at the stop
        (0.0, 120.0, 100.0, "arms.release_angle = 120.0 deg"),  # release past the stop
        (120.0, 110.0, 100.0, "arms.release_angle = 110.0 deg"),  # fold past the stop
    ],
)
def test_angles_must_be_ordered(fold: float, release: float, stop: float, shown: str) -> None:
    data = default_data()
    data["arms"].update(fold_angle=fold, release_angle=release, stop_angle=stop)
    assert_one_line_error(
        data,
        f"{shown}: angles must satisfy fold_angle <= release_angle < stop_angle",
        f"(fold {fold!r}, stop {stop!r})",
    )


def test_angle_order_message_matches_the_documented_example() -> None:
    data = with_value("arms.fold_angle", 2.0)
    data["arms"]["release_angle"] = 1.0
    with pytest.raises(DescriptionError) as info:
        robot_from_dict(data)
    assert str(info.value) == (
        "<dict>: arms.release_angle = 1.0 deg: angles must satisfy "
        "fold_angle <= release_angle < stop_angle (fold 2.0, stop 100.0)"
    )


def test_mass_message_matches_the_documented_example() -> None:
    with pytest.raises(DescriptionError) as info:
        robot_from_dict(with_value("arms.mass", -1.0))
    assert str(info.value) == "<dict>: arms.mass = -1.0: must be a positive finite number"


# --------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------


def test_load_robot_from_a_file(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    robot = default_robot().replace(**{"cable.length": 3.0})
    path.write_text(robot.to_toml(), encoding="utf-8")
    assert load_robot(path) == robot
    assert load_robot(str(path)) == robot


def test_missing_file_names_the_path_and_the_reason(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.toml"
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    message = str(info.value)
    assert str(path) in message
    assert "No such file" in message
    assert "\n" not in message


def test_directory_is_not_a_file(tmp_path: Path) -> None:
    with pytest.raises(DescriptionError, match="cannot read"):
        load_robot(tmp_path)


@pytest.mark.parametrize(
    "text",
    ["gravity = = 9.81\n", "[cable\nlength = 5.0\n", "gravity = 9.81\ngravity = 9.81\n"],
)
def test_file_that_is_not_toml_names_the_path_and_the_reason(tmp_path: Path, text: str) -> None:
    path = tmp_path / "broken.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    message = str(info.value)
    assert message.startswith(f"{path}: not valid TOML: ")
    assert "line" in message  # tomllib's reason says where
    assert "\n" not in message


def test_file_that_is_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00gravity")
    with pytest.raises(DescriptionError, match="not valid TOML"):
        load_robot(path)


def test_bad_value_in_a_file_names_the_path(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(default_robot().to_toml().replace("mass = 10.0", "mass = -10.0"))
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    assert str(info.value) == f"{path}: arms.mass = -10.0: must be a positive finite number"


# --------------------------------------------------------------------------
# Round trips and replace
# --------------------------------------------------------------------------


def odd_robot() -> Robot:
    """A robot whose values have no short decimal form, angles included."""
    data = default_data()
    data["platform"]["cm_depth"] = 0.123456789
    data["arms"].update(fold_angle=1 / 3, release_angle=math.pi, stop_angle=97.123456789)
    data["contact"].update(model="compliant", restitution=0.7, exponent=1.0)
    data["damping"].update(pivot=0.1, hook=1e-5, arms=2.0e-3)
    return robot_from_dict(data)


@pytest.mark.parametrize("robot", [default_robot(), odd_robot()], ids=["default", "odd"])
def test_to_dict_round_trips(robot: Robot) -> None:
    assert robot_from_dict(robot.to_dict()) == robot


@pytest.mark.parametrize("robot", [default_robot(), odd_robot()], ids=["default", "odd"])
def test_to_toml_round_trips(robot: Robot) -> None:
    text = robot.to_toml()
    assert tomllib.loads(text) == robot.to_dict()
    assert robot_from_dict(tomllib.loads(text)) == robot


def test_to_dict_is_toml_shaped_with_angles_in_degrees() -> None:
    data = default_robot().to_dict()
    assert list(data) == ["gravity", "cable", "platform", "arms", "contact", "damping"]
    assert list(data["platform"]) == ["mass", "inertia", "hinge_depth", "hinge_offset", "cm_depth"]
    assert list(data["contact"]) == ["model", "restitution", "stiffness", "exponent", "damping"]
    assert data["arms"]["release_angle"] == 2.0  # exactly, not 2.0000000000000004
    assert data["arms"]["stop_angle"] == 100.0
    assert data["arms"]["inertia"] == 1.875  # resolved


def test_angles_round_trip_exactly_for_many_values() -> None:
    rng = np.random.default_rng(7)
    degrees = np.concatenate([rng.uniform(0.0, 90.0, 300), np.arange(0.0, 90.0, 0.1)])
    for fold in degrees:
        data = default_data()
        data["arms"].update(fold_angle=float(fold), release_angle=float(fold))
        robot = robot_from_dict(data)
        assert robot_from_dict(robot.to_dict()) == robot


def test_replace_changes_values_in_toml_units() -> None:
    robot = default_robot()
    changed = robot.replace(**{"cable.length": 3.0, "arms.release_angle": 5.0, "gravity": 1.62})
    assert changed.cable.length == 3.0
    assert changed.arms.release_angle == math.radians(5.0)
    assert changed.gravity == 1.62
    assert changed.platform == robot.platform
    assert robot.cable.length == 5.0  # the original is untouched


def test_replace_with_no_changes_is_equal() -> None:
    assert default_robot().replace() == default_robot()


def test_replace_none_restores_a_default() -> None:
    robot = default_robot().replace(**{"arms.inertia": 1.875, "arms.length": 2.0})
    assert robot.arms.inertia == 1.875  # an inertia set explicitly is kept
    rederived = robot.replace(**{"arms.inertia": None})
    assert rederived.arms.inertia == pytest.approx(10.0 * 2.0**2 / 12.0, rel=1e-15)


@pytest.mark.parametrize(
    ("changes", "fragment"),
    [
        ({"arms.mass": -1.0}, "arms.mass = -1.0"),
        ({"arms.release_angle": 150.0}, "arms.release_angle = 150.0 deg"),
        ({"cable.lenght": 1.0}, "cable.lenght = 1.0: unknown key"),
        ({"motor.power": 1.0}, "motor = {...}: unknown section"),
        ({"cable.length": None}, "cable.length: missing"),
    ],
)
def test_replace_revalidates(changes: dict[str, Any], fragment: str) -> None:
    with pytest.raises(DescriptionError) as info:
        default_robot().replace(**changes)
    assert fragment in str(info.value)
