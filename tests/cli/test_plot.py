"""``siro plot``: a PNG of a result."""

from __future__ import annotations


def test_plot_writes_a_png(run, tmp_path):
    out = tmp_path / "run.csv"
    run("simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "2", "--out", str(out))
    result = run("plot", str(out))
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_refuses_another_extension(run, short_run, tmp_path, error_line):
    line = error_line(run("plot", short_run, "--out", tmp_path / "run.jpg"))
    assert "the extension must be .png" in line and list(tmp_path.iterdir()) == []
