"""A real Ctrl-C on the long commands not covered elsewhere: paper, plan, animate.

``tests/reliability/test_engine.py`` interrupts simulate (both engines) and
``test_sweeps.py`` interrupts sweep; here SIGINT reaches ``siro paper`` (with worker
processes), ``siro plan`` and ``siro animate`` at a few instants. Each must exit 130
within 2 s, say one line, leave no process and write nothing.
"""

from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import time

import psutil
import pytest

import siro

_SOURCE = str(pathlib.Path(siro.__file__).parents[1])
PROMPT = 2.0


def _siro(*args: object, cwd: pathlib.Path) -> subprocess.Popen[str]:
    code = "import sys; from siro.cli.app import app; sys.argv[0] = 'siro'; app()"
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], cwd=cwd, text=True,
                            env={**os.environ, "PYTHONPATH": _SOURCE},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _interrupted(child: subprocess.Popen[str], after: float) -> tuple[int, float, str, list[psutil.Process]]:
    time.sleep(after)
    assert child.poll() is None, "the command ended before it was interrupted"
    family = psutil.Process(child.pid).children(recursive=True)
    child.send_signal(signal.SIGINT)
    sent = time.monotonic()
    try:
        _, err = child.communicate(timeout=PROMPT + 5.0)
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
        pytest.fail("still running 7 s after Ctrl-C")
    return child.returncode, time.monotonic() - sent, err, family


def _gone(process: psutil.Process) -> bool:
    try:
        return process.status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True


@pytest.mark.parametrize("after", [1.5, 3.0])
def test_ctrl_c_stops_siro_paper_and_its_workers(tmp_path: pathlib.Path, after: float) -> None:
    """main: Ctrl-C in the first seconds of ``siro paper`` hung in 3 of 7 tries (workers never joined),
    a second Ctrl-C left the workers running; later it segfaulted (exit 139) in the compiled engine."""
    code, took, err, family = _interrupted(_siro("paper", "--quick", "--workers", "2", "--out", "q", cwd=tmp_path),
                                           after)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip().splitlines()[-1].startswith("error: interrupted"), err
    time.sleep(0.5)
    assert all(_gone(p) for p in family)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_ctrl_c_stops_siro_plan(tmp_path: pathlib.Path) -> None:
    """main: ``siro plan`` printed a traceback on Ctrl-C (no handler)."""
    code, took, err, _ = _interrupted(_siro("plan", "--out", "p", cwd=tmp_path), 2.0)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip() == "error: interrupted"
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_stops_siro_animate(tmp_path: pathlib.Path) -> None:
    """main: ``siro animate`` printed a traceback on Ctrl-C (no handler)."""
    result = tmp_path / "run.nc"
    siro.simulate(siro.default_robot(), theta0=0.04, duration=60.0, sample_rate=100.0).write(result)
    code, took, err, _ = _interrupted(_siro("animate", result, "--out", "run.gif", cwd=tmp_path), 3.0)
    assert code == 130 and took < PROMPT, (code, took, err)
    assert err.strip().splitlines()[-1] == "error: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]
