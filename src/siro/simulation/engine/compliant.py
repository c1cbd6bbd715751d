"""Compliant stops: the episodes of a Hunt-Crossley contact, reported as rigid events are.

With compliant contact the arms are always free and a torque ``k d^n (1 + c/k d')``
acts on a penetration ``d`` past a stop (:func:`siro.simulation.engine.dynamics.contact_torque`).
The engine follows each arm's contact episode, OUT -> COMPRESSION (onset) ->
RESTITUTION (maximum compression) -> OUT (separation) or RESTING (come to rest on the
stop) -> OUT (leaves it), so that the same events are reported: ``stop_hit`` at onset
(its "after" state and energy loss at the end of the rebound), ``lock`` when the arm
comes to rest pressed on the stop, ``unlock`` when it separates from that rest.
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import SYMMETRIC, total_energy
from siro.simulation.engine.records import (
    BOTH_ARMS,
    COMPRESSION,
    CONTACT_PHASE,
    CONTACT_STOP,
    LOCK,
    OPEN_EVENT,
    OUT,
    RESTING,
    RESTITUTION,
    UNLOCK,
    EventLog,
    Mode,
    System,
    record_impact,
    record_transition,
)


@numba.njit(cache=True)
def close_episode(log: EventLog, index: int, y: np.ndarray, system: System) -> None:
    """Give the ``stop_hit`` at record ``index`` its "after" state ``y`` and its energy loss."""
    if index < log.time.shape[0]:
        log.after[index] = y
        log.energy_lost[index] = total_energy(system.model, log.before[index][:4], log.before[index][4:], system.p) \
            - total_energy(system.model, y[:4], y[4:], system.p)


@numba.njit(cache=True)
def compliant_transition(y: np.ndarray, arm: int, side: int, system: System, mode: Mode, log: EventLog,
                         count: int, t: float) -> int:
    """Advance one arm's contact episode at an event of its slot ``side``; returns the event count."""
    who = BOTH_ARMS if system.arm_mode == SYMMETRIC else arm
    episode = mode.ints[CONTACT_PHASE, arm]
    if episode == OUT:
        mode.ints[CONTACT_STOP, arm] = side
        mode.ints[CONTACT_PHASE, arm] = COMPRESSION
        mode.ints[OPEN_EVENT, arm] = count
        count = record_impact(log, count, t, who, side, y, y, 0.0)
    elif episode == COMPRESSION:
        mode.ints[CONTACT_PHASE, arm] = RESTITUTION
    elif episode == RESTITUTION:
        close_episode(log, mode.ints[OPEN_EVENT, arm], y, system)
        mode.ints[OPEN_EVENT, arm] = -1
        if side == 0:
            mode.ints[CONTACT_PHASE, arm] = OUT
        else:
            mode.ints[CONTACT_PHASE, arm] = RESTING
            count = record_transition(log, count, t, LOCK, who, mode.ints[CONTACT_STOP, arm], y)
    else:
        mode.ints[CONTACT_PHASE, arm] = OUT
        count = record_transition(log, count, t, UNLOCK, who, mode.ints[CONTACT_STOP, arm], y)
    return count


@numba.njit(cache=True)
def close_open_episodes(log: EventLog, mode: Mode, y: np.ndarray, system: System) -> None:
    """At the end of a run, close the episodes still open with the final state ``y``."""
    for arm in range(2):
        if mode.ints[OPEN_EVENT, arm] >= 0:
            close_episode(log, mode.ints[OPEN_EVENT, arm], y, system)
