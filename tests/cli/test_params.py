"""``siro params``: the resolved robot and its mass properties."""

from __future__ import annotations


def test_params_prints_the_mass_properties(run):
    result = run("params")
    assert result.exit_code == 0, result.output
    assert "hinge_depth = 0.6" in result.output
    assert "total with hook = 103 kg" in result.output
    assert "hanging pendulum" in result.output


def test_params_refuses_a_silo_file_as_the_robot(run, error_line):
    from siro.description.silo import DEFAULT_SILO_PATH

    line = error_line(run("params", DEFAULT_SILO_PATH))
    assert "is a silo description" in line and f"--silo {DEFAULT_SILO_PATH}" in line
