"""``siro animate``: a GIF of a result in its silo; --silo and a float --fps."""

from __future__ import annotations

import pytest


def test_animate_writes_a_gif(run, tmp_path):
    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "0.5", "--out", str(out))
    result = run("animate", str(out), "--out", str(tmp_path / "run.gif"), "--fps", "10")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    bad = run("animate", str(out), "--out", str(tmp_path / "run.avi"))
    assert bad.exit_code == 2 and not (tmp_path / "run.avi").exists()


def test_a_free_space_result_is_drawn_in_the_silo_file_and_a_bad_file_is_refused(run, tmp_path, monkeypatch):
    from siro.description.silo import DEFAULT_SILO_PATH
    from siro.presentation import animation

    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "1", "--psi0", "0", "--duration", "0.2", "--no-wall", "--out", str(out))
    silo = tmp_path / "silo.toml"
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 6.0", 1))
    seen = {}
    monkeypatch.setattr(animation, "animate", lambda result, path, **options: seen.update(options))
    assert run("animate", str(out), "--silo", str(silo), "--out", str(tmp_path / "a.gif")).exit_code == 0
    assert seen["silo"].cylinder.diameter == 6.0
    silo.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = -6.0", 1))
    bad = run("animate", str(out), "--silo", str(silo), "--out", str(tmp_path / "b.gif"))
    assert bad.exit_code == 2 and "-6.0" in bad.output and not (tmp_path / "b.gif").exists()


def test_a_result_in_a_silo_refuses_another_silo_in_one_line(run, tmp_path, error_line):
    from siro.description.silo import DEFAULT_SILO_PATH

    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "1", "--psi0", "0", "--duration", "0.2", "--out", str(out))
    wider = tmp_path / "wider.toml"
    wider.write_text(DEFAULT_SILO_PATH.read_text().replace("diameter = 4.0", "diameter = 6.0", 1))
    refused = run("animate", str(out), "--silo", str(wider), "--out", str(tmp_path / "a.gif"))
    assert refused.exit_code == 2 and not (tmp_path / "a.gif").exists()
    assert "cylinder.diameter = 6.0, not 4.0" in error_line(refused)
    # the silo it ran in (the built-in one, from a file of its own) is fine
    same = tmp_path / "same.toml"
    same.write_text(DEFAULT_SILO_PATH.read_text())
    accepted = run("animate", str(out), "--silo", str(same), "--out", str(tmp_path / "a.gif"), "--fps", "10")
    assert accepted.exit_code == 0, accepted.output
    assert (tmp_path / "a.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_fps_is_a_float_that_reaches_the_animation(run, short_run, tmp_path, monkeypatch):
    from siro.presentation import animation

    seen = {}
    monkeypatch.setattr(animation, "animate", lambda result, out, **options: seen.update(options))
    result = run("animate", short_run, "--out", tmp_path / "run.gif", "--fps", "12.5", "--speed", "0.5")
    assert result.exit_code == 0, result.output
    assert seen["fps"] == 12.5 and seen["speed"] == 0.5 and seen["silo"] is None


def test_a_float_fps_draws_a_gif(run, short_run, tmp_path):
    result = run("animate", short_run, "--out", tmp_path / "run.gif", "--fps", "7.5")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


@pytest.mark.parametrize("option, value", [("--fps", "0"), ("--speed", "-1"), ("--fps", "nan")])
def test_bad_rates_are_one_line(run, short_run, tmp_path, option, value, error_line):
    result = run("animate", short_run, "--out", tmp_path / "run.gif", option, value)
    assert result.exit_code == 2 and "must be positive" in error_line(result)
    assert list(tmp_path.iterdir()) == []
