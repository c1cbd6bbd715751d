"""``siro plan``: verdicts printed, the report written, one-line errors with exit code 2.

The robot comes first and the silo as ``--silo``, as in every other command; the old
order ``siro plan SILO ROBOT`` is refused with one line saying what to use.
"""

from __future__ import annotations

import dataclasses

import pytest

from siro.description import default_robot
from siro.description.robot3d import load_robot3d
from siro.description.silo import DEFAULT_SILO_PATH, default_silo, load_silo


def test_plan_prints_a_verdict_per_check_and_writes_the_report(run, tmp_path) -> None:
    result = run("plan", "--out", str(tmp_path / "plan"))
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert sum(line.startswith(("pass  ", "FAIL  ")) for line in lines) == 10
    assert "FAIL  covered share of the wall (target 90%): margin -13.4%" in result.output
    assert "push force per ball screw 2260 N of 3000 N" in result.output
    assert (tmp_path / "plan" / "report.html").is_file() and (tmp_path / "plan" / "plan.json").is_file()


def test_plan_reads_both_descriptions_and_the_options(run, tmp_path, robot_file) -> None:
    silo = tmp_path / "silo.toml"
    silo.write_text(default_silo().to_toml().replace('shape = "circular"\ndiameter = 0.8',
                                                     'shape = "rectangular"\nwidth = 0.8\nlength = 0.8'))
    robot = robot_file(**{"operation.payload": 0.0})
    result = run("plan", str(robot), "--silo", str(silo), "--out", str(tmp_path / "plan"), "--coverage-target",
                 "0.7", "--safety-factor", "1.5", "--theta0", "0.25")
    assert result.exit_code == 0, result.output
    assert "pass  folded robot passes the rectangular hole" in result.output
    assert "one platform holds the robot (friction 0.5, safety factor 1.5)" in result.output
    assert "pass  covered share of the wall (target 70%)" in result.output
    assert "initial swing 0.25 deg" in result.output


def test_a_robot_alone_is_planned_in_the_default_silo(run, tmp_path, monkeypatch, robot_file) -> None:
    """A newcomer's ``siro plan my_robot.toml --out p``: that robot, the built-in silo."""
    robot_file("my_robot.toml", **{"operation.payload": 35.0})
    monkeypatch.chdir(tmp_path)
    result = run("plan", "my_robot.toml", "--out", "p")
    assert result.exit_code == 0, result.output
    # the report writes the robot with the 3-D sections the planner filled in: the same body, and
    # the same planar robot once the copy of those sections it carries is set aside
    planar, body = load_robot3d(tmp_path / "p" / "robot.toml")
    given, given_body = load_robot3d(tmp_path / "my_robot.toml")
    assert body == given_body and dataclasses.replace(planar, body3d=None) == given
    assert planar.operation.payload == 35.0
    assert load_silo(tmp_path / "p" / "silo.toml") == default_silo()


def test_the_old_order_with_two_files_is_one_line_saying_what_to_use(run, tmp_path, error_line,
                                                                    robot_file) -> None:
    robot = robot_file()
    result = run("plan", DEFAULT_SILO_PATH, robot, "--out", tmp_path / "plan")
    assert result.exit_code == 2
    assert error_line(result) == (f"error: plan takes [ROBOT.toml] then --silo SILO.toml; got two files: "
                                  f"{DEFAULT_SILO_PATH} {robot}")
    assert not (tmp_path / "plan").exists()


def test_a_silo_file_where_the_robot_goes_is_one_line_saying_what_to_use(run, tmp_path, error_line) -> None:
    result = run("plan", DEFAULT_SILO_PATH, "--out", tmp_path / "plan")
    assert result.exit_code == 2
    assert error_line(result) == (f"error: {DEFAULT_SILO_PATH} is a silo description, given where the robot goes: "
                                  f"give the robot file (or none, for the built-in robot) and the silo as "
                                  f"--silo {DEFAULT_SILO_PATH}")
    assert not (tmp_path / "plan").exists()


@pytest.mark.parametrize(("args", "message"), [
    (("plan", "--silo", "{tmp}/missing.toml"), "error: {tmp}/missing.toml: cannot read silo description"),
    (("plan", "--silo", "{tmp}/bad_silo.toml"), "error: {tmp}/bad_silo.toml: cylinder.diameter = -4.0: must be a positive"),
    (("plan", "{tmp}/bad_robot.toml", "--silo", "{silo}"), "error: {tmp}/bad_robot.toml: operation.stroke = 0.0: must be"),
    (("plan", "--safety-factor", "0.9"), "error: safety_factor = 0.9: must be a finite number >= 1"),
    (("plan", "--coverage-target", "0"), "error: coverage_target = 0.0: must lie in (0, 1]"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(run, tmp_path, args, message) -> None:
    (tmp_path / "bad_silo.toml").write_text(default_silo().to_toml().replace("diameter = 4.0", "diameter = -4.0"))
    (tmp_path / "bad_robot.toml").write_text(default_robot().to_toml() + "\n[operation]\nstroke = 0.0\n")
    good = tmp_path / "silo.toml"
    good.write_text(default_silo().to_toml())
    out = tmp_path / "plan"
    filled = [a.format(tmp=tmp_path, silo=good) for a in args]
    result = run(*filled, "--out", str(out))
    assert result.exit_code == 2
    assert result.stderr.strip().count("\n") == 0
    assert result.stderr.startswith(message.format(tmp=tmp_path))
    assert not out.exists()


def test_an_initial_swing_outside_the_silo_is_refused_before_any_work(run, tmp_path, error_line) -> None:
    result = run("plan", "--theta0", "40", "--out", tmp_path / "p")
    assert result.exit_code == 2
    line = error_line(result)
    assert line.startswith("error: theta0 = 40 deg: initial state = hook at x = ")
    assert "must lie between the walls at x = -2 and 2 m" in line
    assert not (tmp_path / "p").exists()
