"""siro in a child process, interrupted as a terminal would: shared by the reliability tests."""

from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import psutil
import pytest

import siro

#: How long after SIGINT a command must be over, s (issue 10's acceptance).
PROMPT = 2.0
#: This tree's siro, put first on the child's path.
SOURCE = str(pathlib.Path(siro.__file__).parents[1])
#: ``python -c CLI ARGS...`` runs ``siro ARGS...``.
CLI = "from siro.cli.app import app\napp()\n"


def python_child(code: str, *args: object, cwd: pathlib.Path | None = None) -> subprocess.Popen[str]:
    """``python -c CODE ARGS...`` with this tree's siro, its output piped."""
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code), *map(str, args)], cwd=cwd, text=True,
                            env={**os.environ, "PYTHONPATH": SOURCE},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def siro_child(*args: object, cwd: pathlib.Path | None = None) -> subprocess.Popen[str]:
    """``siro ARGS...`` in a child process."""
    return python_child(CLI, *args, cwd=cwd)


def interrupt(child: subprocess.Popen[str], after: float) -> tuple[int, float, str, str]:
    """SIGINT ``after`` s from now; ``(exit code, seconds from SIGINT to exit, stdout, stderr)``."""
    time.sleep(after)
    assert child.poll() is None, "the command ended before it was interrupted"
    child.send_signal(signal.SIGINT)
    sent = time.monotonic()
    try:
        out, err = child.communicate(timeout=PROMPT + 3.0)
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
        pytest.fail(f"still running {PROMPT + 3.0} s after Ctrl-C")
    return child.returncode, time.monotonic() - sent, out, err


def gone(process: psutil.Process) -> bool:
    """Whether a process has exited (a zombie waiting for its parent counts)."""
    try:
        return process.status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True
