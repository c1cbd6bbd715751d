"""``siro plan``: verdicts printed, the report written, one-line errors with exit code 2."""

from __future__ import annotations

import pytest
import typer
from typer.testing import CliRunner

from siro.cli.plan import register
from siro.description import default_robot
from siro.description.silo import default_silo


@pytest.fixture(scope="module")
def app():
    app = typer.Typer()
    register(app)

    @app.callback()
    def main() -> None:
        """A local app with only the plan command, as siro.cli registers it."""

    return app


def run(app, *args: str):
    return CliRunner().invoke(app, list(args))


def test_plan_prints_a_verdict_per_check_and_writes_the_report(app, tmp_path) -> None:
    result = run(app, "plan", "--out", str(tmp_path / "plan"))
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert sum(line.startswith(("pass  ", "FAIL  ")) for line in lines) == 10
    assert "FAIL  covered share of the wall (target 90%): margin -13.4%" in result.output
    assert "push force per ball screw 2260 N of 3000 N" in result.output
    assert (tmp_path / "plan" / "report.html").is_file() and (tmp_path / "plan" / "plan.json").is_file()


def test_plan_reads_both_descriptions_and_the_options(app, tmp_path) -> None:
    silo = tmp_path / "silo.toml"
    silo.write_text(default_silo().to_toml().replace('shape = "circular"\ndiameter = 0.8',
                                                     'shape = "rectangular"\nwidth = 0.8\nlength = 0.8'))
    robot = tmp_path / "robot.toml"
    robot.write_text(default_robot().replace(**{"operation.payload": 0.0}).to_toml())
    result = run(app, "plan", str(silo), str(robot), "--out", str(tmp_path / "plan"), "--coverage-target", "0.7",
                 "--safety-factor", "1.5", "--theta0", "0.25")
    assert result.exit_code == 0, result.output
    assert "pass  folded robot passes the rectangular hole" in result.output
    assert "one platform holds the robot (friction 0.5, safety factor 1.5)" in result.output
    assert "pass  covered share of the wall (target 70%)" in result.output
    assert "initial swing 0.25 deg" in result.output


@pytest.mark.parametrize(("args", "message"), [
    (("plan", "{tmp}/missing.toml"), "error: {tmp}/missing.toml: cannot read silo description"),
    (("plan", "{tmp}/bad_silo.toml"), "error: {tmp}/bad_silo.toml: cylinder.diameter = -4.0: must be a positive"),
    (("plan", "{silo}", "{tmp}/bad_robot.toml"), "error: {tmp}/bad_robot.toml: operation.stroke = 0.0: must be"),
    (("plan", "--safety-factor", "0.9"), "error: safety_factor = 0.9: must be a finite number >= 1"),
    (("plan", "--coverage-target", "0"), "error: coverage_target = 0.0: must lie in (0, 1]"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(app, tmp_path, args, message) -> None:
    (tmp_path / "bad_silo.toml").write_text(default_silo().to_toml().replace("diameter = 4.0", "diameter = -4.0"))
    (tmp_path / "bad_robot.toml").write_text(default_robot().to_toml() + "\n[operation]\nstroke = 0.0\n")
    good = tmp_path / "silo.toml"
    good.write_text(default_silo().to_toml())
    out = tmp_path / "plan"
    filled = [a.format(tmp=tmp_path, silo=good) for a in args]
    result = CliRunner().invoke(app, [*filled, "--out", str(out)])
    assert result.exit_code == 2
    assert result.stderr.strip().count("\n") == 0
    assert result.stderr.startswith(message.format(tmp=tmp_path))
    assert not out.exists()
