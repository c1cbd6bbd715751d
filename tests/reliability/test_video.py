"""Videos: rates and sizes a container cannot take, and a missing encoder, refused before any frame."""

from __future__ import annotations

import sys

import pytest
from typer.testing import CliRunner

from siro.cli.app import app


def _run(*args: object):
    return CliRunner().invoke(app, [str(arg) for arg in args])


@pytest.fixture(scope="module")
def result_file(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("run") / "run.nc"
    assert _run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "3", "--sample-rate", "100",
                "--out", out).exit_code == 0
    return out


def test_a_gif_faster_than_its_delays_allow_is_refused(result_file, tmp_path):
    """main: ``animate --fps 1000`` wrote a 3001-frame, 10 MB GIF with no frame duration for a 3 s run."""
    done = _run("animate", result_file, "--out", tmp_path / "fast.gif", "--fps", "1000")
    assert done.exit_code == 2
    assert done.output.strip() == "error: fps = 1000.0: must lie in (0, 100] for GIF output"
    assert list(tmp_path.iterdir()) == []


def test_an_animation_of_too_many_frames_is_refused_before_drawing(result_file, tmp_path, monkeypatch):
    """main: ``animate --fps 100000`` (or a slow --speed) drew frames until memory ran out."""
    from siro.presentation import animation

    monkeypatch.setattr(animation, "_Scene", lambda *a, **k: pytest.fail("a frame was drawn"))
    done = _run("animate", result_file, "--out", tmp_path / "slow.gif", "--fps", "50", "--speed", "0.01")
    assert done.exit_code == 2 and "frames = 15001: at most 3,000 for GIF output" in done.output
    assert list(tmp_path.iterdir()) == []


def test_an_mp4_render_without_the_encoder_is_one_line_before_rendering(tmp_path, monkeypatch):
    """main: ``siro render ... --out x.mp4`` without imageio-ffmpeg rendered every frame, then a traceback."""
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if the video extra were not installed
    from siro.engines.mujoco import render

    monkeypatch.setattr(render, "read_state3d", lambda *_: pytest.fail("the run was read and rendered"))
    state = tmp_path / "mj.3d.nc"
    state.write_bytes(b"not read")
    done = _run("render", state, "--out", tmp_path / "mj.mp4")
    assert done.exit_code == 2
    assert done.output.startswith('error: writing .mp4 needs ffmpeg: pip install -e ".[video]"')
    assert len(done.output.strip().splitlines()) == 1
    assert not (tmp_path / "mj.mp4").exists()
