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
the same way. Waiting so costs a thread start per call (tens of microseconds).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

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
        On Ctrl-C, once the loop has stopped (at its next step).
    """
    control = np.zeros(CONTROL_SIZE, dtype=np.int64)
    control[CURRENT] = -1
    outcome: dict[str, Any] = {}

    def work() -> None:
        try:
            outcome["value"] = function(*args, control)
        except BaseException as error:  # noqa: BLE001  (handed to the waiting thread, which raises it)
            outcome["error"] = error

    case, started = -1, time.monotonic()
    worker = threading.Thread(target=work, name="siro-engine")
    worker.start()
    try:
        while worker.is_alive():
            worker.join(_SLICE)
            current, now = int(control[CURRENT]), time.monotonic()
            if current != case:
                case, started = current, now
            elif case >= 0 and wall_time is not None and now - started > wall_time and control[REQUEST] == OK:
                control[TARGET] = case
                control[REQUEST] = TIME_BUDGET
    except KeyboardInterrupt:
        control[REQUEST] = INTERRUPTED
        worker.join()
        raise
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def integrate(y0: np.ndarray, sample_times: np.ndarray, t_end: float, system: System,
              settings: EngineSettings, *, wall_time: float | None = None) -> tuple:
    """:func:`siro.simulation.engine.loop.integrate` on contiguous float64 arrays (any array-like in).

    Run through :func:`watched`: Ctrl-C stops it promptly (KeyboardInterrupt), and
    past ``wall_time`` seconds it stops with status TIME_BUDGET.
    """
    arrays = (np.ascontiguousarray(y0, dtype=np.float64), np.ascontiguousarray(sample_times, dtype=np.float64))
    return watched(_integrate, (*arrays, float(t_end), system, settings), wall_time)
