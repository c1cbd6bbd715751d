"""The compiled hybrid integrator's front door: DOP853 with exact event location and stop contacts.

The engine itself lives in :mod:`siro.simulation.engine`, split by concern:

* ``records``: the named flags and the records the compiled functions pass around
  (:class:`System`, :class:`EngineSettings`, :class:`EventLog`, ...);
* ``dynamics``: the right-hand side and the compliant stop torque;
* ``events``: the event functions and their location on a step's interpolant;
* ``isolation``: the exact isolation of a crossing on a step's interpolant;
* ``rigid``: rigid impacts with restitution, locking and release;
* ``compliant``: the episodes of a compliant contact;
* ``reduction``: the swing metrics folded on the fly (the batch engine);
* ``stepping``: one DOP853 step, its stages and how long event location lets it be;
* ``loop``: the integration loop behind :func:`integrate` and ``integrate_reduced``.

This module is the Python side of a compiled call: it runs the loop on the records of
:func:`siro.simulation.simulate.engine_inputs`, watched. The flags and status messages
are in :mod:`siro.simulation.engine.records`.

The compiled call runs in a worker thread (it releases the GIL) while the calling
thread waits in short slices (:func:`watched`): a Ctrl-C there writes INTERRUPTED into
the loop's control array, the loop stops at its next step and the KeyboardInterrupt
goes on up, before anything is written; a spent wall-time budget writes TIME_BUDGET
the same way. The workers live as long as the process and wait for the next call, so
a call costs two thread wake-ups (5-10 us measured) instead of a thread start and join
(40-50 us: a sixth of a 0.3 ms run, the speed issue 12 aims at); callers at once each
get a worker of their own, and a forked child starts its own.
"""

from __future__ import annotations

import os
import queue
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from siro._interrupt import requested as _ctrl_c
from siro.simulation.engine.controller import Controller, no_controller
from siro.simulation.engine.loop import integrate as _integrate
from siro.simulation.engine.records import (
    CONTROL_SIZE,
    CURRENT,
    INTERRUPTED,
    OK,
    REQUEST,
    TARGET,
    TIME_BUDGET,
    EngineSettings,
    System,
)

__all__ = ["integrate", "watched"]

#: How often the waiting thread looks at the clock, s (a Ctrl-C wakes it at once).
_SLICE = 0.05


class _Worker:
    """A daemon thread that runs the compiled calls handed to it, one at a time."""

    def __init__(self) -> None:
        self._job: tuple[Callable[..., Any], tuple, threading.Lock, dict[str, Any]] | None = None
        self._go = threading.Lock()
        self._go.acquire()  # held while there is nothing to run
        threading.Thread(target=self._serve, name="siro-engine", daemon=True).start()

    def start(self, function: Callable[..., Any], args: tuple, done: threading.Lock,
              outcome: dict[str, Any]) -> None:
        """Run ``function(*args)``: its value or error goes to ``outcome``, then ``done`` is released."""
        self._job = (function, args, done, outcome)
        self._go.release()

    def _serve(self) -> None:
        while True:
            self._go.acquire()
            self._run()

    def _run(self) -> None:
        function, args, done, outcome = self._job
        self._job = None  # nothing of a call (its arrays) stays alive while the worker waits
        try:
            outcome["value"] = function(*args)
        except BaseException as error:  # noqa: BLE001  (handed to the waiting thread, which raises it)
            outcome["error"] = error
        _idle.put(self)  # before the caller wakes, so that its next call finds this worker
        done.release()


#: Workers waiting for a call.
_idle: queue.SimpleQueue[_Worker] = queue.SimpleQueue()


def _forget_workers() -> None:
    # a forked child has none of its parent's threads: the idle workers are not there
    global _idle
    _idle = queue.SimpleQueue()


os.register_at_fork(after_in_child=_forget_workers)


def watched(function: Callable[..., Any], args: tuple, wall_time: float | None) -> Any:
    """``function(*args, control)`` in a worker thread, stopped on Ctrl-C or past ``wall_time``.

    Parameters
    ----------
    function : callable
        A compiled entry point with ``nogil=True`` whose last argument is the loop's
        control array (:mod:`siro.simulation.engine.records`).
    args : tuple
        Its other arguments.
    wall_time : float or None
        Seconds each case may run (the case in ``control[CURRENT]``; a single run is
        case 0) before TIME_BUDGET is written for it; ``None``: no limit. The time
        numba takes to compile or load the function is not counted.

    Returns
    -------
    Any
        What ``function`` returned.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C, once the loop has stopped (at its next step); also when the command
        line's Ctrl-C flag is set (:mod:`siro._interrupt`), within a slice, even if
        its KeyboardInterrupt was swallowed before the call.
    """
    if _ctrl_c.is_set():  # a Ctrl-C whose KeyboardInterrupt Python swallowed (siro._interrupt)
        raise KeyboardInterrupt
    control = np.zeros(CONTROL_SIZE, dtype=np.int64)
    control[CURRENT] = -1
    outcome: dict[str, Any] = {}
    # held until the worker has filled ``outcome``: a bare lock, whose wait is one C call
    # that a signal cuts short (threading.Event's Python code could be left half-way by one)
    done = threading.Lock()
    done.acquire()
    try:
        worker = _idle.get_nowait()
    except queue.Empty:
        worker = _Worker()
    case, started = -1, time.monotonic()
    worker.start(function, (*args, control), done, outcome)
    try:
        while not done.acquire(timeout=_SLICE):
            if _ctrl_c.is_set():  # the same, swallowed while the call runs
                raise KeyboardInterrupt
            current, now = int(control[CURRENT]), time.monotonic()
            if current != case:
                case, started = current, now
            elif case >= 0 and wall_time is not None and now - started > wall_time and control[REQUEST] == OK:
                control[TARGET] = case
                control[REQUEST] = TIME_BUDGET
    except KeyboardInterrupt:
        control[REQUEST] = INTERRUPTED
        # the Ctrl-C may land just after the wait got ``done``, the call over: wait only if it is not
        if not outcome:
            done.acquire()
        raise
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def integrate(y0: np.ndarray, sample_times: np.ndarray, t_end: float, system: System,
              settings: EngineSettings, *, wall_time: float | None = None,
              controller: Controller | None = None) -> tuple:
    """:func:`siro.simulation.engine.loop.integrate` on contiguous float64 arrays (any array-like in).

    Run through :func:`watched`: Ctrl-C stops it promptly (KeyboardInterrupt), and
    past ``wall_time`` seconds it stops with status TIME_BUDGET. ``controller``:
    ``None`` for a passive run.
    """
    arrays = (np.ascontiguousarray(y0, dtype=np.float64), np.ascontiguousarray(sample_times, dtype=np.float64))
    law = no_controller() if controller is None else controller
    return watched(_integrate, (*arrays, float(t_end), system, settings, law), wall_time)
