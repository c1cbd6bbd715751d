"""The compiled hybrid integrator's front door: DOP853 with exact event location and stop contacts.

The engine itself lives in :mod:`siro.simulation.engine`, split by concern:

* ``records``: the named flags and the records the compiled functions pass around
  (:class:`System`, :class:`EngineSettings`, :class:`EventLog`, ...);
* ``dynamics``: the right-hand side and the compliant stop torque;
* ``events``: the event functions and their location on a step's interpolant;
* ``rigid``: rigid impacts with restitution, locking and release;
* ``compliant``: the episodes of a compliant contact;
* ``reduction``: the swing metrics folded on the fly (the batch engine);
* ``loop``: the integration loop behind :func:`integrate` and ``integrate_reduced``.

This module calls the loop on the records of
:func:`siro.simulation.simulate.engine_inputs` and gives the flags and status messages
the rest of siro reads.
"""

from __future__ import annotations

import numpy as np

from siro.simulation.engine.loop import integrate as _integrate
from siro.simulation.engine.records import (
    BODY,
    BOTH_ARMS,
    COMPRESSION,
    FREE,
    LOCK,
    LOCKED_BODY,
    LOCKED_SHOULDER,
    OK,
    OUT,
    RESTING,
    RESTITUTION,
    SHOULDER,
    STATUS_MESSAGES,
    STEP_TOO_SMALL,
    STOP_HIT,
    TOO_MANY_EVENTS,
    TOO_MANY_STEPS,
    UNLOCK,
    ContactLaw,
    EngineSettings,
    EventLog,
    System,
)

__all__ = [
    "BODY", "BOTH_ARMS", "COMPRESSION", "FREE", "LOCK", "LOCKED_BODY", "LOCKED_SHOULDER", "OK", "OUT", "RESTING",
    "RESTITUTION", "SHOULDER", "STATUS_MESSAGES", "STEP_TOO_SMALL", "STOP_HIT", "TOO_MANY_EVENTS",
    "TOO_MANY_STEPS", "UNLOCK", "ContactLaw", "EngineSettings", "EventLog", "System", "integrate",
]


def integrate(y0: np.ndarray, sample_times: np.ndarray, t_end: float, system: System,
              settings: EngineSettings) -> tuple:
    """:func:`siro.simulation.engine.loop.integrate` on contiguous float64 arrays (any array-like in)."""
    return _integrate(np.ascontiguousarray(y0, dtype=np.float64), np.ascontiguousarray(sample_times, dtype=np.float64),
                      float(t_end), system, settings)
