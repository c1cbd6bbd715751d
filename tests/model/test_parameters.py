"""The model's parameter vector reads declared robot keys, each one once."""

from __future__ import annotations

from siro.description import default_robot
from siro.model.parameters import PARAMETERS, parameter_vector


def test_every_parameter_reads_a_declared_robot_key_with_the_value_of_the_file():
    robot = default_robot()
    data = robot.to_dict()
    keys = [key for _, key in PARAMETERS]
    assert len(set(keys)) == len(keys)
    for (_, key), value in zip(PARAMETERS, parameter_vector(robot)):
        section, _, name = key.rpartition(".")
        assert value == (data[section][name] if section else data[name]), key


def test_a_changed_key_moves_its_parameter_only():
    base = parameter_vector(default_robot())
    changed = parameter_vector(default_robot().replace(**{"platform.hinge_offset": 0.45}))
    moved = [name for (name, _), a, b in zip(PARAMETERS, base, changed) if a != b]
    assert moved == ["hinge_offset"]
