"""A real Ctrl-C on the long commands not covered elsewhere: paper, plan, animate.

``tests/reliability/test_engine.py`` interrupts simulate (both engines) and
``test_sweeps.py`` interrupts sweep; here SIGINT reaches ``siro paper`` (with worker
processes), ``siro plan`` and ``siro animate`` at a few instants. Each must exit 130
within 2 s, say one line, leave no process and write nothing.
"""

from __future__ import annotations

import pathlib
import subprocess
import time

import psutil
import pytest
from child_processes import PROMPT, gone, interrupt, siro_child

import siro


def _interrupted(child: subprocess.Popen[str], after: float) -> tuple[int, float, str, list[psutil.Process]]:
    """:func:`interrupt`, with the child's own children as they were when the signal went."""
    time.sleep(after)
    family = psutil.Process(child.pid).children(recursive=True)
    code, took, _, err = interrupt(child, 0.0)
    return code, took, err, family


@pytest.mark.parametrize("after", [1.5, 3.0])
def test_ctrl_c_stops_siro_paper_and_its_workers(tmp_path: pathlib.Path, after: float) -> None:
    """main: Ctrl-C in the first seconds of ``siro paper`` hung in 3 of 7 tries (workers never joined),
    a second Ctrl-C left the workers running; later it segfaulted (exit 139) in the compiled engine."""
    code, took, err, family = _interrupted(siro_child("paper", "--quick", "--workers", "2", "--out", "q", cwd=tmp_path),
                                           after)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip().splitlines()[-1].startswith("error: interrupted"), err
    time.sleep(0.5)
    assert all(gone(p) for p in family)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_ctrl_c_stops_siro_plan(tmp_path: pathlib.Path) -> None:
    """main: ``siro plan`` printed a traceback on Ctrl-C (no handler)."""
    code, took, err, _ = _interrupted(siro_child("plan", "--out", "p", cwd=tmp_path), 2.0)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip() == "error: interrupted"
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_stops_siro_animate(tmp_path: pathlib.Path) -> None:
    """main: ``siro animate`` printed a traceback on Ctrl-C (no handler)."""
    result = tmp_path / "run.nc"
    siro.simulate(siro.default_robot(), theta0=0.04, duration=60.0, sample_rate=100.0).write(result)
    code, took, err, _ = _interrupted(siro_child("animate", result, "--out", "run.gif", cwd=tmp_path), 3.0)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip().splitlines()[-1] == "error: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_ctrl_c_stops_siro_render(tmp_path: pathlib.Path) -> None:
    """main: ``siro render`` printed a traceback on Ctrl-C (no handler)."""
    made = siro_child("simulate", "--engine", "mujoco-planar", "--theta0", "2.5", "--psi0", "0", "--duration", "30",
                      "--sample-rate", "50", "--out", "mj.csv", cwd=tmp_path)
    assert made.wait(timeout=120) == 0, made.stderr.read()
    before = sorted(p.name for p in tmp_path.iterdir())
    code, took, err, _ = _interrupted(siro_child("render", "mj.3d.nc", "--out", "mj.mp4", "--width", "320",
                                                 "--height", "240", cwd=tmp_path), 4.0)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip().splitlines()[-1] == "error: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == before
