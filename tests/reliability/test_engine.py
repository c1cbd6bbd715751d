"""Issue 10, the engines: Ctrl-C stops a run promptly, a budget ends a run too stiff to integrate.

Each test replays a case that broke on main before this suite; its docstring says how.
The Ctrl-C tests run siro in a child process and send it SIGINT, as a terminal does.
"""

from __future__ import annotations

import math
import pathlib
import pickle
import subprocess
import time

import numpy as np
import pytest
from child_processes import PROMPT, interrupt, python_child, siro_child

from siro.description import default_robot
from siro.simulation import SimulationError, simulate
from siro.simulation.batch import batch_case, run_batch
from siro.simulation.simulate import MAX_SAMPLES, PenetrationWarning


def _wait_for(child: subprocess.Popen[str], word: str) -> None:
    """Read the child's stdout up to a line ``word`` (printed just before its long call)."""
    line = child.stdout.readline()
    assert line.strip() == word, (line, child.stderr.read() if child.poll() is not None else "")


# -- Ctrl-C ------------------------------------------------------------------------

_LONG_SIMULATE = """
    import sys
    import siro
    from siro.simulation import simulate
    robot = siro.default_robot()
    simulate(robot, theta0=0.05, duration=0.01)  # numba's cache loaded before the clock
    print("running", flush=True)
    try:
        # free space: in the silo 30000 s of bouncing on the wall fill the event log first
        simulate(robot, theta0=0.05, psi0=0.03, duration=3e4, sample_rate=10.0, wall_time=None, wall=False)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(3)
    print("finished", flush=True)
"""


def test_ctrl_c_stops_simulate_within_two_seconds() -> None:
    """Ctrl-C inside ``simulate()`` raises KeyboardInterrupt at the next step.

    On main the compiled loop ran to its end (minutes here) before Python saw the
    signal, and then the process could segfault.
    """
    child = python_child(_LONG_SIMULATE)
    _wait_for(child, "running")
    code, seconds, out, err = interrupt(child, 1.0)
    assert (code, out.strip()) == (3, "interrupted"), err
    assert seconds < PROMPT


def test_ctrl_c_stops_siro_simulate_with_exit_130_and_no_file(tmp_path: pathlib.Path) -> None:
    """``siro simulate`` on a long run, SIGINT after 1.5 s: exit 130, one line, no output file.

    On main it ignored Ctrl-C until the integration ended, then died with a
    segfault (exit -11).
    """
    out = tmp_path / "long.csv"
    child = siro_child("simulate", "--theta0", "3", "--psi0", "2",
                   "--duration", "30000", "--sample-rate", "10", "--out", str(out))
    code, seconds, _, err = interrupt(child, 1.5)
    assert code == 130, err
    assert seconds < PROMPT
    assert err.strip().splitlines() == ["error: interrupted"]
    assert list(tmp_path.iterdir()) == []


def test_a_ctrl_c_swallowed_before_the_run_still_stops_siro_simulate(tmp_path: pathlib.Path) -> None:
    """A KeyboardInterrupt lost on the way (in a weakref callback while numba loads) still ends the command.

    The Ctrl-C lands just before the run and is swallowed, as Python swallows one raised
    in a weakref callback (importlib's module locks): the run of 30000 s must stop at
    once, exit 130, one line. Before ``siro._interrupt`` it ran to its end (seen as a
    hang of ``siro simulate`` under load, 1 in 6 tries).
    """
    out = tmp_path / "long.csv"
    child = python_child("""
        import os, signal, time
        import siro.cli.simulate
        loader = siro.cli.simulate.load_silo
        def swallowing_load_silo(path):  # the last step before the run
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(5.0)  # the handler's KeyboardInterrupt lands here, and is lost below
            except KeyboardInterrupt:
                pass
            return loader(path)
        siro.cli.simulate.load_silo = swallowing_load_silo
        from siro.cli.app import app
        app()
    """, "simulate", "--theta0", "3", "--psi0", "2", "--duration", "30000", "--sample-rate", "10", "--out", out)
    try:
        _, err = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
        pytest.fail("the run went on after a swallowed Ctrl-C")
    assert child.returncode == 130, err
    assert err.strip().splitlines() == ["error: interrupted"]
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_stops_run_batch() -> None:
    """Ctrl-C inside ``run_batch()`` raises KeyboardInterrupt within a step of the case running.

    On main the compiled batch ran every case to its end first.
    """
    child = python_child("""
        import sys
        import siro
        from siro.simulation.batch import batch_case, run_batch
        robot = siro.default_robot()
        run_batch([batch_case(robot, theta0=0.05, duration=0.01)])
        cases = [batch_case(robot, theta0=0.05, psi0=0.03, duration=3e4, sample_rate=10.0, wall=False)
                 for _ in range(3)]
        print("running", flush=True)
        try:
            run_batch(cases, wall_time=None)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
    """)
    _wait_for(child, "running")
    code, seconds, out, err = interrupt(child, 1.0)
    assert (code, out.strip()) == (3, "interrupted"), err
    assert seconds < PROMPT


def test_ctrl_c_stops_a_mujoco_run_with_exit_130_and_no_file(tmp_path: pathlib.Path) -> None:
    """``siro simulate --engine mujoco-planar --duration 600``, SIGINT after 1.5 s: exit 130, nothing written.

    MuJoCo steps in chunks from Python, so the signal is seen between two chunks.
    """
    pytest.importorskip("mujoco")
    out = tmp_path / "long.csv"
    child = siro_child("simulate", "--engine", "mujoco-planar", "--theta0", "3",
                   "--psi0", "2", "--duration", "600", "--out", str(out))
    code, seconds, _, err = interrupt(child, 1.5)
    assert code == 130, err
    assert seconds < PROMPT
    assert err.strip().splitlines() == ["error: interrupted"]
    assert list(tmp_path.iterdir()) == []


# -- budgets -----------------------------------------------------------------------

#: Robots the rules accept that no explicit integrator can step through in minutes,
#: with the key the message must name.
STIFF_ROBOTS = {
    "cable 1e-12 m": ({"cable.length": 1e-12}, "cable.length = 1e-12 m"),
    "arms 1e6 m": ({"arms.length": 1e6}, "arms.length = 1e+06 m"),
    "contact damping 1e30": ({"contact.model": "compliant", "contact.damping": 1e30}, "contact.damping = 1e+30"),
    "hook damping 1e12": ({"damping.hook": 1e12}, "damping.hook = 1e+12 N m s/rad"),
    "platform 1e16 kg": ({"platform.mass": 1e16}, "platform.mass = 1e+16 kg"),
}


@pytest.mark.parametrize("changes, named", STIFF_ROBOTS.values(), ids=STIFF_ROBOTS.keys())
def test_a_robot_too_stiff_stops_on_its_budget_naming_the_key(changes: dict, named: str) -> None:
    """Each stops within its 2 s budget (or sooner) with one line that names the key at fault.

    On main each ran 4 to 6 minutes (10 million steps) and then said only "step limit
    reached" or "step size fell below 1e-14 s"; ``wall_time`` did not exist.
    """
    robot = default_robot().replace(**changes)
    started = time.monotonic()
    with pytest.raises(SimulationError) as caught:
        simulate(robot, theta0=math.radians(5.0), psi0=math.radians(3.0), duration=10.0, wall_time=2.0, wall=False)
    assert time.monotonic() - started < 10.0
    message = str(caught.value)
    assert "\n" not in message
    assert "the model is too stiff to integrate: " + named in message, message
    assert "gives a time scale of" in message


def test_the_budget_message_says_how_long_it_ran() -> None:
    """A spent budget is quoted: ``integration stopped at t = ... s after 1 s: ...``.

    On main there was no budget: the hook damping of 1e12 ran for 10 million steps.
    """
    robot = default_robot().replace(**{"damping.hook": 1e12})
    with pytest.raises(SimulationError, match=r"^integration stopped at t = \S+ s after 1 s: the model is too stiff"):
        simulate(robot, theta0=0.05, duration=10.0, wall_time=1.0)


def test_run_batch_fails_the_case_past_its_budget_and_goes_on() -> None:
    """A stiff case fails with the budget's message; the next case runs as it would alone.

    On main a stiff case held the whole batch for minutes.
    """
    stiff = batch_case(default_robot().replace(**{"damping.hook": 1e12}), theta0=0.05, duration=10.0)
    good = batch_case(default_robot(), theta0=0.05, psi0=0.03, duration=2.0)
    both = run_batch([stiff, good], wall_time=1.0)
    alone = run_batch([good])
    assert "after 1 s: the model is too stiff to integrate: damping.hook" in both.errors[0]
    assert both.errors[1] == ""
    assert np.all(np.isnan(both.metrics[0]))
    np.testing.assert_array_equal(both.metrics[1], alone.metrics[0])


def test_wall_time_is_checked() -> None:
    """``wall_time`` is a positive number of seconds or None (it did not exist on main)."""
    for bad in (0.0, -1.0, True, "60"):
        with pytest.raises(ValueError, match="^wall_time = .*: must be a positive number of seconds or None$"):
            simulate(default_robot(), duration=0.1, wall_time=bad)


# -- sizes up front ----------------------------------------------------------------

@pytest.mark.parametrize("duration, sample_rate", [(1e9, 1000.0), (10.0, 1e9)])
def test_an_absurd_number_of_samples_is_refused_before_allocating(duration: float, sample_rate: float) -> None:
    """``duration 1e9`` or ``sample_rate 1e9`` is one line naming both and the product.

    On main it allocated the sample array (1e12 rows: a MemoryError traceback, or a
    machine swapping).
    """
    started = time.monotonic()
    with pytest.raises(ValueError) as caught:
        simulate(default_robot(), duration=duration, sample_rate=sample_rate)
    assert time.monotonic() - started < 1.0
    assert str(caught.value) == (
        f"duration * sample_rate = {duration:g} s * {sample_rate:g} Hz = {duration * sample_rate:.3g} samples: "
        f"must be at most {MAX_SAMPLES:,} (shorten the run or lower the sample rate)")


def test_the_size_check_is_the_batch_engines_too() -> None:
    """A batch case is checked as a run is (on main: the same allocation)."""
    with pytest.raises(ValueError, match=r"^duration \* sample_rate = "):
        batch_case(default_robot(), duration=1e9)


def test_the_size_check_is_mujocos_too() -> None:
    """``simulate_mujoco(duration=1e9)`` is refused before the model is built (on main: a MemoryError)."""
    pytest.importorskip("mujoco")
    from siro.engines.mujoco import simulate_mujoco

    with pytest.raises(ValueError, match=r"^duration \* sample_rate = 1e\+09 s \* 1000 Hz"):
        simulate_mujoco(default_robot(), None, duration=1e9)


def test_an_absurd_event_capacity_is_refused() -> None:
    """``solver.event_capacity = 10**12`` would allocate 144 TB of event records (on main: a MemoryError)."""
    from siro.simulation import SolverSettings

    with pytest.raises(ValueError, match=r"^solver.event_capacity = 1000000000000: must be at most 10,000,000$"):
        simulate(default_robot(), duration=0.1, solver=SolverSettings(event_capacity=10**12))


# -- errors that cross processes ---------------------------------------------------

def test_a_simulation_error_survives_pickle() -> None:
    """A worker's SimulationError reaches its parent with its message and result.

    On main unpickling it raised TypeError (``__init__`` missing ``result``), so
    ``siro paper`` on a robot whose run fails reported "a worker process died".
    """
    robot = default_robot().replace(**{"damping.hook": 1e12})
    with pytest.raises(SimulationError) as caught:
        simulate(robot, theta0=0.05, duration=1.0, wall_time=0.5)
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is SimulationError
    assert str(back) == str(caught.value)
    np.testing.assert_array_equal(back.result.states, caught.value.result.states)


# -- a contact too soft to hold the arms -------------------------------------------

def test_a_compliant_stop_too_soft_to_hold_the_arms_warns() -> None:
    """Arms passing 10 deg or more through a stop warn once, naming the stiffness.

    On main a stiffness of 1e-6 (and a damping as weak) let the arms go 166 deg
    through the body in 2 s, and further later, without a word.
    """
    soft = {"contact.model": "compliant", "contact.stiffness": 1e-6, "contact.damping": 1e-6}
    robot = default_robot().replace(**soft)
    with pytest.warns(PenetrationWarning, match=r"^contact.stiffness = 1e-06: an arm went \S+ deg past a stop"):
        simulate(robot, duration=2.0, sample_rate=100.0)


def test_the_default_compliant_stop_does_not_warn() -> None:
    """The built-in compliant contact holds the arms well inside the limit."""
    import warnings

    robot = default_robot().replace(**{"contact.model": "compliant"})
    with warnings.catch_warnings():
        warnings.simplefilter("error", PenetrationWarning)
        simulate(robot, duration=1.5, sample_rate=100.0)
