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


def test_toml_prints_a_complete_robot_file_that_reads_back(run, tmp_path):
    """main: ``siro params > my_robot.toml`` was not a robot file (the mass table follows the TOML)."""
    import siro

    robot = siro.default_robot().replace(**{"operation.payload": 35.0, "cable.length": 4.0})
    source = tmp_path / "robot.toml"
    source.write_text(robot.to_toml())
    done = run("params", source, "--toml")
    assert done.exit_code == 0
    written = tmp_path / "full.toml"
    written.write_text(done.output)
    assert siro.load_robot(written) == robot


def test_a_step_too_fine_is_refused_before_the_table(run, error_line):
    """main: ``siro params --step 1e-5`` built a table of ten million rows."""
    done = run("params", "--step", "1e-5")
    assert done.exit_code == 2
    assert error_line(done) == ("error: step = 1e-05 deg: must give at most 1000 rows over the 100 deg opening "
                                "(step >= 0.1 deg)")
