"""The worker threads behind every compiled call (:func:`siro.simulation.hybrid.watched`).

A call runs on a worker that outlives it: these tests hold what a thread per call gave
for free. Calls at once each get a worker, a forked child starts its own, a Ctrl-C that
lands as the call returns still ends in KeyboardInterrupt, and nothing of a call stays
alive on its worker. The Ctrl-C and budget tests of whole runs are in
``tests/reliability/test_engine.py``.
"""

from __future__ import annotations

import multiprocessing
import subprocess
import threading
import time
import weakref

import numpy as np
import pytest
from child_processes import python_child

from siro import _interrupt
from siro.simulation import hybrid
from siro.simulation.engine.records import INTERRUPTED, OK, REQUEST


def _echo(value: object, control: np.ndarray) -> object:
    return value


def test_a_call_returns_its_value_and_raises_its_error():
    assert hybrid.watched(_echo, (42,), None) == 42

    def fails(control: np.ndarray) -> None:
        raise ZeroDivisionError("in the worker")

    with pytest.raises(ZeroDivisionError, match="in the worker"):
        hybrid.watched(fails, (), None)


def test_calls_one_after_another_reuse_one_worker():
    hybrid.watched(_echo, (0,), None)
    threads = threading.active_count()
    for i in range(50):
        assert hybrid.watched(_echo, (i,), None) == i
    assert threading.active_count() == threads


def test_calls_at_once_each_run_on_a_worker_of_their_own():
    """Two calls that can only finish together (a barrier of two): one worker for both would wait forever."""
    barrier = threading.Barrier(2, timeout=10.0)

    def meets(control: np.ndarray) -> str:
        barrier.wait()
        return threading.current_thread().name

    names: list[str] = []
    other = threading.Thread(target=lambda: names.append(hybrid.watched(meets, (), None)))
    other.start()
    names.append(hybrid.watched(meets, (), None))
    other.join()
    assert names == ["siro-engine", "siro-engine"]


def test_nothing_of_a_call_stays_alive_on_its_worker():
    """The arrays handed in and the value handed back are freed once the caller drops them."""

    class Payload:
        pass

    def hands_back(given: Payload, control: np.ndarray) -> Payload:
        return Payload()

    given = Payload()
    returned = hybrid.watched(hands_back, (given,), None)
    references = [weakref.ref(given), weakref.ref(returned)]
    del given, returned
    assert [reference() for reference in references] == [None, None]


def _child_call(answers: multiprocessing.Queue) -> None:
    answers.put(hybrid.watched(_echo, ("child",), None))


def test_a_forked_child_calls_on_workers_of_its_own():
    """The parent's idle workers are not threads of a forked child: it must start new ones."""
    hybrid.watched(_echo, (0,), None)  # an idle worker in this process
    context = multiprocessing.get_context("fork")
    answers = context.Queue()
    child = context.Process(target=_child_call, args=(answers,))
    child.start()
    child.join(30.0)
    if child.is_alive():
        child.kill()
        pytest.fail("the forked child's call never returned")
    assert child.exitcode == 0 and answers.get(timeout=1.0) == "child"


def test_a_ctrl_c_as_the_call_returns_raises_at_once():
    """SIGINT raised on the worker: Python handles it once the call is back, the waiter must not hang.

    The signal goes to the worker's thread, so the waiting thread sees the call done
    first and the KeyboardInterrupt right after: it must not wait again for a call that
    is over (a thread per call joined an ended thread there, which returns at once).
    """
    child = python_child("""
        import signal, sys
        from siro.simulation import hybrid
        def returns_under_ctrl_c(control):
            signal.raise_signal(signal.SIGINT)  # on this, the worker's, thread
            return "value"
        try:
            hybrid.watched(returns_under_ctrl_c, (), None)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("returned", flush=True)
    """)
    try:
        out, err = child.communicate(timeout=30.0)
    except subprocess.TimeoutExpired:
        child.kill()
        pytest.fail("the waiting thread hung on a call that had returned")
    assert (child.returncode, out.strip()) == (3, "interrupted"), err


def test_a_swallowed_ctrl_c_stops_a_call_that_runs_and_one_not_yet_started():
    """The command line's flag set (its KeyboardInterrupt lost in a weakref callback): the call stops within a slice.

    A stand-in for the compiled loop runs until the control array asks it to stop.
    """
    stopped: list[int] = []

    def loops_until_asked(control: np.ndarray) -> None:
        while control[REQUEST] == OK:
            time.sleep(0.001)
        stopped.append(int(control[REQUEST]))

    flag = threading.Timer(0.2, _interrupt.requested.set)  # set while the call runs
    flag.start()
    try:
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            hybrid.watched(loops_until_asked, (), None)
        assert stopped == [INTERRUPTED] and time.monotonic() - started < 2.0
        with pytest.raises(KeyboardInterrupt):  # set before the call: it does not start
            hybrid.watched(loops_until_asked, (), None)
        assert stopped == [INTERRUPTED]
    finally:
        flag.join()
        _interrupt.requested.clear()
