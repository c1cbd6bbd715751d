"""``siro simulate``: outputs, summaries, both engines, --silo and one-line errors with exit code 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

import siro
from siro.description import DEFAULT_ROBOT_PATH
from siro.description.silo import DEFAULT_SILO_PATH


def test_simulate_writes_the_table_and_events_and_prints_a_summary(run, tmp_path):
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


def test_simulate_options_reach_the_engine(run, tmp_path):
    out = tmp_path / "run.nc"
    result = run("simulate", str(DEFAULT_ROBOT_PATH), "--theta0", "1", "--psi0", "0.5", "--arms", "fixed",
                 "--alpha0", "100", "--duration", "1", "--sample-rate", "50", "--out", str(out))
    assert result.exit_code == 0, result.output
    from siro.simulation import read_result

    back = read_result(out)
    assert back.arms == "fixed" and back.time.size == 51
    assert back["alpha1"][0] == pytest.approx(np.deg2rad(100.0))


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
def test_bad_robot_gives_one_line_exit_2_and_no_file(run, tmp_path, old, new, words):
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
def test_bad_options_give_one_line_exit_2_and_no_file(run, tmp_path, args, words):
    out = tmp_path / "run.csv"
    result = run("simulate", "--theta0", "1", "--psi0", "0", "--out", str(out), *args)
    assert result.exit_code == 2, result.output
    assert all(word in result.output for word in words)
    assert list(tmp_path.iterdir()) == []


def test_an_option_the_engine_refuses_is_its_own_one_line(run, tmp_path, error_line):
    # the range of alpha0 is checked once, by siro.simulation, not again by the CLI; it quotes the
    # degrees the user typed and the stops of the default robot (0 and 100 deg)
    line = error_line(run("simulate", "--theta0", "1", "--psi0", "0", "--alpha0", "150", "--out", tmp_path / "r.csv"))
    assert line.startswith("error: alpha0 = 150 deg (")
    assert line.endswith("must lie in [fold_angle, stop_angle] = [0, 100] deg")


def test_unreadable_robot_file(run, tmp_path):
    out = tmp_path / "run.csv"
    result = run("simulate", str(tmp_path / "missing.toml"), "--theta0", "1", "--psi0", "0", "--out", str(out))
    assert result.exit_code == 2
    assert "missing.toml" in result.output
    assert not out.exists()


def test_bad_output_extension(run, tmp_path):
    result = run("simulate", "--theta0", "1", "--psi0", "0", "--out", str(tmp_path / "run.xlsx"))
    assert result.exit_code == 2 and "extension" in result.output
    assert list(tmp_path.iterdir()) == []


def test_a_silo_file_as_the_robot_says_to_use_silo(run, tmp_path, error_line):
    result = run("simulate", DEFAULT_SILO_PATH, "--theta0", "1", "--psi0", "0", "--out", tmp_path / "r.csv")
    assert result.exit_code == 2
    assert f"give the robot file (or none, for the built-in robot) and the silo as --silo {DEFAULT_SILO_PATH}" in (
        error_line(result))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("options, why", [
    (["--engine", "mujoco-planar"], "the planar-equivalent MuJoCo model has no wall"),
    (["--no-wall"], "--no-wall runs in free space"),
])
def test_silo_is_refused_where_there_is_no_wall(run, tmp_path, options, why, error_line):
    result = run("simulate", *options, "--silo", DEFAULT_SILO_PATH, "--theta0", "1", "--psi0", "0",
                 "--out", tmp_path / "r.csv")
    assert result.exit_code == 2
    assert f"{why}: give one or the other" in error_line(result)
    assert list(tmp_path.iterdir()) == []


def test_the_planar_run_reports_the_wall(run, tmp_path):
    silo = tmp_path / "narrow.toml"
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 3.8", 1))
    touching = run("simulate", "--silo", silo, "--theta0", "6", "--psi0", "0", "--duration", "3",
                   "--out", tmp_path / "r.nc")
    assert touching.exit_code == 0, touching.output
    lines = touching.output.splitlines()
    first = next(line for line in lines if line.startswith("wall: first contact at "))
    result = siro.read_result(tmp_path / "r.nc")
    hit = next(e for e in result.events if e.kind == "wall_hit")
    assert f"at {hit.time:.4f} s by {hit.point}" in first and result.silo.cylinder.diameter == 3.8
    free = run("simulate", "--no-wall", "--theta0", "6", "--psi0", "0", "--duration", "3",
               "--out", tmp_path / "f.nc")
    assert free.exit_code == 0 and "wall" not in free.output
    assert siro.read_result(tmp_path / "f.nc").silo is None


def test_silo_reaches_the_mujoco_engine(run, tmp_path, error_line):
    silo = tmp_path / "silo.toml"
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = -6.0", 1))
    bad = run("simulate", "--engine", "mujoco", "--silo", silo, "--theta0", "1", "--psi0", "0", "--duration", "0.2",
              "--sample-rate", "50", "--out", tmp_path / "r.csv")
    assert bad.exit_code == 2 and "-6.0" in error_line(bad) and not (tmp_path / "r.csv").exists()
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 6.0", 1))
    good = run("simulate", "--engine", "mujoco", "--silo", silo, "--theta0", "1", "--psi0", "0", "--duration", "0.2",
               "--sample-rate", "50", "--out", tmp_path / "r.csv")
    assert good.exit_code == 0, good.output
    assert "wall: no contact" in good.output.splitlines()
    from siro.engines.mujoco.files import read_state3d, rebuild_description

    _, _, modelled = rebuild_description(read_state3d(tmp_path / "r.3d.nc"))
    assert modelled.cylinder.diameter == 6.0


def test_mujoco_says_when_and_where_the_robot_touched_the_wall(run, tmp_path):
    # 3.7 m across, 1 cm wider than the opened arms' reach: the opening arms of a swinging robot touch it
    silo = tmp_path / "narrow.toml"
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 3.7", 1))
    done = run("simulate", "--engine", "mujoco", "--silo", silo, "--theta0", "2.5", "--psi0", "0", "--duration", "1.7",
               "--sample-rate", "100", "--out", tmp_path / "r.csv")
    assert done.exit_code == 0, done.output
    from siro.engines.mujoco import read_state3d

    episodes = read_state3d(tmp_path / "r.3d.nc").wall.episodes
    lines = done.output.splitlines()
    assert len([line for line in lines if line.startswith("wall contact t = ")]) == len(episodes) > 0
    assert any(line.startswith("min wall clearance: -") for line in lines)  # pressed into the wall
    (wall,) = [line for line in lines if line.startswith("wall: ")]
    first = min(episodes, key=lambda episode: episode.start)
    assert wall.startswith(f"wall: first contact at {first.start:.4f} s by {first.geom}")
    assert f", {len(episodes)} contacts, " in wall
    assert wall.endswith(f"peak force {max(episode.peak_force for episode in episodes):.0f} N")


def test_simulate_with_the_mujoco_planar_equivalent_engine(run, tmp_path):
    out = tmp_path / "mj.csv"
    result = run("simulate", "--engine", "mujoco-planar", "--theta0", "2.5", "--psi0", "0", "--duration", "2",
                 "--sample-rate", "100", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_text().splitlines()[0] == "t,theta,psi,alpha1,alpha2,theta_dot,psi_dot,alpha1_dot,alpha2_dot,energy"
    assert (tmp_path / "mj.3d.nc").exists() and (tmp_path / "mj.events.json").exists()
    from siro.simulation import read_result

    back = read_result(out)
    assert back.model == "mujoco" and back.time.size == 201
    assert "wall" not in result.output  # the planar-equivalent model has no wall
    planar = run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "2", "--sample-rate", "100",
                 "--out", str(tmp_path / "planar.csv"))
    assert planar.exit_code == 0
    reference = read_result(tmp_path / "planar.csv")
    # the planar-equivalent MuJoCo model reproduces the planar engine (docs/3d.md reports the tolerance)
    assert np.abs(back["psi"] - reference["psi"]).max() < np.deg2rad(0.05)


def test_mujoco_engine_rejects_options_it_does_not_model(run, tmp_path):
    result = run("simulate", "--engine", "mujoco", "--arms", "symmetric", "--theta0", "1", "--psi0", "0",
                 "--out", str(tmp_path / "x.csv"))
    assert result.exit_code == 2 and "engine = 'mujoco'" in result.output
    assert list(tmp_path.iterdir()) == []


def test_mujoco_engine_refuses_a_bad_extension_and_writes_nothing(run, tmp_path):
    result = run("simulate", "--engine", "mujoco", "--theta0", "2.5", "--psi0", "0", "--duration", "0.1",
                 "--out", tmp_path / "run.txt")
    assert result.exit_code == 2
    assert list(tmp_path.iterdir()) == []


def test_the_wall_time_budget_stops_a_long_run_in_one_line(run, error_line, tmp_path):
    out = tmp_path / "long.csv"
    done = run("simulate", "--theta0", "1", "--psi0", "0", "--duration", "1e5", "--sample-rate", "1",
               "--wall-time", "0.5", "--out", out)
    assert done.exit_code == 1
    assert "wall-time budget spent" in error_line(done) and "--wall-time 0" in error_line(done)
    assert not out.exists()
