"""The command line as a user runs it: outputs, summaries and one-line errors with exit code 2."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from siro.cli.app import app
from siro.description import DEFAULT_ROBOT_PATH

runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def test_simulate_writes_the_table_and_events_and_prints_a_summary(tmp_path):
    out = tmp_path / "run.csv"
    result = run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "2", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert "arm1 opening time" in result.output and "max |psi| after opening" in result.output
    assert "psi_dot" in result.output
    header = out.read_text().splitlines()[0]
    assert header == "t,theta,psi,alpha1,alpha2,theta_dot,psi_dot,alpha1_dot,alpha2_dot,energy"
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert table.shape == (2001, 10)
    assert table[0, 1] == pytest.approx(np.deg2rad(2.5), rel=1e-11)
    events = json.loads((tmp_path / "run.events.json").read_text())["events"]
    assert any(e["kind"] == "stop_hit" and e["stop"] == "shoulder" for e in events)


def test_simulate_options_reach_the_engine(tmp_path):
    out = tmp_path / "run.nc"
    result = run("simulate", str(DEFAULT_ROBOT_PATH), "--theta0", "1", "--psi0", "0.5", "--arms", "fixed",
                 "--alpha0", "100", "--duration", "1", "--sample-rate", "50", "--out", str(out))
    assert result.exit_code == 0, result.output
    from siro.simulation import read_result

    back = read_result(out)
    assert back.arms == "fixed" and back.time.size == 51
    assert back["alpha1"][0] == pytest.approx(np.deg2rad(100.0))


def test_plot_writes_a_png(tmp_path):
    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "2", "--out", str(out))
    result = run("plot", str(out))
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_params_prints_the_mass_properties():
    result = run("params")
    assert result.exit_code == 0, result.output
    assert "hinge_depth = 0.6" in result.output
    assert "total with hook = 103 kg" in result.output
    assert "hanging pendulum" in result.output


def _bad_robot(tmp_path, old: str, new: str):
    path = tmp_path / "robot.toml"
    text = DEFAULT_ROBOT_PATH.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("mass = 10.0", "mass = -10.0", ["arms.mass", "-10.0", "positive"]),
        ("restitution = 0.0", "restitution = 1.5", ["contact.restitution", "1.5"]),
        ("stop_angle = 100.0", "stop_angle = 1.0", ["release_angle"]),
        ("length = 5.0", "lenght = 5.0", ["lenght"]),
        ("pivot = 0.0", "pivot = nan", ["damping.pivot", "nan"]),
        ('model = "rigid"', 'model = "rubber"', ["contact.model", "rubber"]),
    ],
)
def test_bad_robot_gives_one_line_exit_2_and_no_file(tmp_path, old, new, words):
    robot = _bad_robot(tmp_path, old, new)
    out = tmp_path / "run.csv"
    result = run("simulate", str(robot), "--theta0", "1", "--psi0", "0", "--out", str(out))
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ")
    for word in words:
        assert word in lines[0]
    assert not out.exists() and not (tmp_path / "run.events.json").exists()


@pytest.mark.parametrize(
    "args, words",
    [
        (["--duration", "-1"], ["duration = -1.0"]),
        (["--alpha0", "150"], ["alpha0"]),
        (["--model", "paper"], ["arms", "symmetric"]),
        (["--rtol", "0"], ["rtol"]),
    ],
)
def test_bad_options_give_one_line_exit_2_and_no_file(tmp_path, args, words):
    out = tmp_path / "run.csv"
    result = run("simulate", "--theta0", "1", "--psi0", "0", "--out", str(out), *args)
    assert result.exit_code == 2, result.output
    assert all(word in result.output for word in words)
    assert list(tmp_path.iterdir()) == []


def test_unreadable_robot_file(tmp_path):
    out = tmp_path / "run.csv"
    result = run("simulate", str(tmp_path / "missing.toml"), "--theta0", "1", "--psi0", "0", "--out", str(out))
    assert result.exit_code == 2
    assert "missing.toml" in result.output
    assert not out.exists()


def test_bad_output_extension(tmp_path):
    result = run("simulate", "--theta0", "1", "--psi0", "0", "--out", str(tmp_path / "run.xlsx"))
    assert result.exit_code == 2 and "extension" in result.output
    assert list(tmp_path.iterdir()) == []


def test_paper_quick_writes_a_self_contained_report(tmp_path):
    import re

    out = tmp_path / "report"
    result = run("paper", "--out", str(out), "--quick", "--workers", "1")
    assert result.exit_code == 0, result.output
    page = (out / "report.html").read_text()
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert page.count("data:image/png;base64,") == 10 and "data:image/gif;base64," in page
    markdown = (out / "report.md").read_text()
    for title in ("Figures 4-7", "claims", "Errata", "Sensitivity", "Modes", "Damping", "avoid"):
        assert title in markdown
    assert len(list((out / "figures").glob("*.png"))) == 10
    assert len(list((out / "data").glob("*.nc"))) == 10
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


def test_paper_bad_option_writes_nothing(tmp_path):
    result = run("paper", "--out", str(tmp_path / "report"), "--tilt-limit", "0")
    assert result.exit_code == 2 and "tilt_limit = 0.0" in result.output
    assert list(tmp_path.iterdir()) == []


def test_animate_writes_a_gif(tmp_path):
    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "0.5", "--out", str(out))
    result = run("animate", str(out), "--out", str(tmp_path / "run.gif"), "--fps", "10")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    bad = run("animate", str(out), "--out", str(tmp_path / "run.avi"))
    assert bad.exit_code == 2 and not (tmp_path / "run.avi").exists()


def test_simulate_with_the_mujoco_planar_equivalent_engine(tmp_path):
    out = tmp_path / "mj.csv"
    result = run("simulate", "--engine", "mujoco-planar", "--theta0", "2.5", "--psi0", "0", "--duration", "2",
                 "--sample-rate", "100", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_text().splitlines()[0] == "t,theta,psi,alpha1,alpha2,theta_dot,psi_dot,alpha1_dot,alpha2_dot,energy"
    assert (tmp_path / "mj.3d.nc").exists() and (tmp_path / "mj.events.json").exists()
    from siro.simulation import read_result

    back = read_result(out)
    assert back.model == "mujoco" and back.time.size == 201
    planar = run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "2", "--sample-rate", "100",
                 "--out", str(tmp_path / "planar.csv"))
    assert planar.exit_code == 0
    reference = read_result(tmp_path / "planar.csv")
    # the planar-equivalent MuJoCo model reproduces the planar engine (docs/3d.md reports the tolerance)
    assert np.abs(back["psi"] - reference["psi"]).max() < np.deg2rad(0.05)


def test_mujoco_engine_rejects_options_it_does_not_model(tmp_path):
    result = run("simulate", "--engine", "mujoco", "--arms", "symmetric", "--theta0", "1", "--psi0", "0",
                 "--out", str(tmp_path / "x.csv"))
    assert result.exit_code == 2 and "engine = 'mujoco'" in result.output
    assert list(tmp_path.iterdir()) == []


def test_render_a_still(tmp_path, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    out = tmp_path / "mj.csv"
    assert run("simulate", "--engine", "mujoco", "--theta0", "2.5", "--psi0", "0", "--duration", "0.5",
               "--sample-rate", "50", "--out", str(out)).exit_code == 0
    result = run("render", str(tmp_path / "mj.3d.nc"), "--out", str(tmp_path / "still.png"))
    assert result.exit_code == 0, result.output
    assert (tmp_path / "still.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_animate_draws_the_silo_of_a_silo_file_and_rejects_a_bad_one(tmp_path):
    from siro.description.silo import DEFAULT_SILO_PATH

    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "1", "--psi0", "0", "--duration", "0.2", "--out", str(out))
    silo = tmp_path / "silo.toml"
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 6.0", 1))
    assert run("animate", str(out), "--silo", str(silo), "--out", str(tmp_path / "a.gif")).exit_code == 0
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = -6.0", 1))
    bad = run("animate", str(out), "--silo", str(silo), "--out", str(tmp_path / "b.gif"))
    assert bad.exit_code == 2 and "-6.0" in bad.output and not (tmp_path / "b.gif").exists()
