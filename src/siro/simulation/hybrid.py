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

This module turns the engine inputs of :func:`siro.simulation.simulate.engine_inputs`
(flat arrays, the form a description is packed into) into those records, and gives
the flags and status messages the rest of siro reads.
"""

from __future__ import annotations

from typing import Any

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
    new_system,
)

__all__ = [
    "BODY", "BOTH_ARMS", "COMPRESSION", "FREE", "LOCK", "LOCKED_BODY", "LOCKED_SHOULDER", "OK", "OUT", "RESTING",
    "RESTITUTION", "SHOULDER", "STATUS_MESSAGES", "STEP_TOO_SMALL", "STOP_HIT", "TOO_MANY_EVENTS",
    "TOO_MANY_STEPS", "UNLOCK", "ContactLaw", "EngineSettings", "EventLog", "System", "engine_records",
    "integrate",
]


def engine_records(*, model: int, arm_mode: int, p: np.ndarray, stops: np.ndarray, contact: np.ndarray,
                   solver: np.ndarray, event_capacity: int) -> tuple[System, EngineSettings]:
    """The :class:`System` and :class:`EngineSettings` of a run's engine inputs.

    Parameters
    ----------
    model, arm_mode : int
        See :mod:`siro.model.equations`.
    p : ndarray, shape (14,)
        Parameter vector.
    stops : ndarray, shape (2,)
        ``(stop_angle, fold_angle)`` in rad.
    contact : ndarray, shape (6,)
        ``(compliant flag, restitution, stiffness, exponent, damping, lock_velocity)``.
    solver : ndarray, shape (5,)
        ``(rtol, atol, first_step, max_step, max_steps)``.
    event_capacity : int
        Most events recorded.
    """
    compliant, restitution, stiffness, exponent, damping, lock_velocity = (float(v) for v in contact)
    law = ContactLaw(compliant != 0.0, restitution, stiffness, exponent, damping, lock_velocity)
    system = new_system(int(model), int(arm_mode), np.ascontiguousarray(p, dtype=np.float64),
                        np.ascontiguousarray(stops, dtype=np.float64), law)
    rtol, atol, first_step, max_step, max_steps = (float(v) for v in solver)
    settings = EngineSettings(rtol, atol, first_step, max_step, int(max_steps), int(event_capacity))
    return system, settings


def integrate(y0: np.ndarray, sample_times: np.ndarray, t_end: float, **inputs: Any) -> tuple:
    """Integrate the hybrid system from ``t = 0`` to ``t_end``.

    Parameters
    ----------
    y0 : ndarray, shape (8,)
        Initial ``(theta, psi, alpha1, alpha2, rates)`` in rad and rad/s.
    sample_times : ndarray, shape (n,)
        Increasing output times in [0, t_end], s.
    t_end : float
        s.
    **inputs
        The engine inputs, as :func:`engine_records` takes them.

    Returns
    -------
    tuple
        ``(samples (n, 8), n_samples_written, events (EventLog), n_events, status,
        statistics [accepted, rejected, rhs_evaluations])``.
    """
    system, settings = engine_records(**inputs)
    return _integrate(np.ascontiguousarray(y0, dtype=np.float64), np.ascontiguousarray(sample_times, dtype=np.float64),
                      float(t_end), system, settings)
