"""Each key is declared once, and the default files document exactly the declared keys, with units.

The declarations (dataclass fields made by :func:`siro.description.keys.key`) are
the one list of keys; the shipped files ``default_robot.toml`` and
``default_silo.toml`` are what a user reads. A key counts as documented by a line
``key = value``, or ``# key = value`` for one whose default is derived (the 3-D
sections, ``platform.cm_depth``, a rectangular hole's sides), in its section (a
``[name]`` or ``# [name]`` header). Its unit must be written in the comment just
above it or in the section's opening comment.
"""

from __future__ import annotations

import dataclasses
import re
from importlib.resources import files

import pytest

from siro.description import body3d, silo
from siro.description.body3d import Body3D
from siro.description.keys import keys_of, tables_of
from siro.description.robot import Robot
from siro.description.rules import Field
from siro.description.silo import Silo

_HEADER = re.compile(r"^(?:# )?\[(\w+)\]\s*$")
_KEY = re.compile(r'^(?:# )?(\w+) = (?:-?[\d.]+(?:e[+-]?\d+)?|"[^"]*"|true|false)\s*$')


def _declared_robot() -> dict[str, dict[str, Field]]:
    return {**tables_of(Robot), **tables_of(Body3D, "platforms")}


def _declared_silo() -> dict[str, dict[str, Field]]:
    tables = dict(tables_of(Silo))
    tables["hole"] = {**tables["hole"], **silo._HOLE_SIZES["circular"]}  # a circle's size key
    return tables


def _documented(name: str) -> dict[str, dict[str, str]]:
    """Keys of a default file by section ("" for the top level), each with the comments that explain it."""
    text = (files("siro") / "data" / name).read_text()
    found: dict[str, dict[str, str]] = {}
    section, intro, block, above, in_intro = "", "", [], "", True
    for raw in text.splitlines():
        stripped = raw.strip()
        if header := _HEADER.match(stripped):
            section, intro, block, above, in_intro = header.group(1), "", [], "", True
            found.setdefault(section, {})
        elif match := _KEY.match(stripped):
            if in_intro:
                intro, in_intro = " ".join(block), False
            # keys written one after another share the comment above the first
            above = " ".join(block) if block else above
            found.setdefault(section, {})[match.group(1)] = f"{intro} {above}"
            block = []
        elif stripped.startswith("#"):
            block.append(stripped.lstrip("# "))
        elif not stripped and section == "":  # the file's preamble ends at a blank line
            block = []
    return found


def _names_unit(comment: str, unit: str) -> bool:
    # the unit as a word of its own: "m" must not be found inside "mass"
    return re.search(rf"(?<![\w^/]){re.escape(unit)}(?![\w^])", comment) is not None


@pytest.mark.parametrize(("name", "declared"), [
    ("default_robot.toml", _declared_robot()),
    ("default_silo.toml", _declared_silo()),
])
def test_the_default_file_documents_exactly_the_declared_keys(name, declared):
    documented = _documented(name)
    assert {s: set(keys) for s, keys in documented.items()} == {s: set(keys) for s, keys in declared.items()}


@pytest.mark.parametrize(("name", "declared"), [
    ("default_robot.toml", _declared_robot()),
    ("default_silo.toml", _declared_silo()),
])
def test_each_key_is_documented_with_its_unit(name, declared):
    documented = _documented(name)
    missing = [f"{section}.{key} ({spec.unit})" for section, keys in declared.items()
               for key, spec in keys.items()
               if spec.unit and not _names_unit(documented[section][key], spec.unit)]
    assert missing == []


def test_angles_are_declared_in_degrees():
    for declared in (_declared_robot(), _declared_silo()):
        for section, keys in declared.items():
            for key, spec in keys.items():
                assert spec.angle == (spec.unit in ("deg", "deg/s")), f"{section}.{key}"


def test_every_field_of_a_description_is_declared():
    """A field is a key, a section or computed from the context: none is a bare copy of another.

    The robot's two plain fields hold no value of a key: its 3-D sections, and the
    record of which keys its description left out (``omitted``, outside equality).
    """
    classes = {part.cls for cls in (Robot, Body3D, Silo) for part in _sections(cls)} | {Robot, Body3D, Silo}
    for cls in classes:
        plain = [f.name for f in dataclasses.fields(cls) if not f.metadata]
        assert plain == (["body3d", "omitted"] if cls is Robot else []), cls


def _sections(cls: type) -> list:
    from siro.description.keys import sections_of
    return list(sections_of(cls).values())


def test_the_3d_sections_follow_body3d():
    assert body3d.SECTIONS_3D == tuple(tables_of(Body3D, "platforms"))
    assert set(keys_of(Body3D)) <= set(tables_of(Body3D, "platforms")["platforms"])


def test_description_modules_do_not_import_each_other_in_a_circle():
    """robot.py holds a Body3D; body3d.py reads the planar robot's values only, robot3d.py sits above both."""
    import ast
    import inspect

    from siro.description import robot as robot_module

    def imports(module) -> set[str]:
        tree = ast.parse(inspect.getsource(module))
        guarded = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                   and "TYPE_CHECKING" in ast.unparse(node.test) for n in ast.walk(node)}
        return {node.module for node in ast.walk(tree)
                if isinstance(node, ast.ImportFrom) and node.module and id(node) not in guarded}

    assert "siro.description.robot" not in imports(body3d)
    assert "siro.description.robot3d" not in imports(robot_module)
