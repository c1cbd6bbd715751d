"""Loading, validating and writing silo descriptions."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from siro.description import DescriptionError
from siro.description.silo import (
    DEFAULT_SILO_PATH,
    Silo,
    default_silo,
    load_silo,
    silo_from_dict,
)


def default_data() -> dict[str, Any]:
    return copy.deepcopy(default_silo().to_dict())


def with_value(dotted: str, value: Any) -> dict[str, Any]:
    """The default description with one dotted key set (``...`` removes it)."""
    data = default_data()
    section, _, key = dotted.partition(".")
    if value is ...:
        del data[section][key]
    else:
        data[section][key] = value
    return data


def rectangular() -> dict[str, Any]:
    data = default_data()
    data["hole"] = {"shape": "rectangular", "width": 0.8, "length": 0.6, "offset": 1.0}
    return data


def assert_one_line_error(data: Any, *fragments: str) -> DescriptionError:
    with pytest.raises(DescriptionError) as info:
        silo_from_dict(data, source="silo.toml")
    message = str(info.value)
    assert "\n" not in message and message.startswith("silo.toml: ")
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return info.value


def test_default_silo_is_the_papers_smallest() -> None:
    silo = default_silo()
    assert (silo.cylinder.diameter, silo.cylinder.height) == (4.0, 20.0)
    assert (silo.hole.shape, silo.hole.width, silo.hole.length, silo.hole.offset) == ("circular", 0.8, 0.8, 1.2)
    assert silo.cylinder.wall_friction == 0.5
    assert silo.hopper is not None and silo.hopper.angle == pytest.approx(math.radians(60.0), rel=1e-15)
    assert silo.roof.angle == 0.0
    assert (silo.lifting_arm.reach, silo.lifting_arm.depth) == (1.5, 0.5)


def test_default_file_documents_its_assumptions() -> None:
    text = DEFAULT_SILO_PATH.read_text(encoding="utf-8")
    assert "ASSUMPTION" in text and "80 cm" in text and "deg" in text
    assert load_silo() == load_silo(None) == load_silo(DEFAULT_SILO_PATH) == default_silo()


@pytest.mark.parametrize("data", [default_data(), rectangular(), {**default_data(), "roof": {"angle": 12.5}}],
                         ids=["default", "rectangular", "conical roof"])
def test_round_trips(data: dict[str, Any]) -> None:
    silo = silo_from_dict(data)
    assert silo_from_dict(silo.to_dict()) == silo
    assert silo_from_dict(tomllib.loads(silo.to_toml())) == silo


def test_rectangular_hole_keeps_its_sides_and_writes_them() -> None:
    silo = silo_from_dict(rectangular())
    assert (silo.hole.width, silo.hole.length) == (0.8, 0.6)
    assert list(silo.to_dict()["hole"]) == ["shape", "width", "length", "offset"]
    assert list(default_silo().to_dict()["hole"]) == ["shape", "diameter", "offset"]


def test_no_hopper_is_a_flat_floor_and_no_roof_a_flat_roof() -> None:
    data = default_data()
    del data["hopper"], data["roof"]
    silo = silo_from_dict(data)
    assert silo.hopper is None and silo.hopper_depth == 0.0 and silo.roof.angle == 0.0
    assert np.all(silo.wall_radius(np.array([-1.0, 0.0, 7.0])) == 2.0)
    assert "hopper" not in silo.to_dict()


def test_hopper_and_roof_geometry() -> None:
    data = default_data()
    data["roof"] = {"angle": 30.0}
    silo = silo_from_dict(data)
    depth = (2.0 - 0.25) * math.tan(math.radians(60.0))
    assert silo.hopper_depth == pytest.approx(depth, rel=1e-14)
    # the cone narrows from the cylinder's radius to the outlet's
    assert silo.wall_radius(np.array([0.0, -depth])) == pytest.approx([2.0, 0.25], rel=1e-12)
    # a conical roof meets the wall at the height and rises towards the axis
    assert silo.roof_height(np.array([2.0, 0.0])) == pytest.approx([20.0, 20.0 + 2.0 * math.tan(math.radians(30))])


BAD_VALUES: list[tuple[str, Any, str, str]] = [
    ("cylinder.diameter", 0.0, "cylinder.diameter = 0.0", "positive"),
    ("cylinder.height", -20.0, "cylinder.height = -20.0", "positive"),
    ("cylinder.wall_friction", 0.0, "cylinder.wall_friction = 0.0", "positive"),
    ("cylinder.wall_friction", math.nan, "cylinder.wall_friction = nan", "finite"),
    ("cylinder.diameter", "4", 'cylinder.diameter = "4"', "not a string"),
    ("cylinder.height", True, "cylinder.height = true", "not a boolean"),
    ("hopper.angle", 90.0, "hopper.angle = 90.0 deg", "(0, 90) deg"),
    ("hopper.angle", 0.0, "hopper.angle = 0.0 deg", "(0, 90) deg"),
    ("hopper.outlet_diameter", -0.1, "hopper.outlet_diameter = -0.1", ">= 0"),
    ("hopper.outlet_diameter", 4.0, "hopper.outlet_diameter = 4.0 m", "smaller than the cylinder's diameter 4"),
    ("roof.angle", 90.0, "roof.angle = 90.0 deg", "[0, 90) deg"),
    ("hole.shape", "oval", 'hole.shape = "oval"', 'must be one of "circular", "rectangular"'),
    ("hole.diameter", 0.0, "hole.diameter = 0.0", "positive"),
    ("hole.width", 0.8, "hole.width = 0.8", "a circular hole is sized by diameter, not width"),
    ("hole.offset", 1.7, "hole.offset = 1.7 m", "its far edge is 2.1 m from the axis, beyond the silo radius 2"),
    ("hole.offset", -1.0, "hole.offset = -1.0", ">= 0"),
    ("lifting_arm.reach", -0.5, "lifting_arm.reach = -0.5", ">= 0"),
    ("lifting_arm.depth", math.inf, "lifting_arm.depth = inf", "finite"),
    ("cylinder.colour", "grey", 'cylinder.colour = "grey"', "unknown key (expected one of diameter, height"),
]


@pytest.mark.parametrize(("dotted", "value", "shown", "rule"), BAD_VALUES)
def test_bad_value_names_the_key_the_value_and_the_rule(dotted: str, value: Any, shown: str, rule: str) -> None:
    error = assert_one_line_error(with_value(dotted, value), f"{shown}: ", rule)
    assert error.key == dotted


def test_rectangular_hole_rejects_a_diameter_and_needs_both_sides() -> None:
    data = rectangular()
    data["hole"]["diameter"] = 0.8
    assert_one_line_error(data, "hole.diameter = 0.8: a rectangular hole is sized by width and length")
    data = rectangular()
    del data["hole"]["length"]
    assert_one_line_error(data, "hole.length: missing required key")


def test_a_rectangular_hole_must_lie_on_the_roof_by_its_corner() -> None:
    data = rectangular()
    data["hole"].update(width=0.8, length=0.8, offset=1.5)  # corner at 1.5 + 0.566 > 2
    assert_one_line_error(data, "hole.offset = 1.5 m", "must lie on the roof")


@pytest.mark.parametrize("section", ["cylinder", "hole", "lifting_arm"])
def test_missing_required_section(section: str) -> None:
    data = default_data()
    del data[section]
    assert_one_line_error(data, f"[{section}]: missing required section")


@pytest.mark.parametrize("dotted", ["cylinder.diameter", "cylinder.wall_friction", "hole.shape", "hole.offset",
                                    "lifting_arm.depth", "hopper.angle"])
def test_missing_required_key(dotted: str) -> None:
    assert_one_line_error(with_value(dotted, ...), f"{dotted}: missing required key")


def test_unknown_section_and_non_tables() -> None:
    data = default_data()
    data["floor"] = {"angle": 0.0}
    assert_one_line_error(data, "floor = {...}: unknown section (expected [cylinder], [hopper]")
    data = default_data()
    data["hole"] = 0.8
    assert_one_line_error(data, "hole = 0.8: must be a table")
    assert_one_line_error([1], "a silo description must be a table")


def test_files_name_the_path_and_the_reason(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(DescriptionError, match=f"^{missing}: cannot read silo description: "):
        load_silo(missing)
    broken = tmp_path / "broken.toml"
    broken.write_text("[cylinder\n")
    with pytest.raises(DescriptionError, match="not valid TOML"):
        load_silo(broken)
    bad = tmp_path / "bad.toml"
    bad.write_text(default_silo().to_toml().replace("diameter = 4.0", "diameter = -4.0"))
    with pytest.raises(DescriptionError) as info:
        load_silo(bad)
    assert str(info.value) == f"{bad}: cylinder.diameter = -4.0: must be a positive finite number"


def test_a_written_silo_loads_back(tmp_path: Path) -> None:
    path = tmp_path / "silo.toml"
    silo = silo_from_dict(rectangular())
    path.write_text(silo.to_toml())
    assert load_silo(path) == silo
    assert isinstance(load_silo(str(path)), Silo)
