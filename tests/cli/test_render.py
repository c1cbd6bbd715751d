"""``siro render``: an offscreen still of a MuJoCo run; a float --fps; one-line errors."""

from __future__ import annotations


def test_render_a_still(run, tmp_path, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    out = tmp_path / "mj.csv"
    assert run("simulate", "--engine", "mujoco", "--theta0", "2.5", "--psi0", "0", "--duration", "0.5",
               "--sample-rate", "50", "--out", str(out)).exit_code == 0
    result = run("render", str(tmp_path / "mj.3d.nc"), "--out", str(tmp_path / "still.png"))
    assert result.exit_code == 0, result.output
    assert (tmp_path / "still.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_small_still_at_an_instant(run, mujoco_state, tmp_path):
    still = tmp_path / "still.png"
    done = run("render", mujoco_state, "--out", still, "--time", "0.25", "--width", "64", "--height", "48")
    assert done.exit_code == 0, done.output
    assert "(1 frame)" in done.output and still.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fps_is_a_float_that_reaches_the_renderer(run, mujoco_state, tmp_path, monkeypatch):
    from siro.engines.mujoco import render

    seen = {}

    def draw(result3d, out, **options):
        seen.update(options)
        return 3

    monkeypatch.setattr(render, "render", draw)
    result = run("render", mujoco_state, "--out", tmp_path / "run.mp4", "--fps", "12.5")
    assert result.exit_code == 0, result.output
    assert seen["fps"] == 12.5 and "(3 frames)" in result.output


def test_the_renderers_own_checks_are_one_line_and_write_nothing(run, mujoco_state, tmp_path, error_line):
    bad = run("render", mujoco_state, "--out", tmp_path / "x.gif")
    assert bad.exit_code == 2 and "x.gif" in error_line(bad) and not (tmp_path / "x.gif").exists()
    slow = run("render", mujoco_state, "--out", tmp_path / "x.mp4", "--fps", "0.0")
    assert slow.exit_code == 2 and "fps = 0.0: must lie in (0, 240] for MP4 output" in error_line(slow)
    assert list(tmp_path.iterdir()) == []
