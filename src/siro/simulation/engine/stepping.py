"""One step of the hybrid system's integration: its DOP853 stages and how long it may be.

:func:`advance_stops` (where nothing but the rigid stops acts) and :func:`advance_any`
try steps until one meets the tolerances; :func:`rate` evaluates the right-hand side
into the stages; :func:`step_bound` says how long a step event location allows. The loop
around them (event location, transitions, output) is :mod:`siro.simulation.engine.loop`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.contact_points import ARM_LENGTH, CABLE_LENGTH, reach
from siro.model.equations import FIXED, LEAF
from siro.simulation import dop853
from siro.simulation.dop853_tableau import A
from siro.simulation.engine.dynamics import new_work, rates_into, reduced_rates
from siro.simulation.engine.records import (
    FREE,
    N_FORCES,
    OK,
    PHASE,
    STEP_TOO_SMALL,
    EngineSettings,
    Mode,
    System,
)
from siro.simulation.engine.wall import in_contact, left_wall, right_wall, smallest_gap

# columns of the statistics counters
ACCEPTED = 0
REJECTED = 1
RHS_EVALUATIONS = 2

#: The widest gap between the nodes of a DOP853 step (its stages' fractions of the step,
#: 0 and 1 included): 4/15. A locked arm's stop force is watched at every stage, so a
#: step of ``max_step / WIDEST_NODE_GAP`` still sees it at least every ``max_step``.
#: How many times the distance the present rates would carry a point in a proposed step
#: its gap must exceed for the step to go unbounded near the wall: the bound of
#: :func:`siro.simulation.engine.events._clear_during` over the step is wider than the
#: first-order distance, and a step it rejects is taken again, wasted.
WALL_MARGIN = 4.0
WIDEST_NODE_GAP = float(np.diff(np.sort(np.append(A.sum(axis=1), 1.0))).max())


class Scratch(NamedTuple):
    """The loop's working arrays, allocated once per run.

    Attributes
    ----------
    k : ndarray, shape (N_STAGES_EXTENDED, 8)
        The stages of a step, ``k[0]`` the rate at its start.
    stage : ndarray, shape (8,)
        The state of the stage being evaluated.
    work : ndarray, shape (WORK_ROWS, 4)
        The solve of :func:`~siro.simulation.engine.dynamics.rates_into`.
    stage_forces : ndarray, shape (N_FORCES,)
        A stage's contact forces (its stop forces go into ``force_range``).
    y_new, forces : ndarray, shapes (8,) and (N_FORCES,)
        The state at a step's end and its contact forces.
    statistics : ndarray of int64, shape (3,)
        Accepted and rejected steps, right-hand sides evaluated.
    force_range : ndarray, shape (2, 4)
        The smallest and the largest stop force on each structural column over the
        stages of the step (see :data:`WIDEST_NODE_GAP`).
    """

    k: np.ndarray
    stage: np.ndarray
    work: np.ndarray
    stage_forces: np.ndarray
    y_new: np.ndarray
    forces: np.ndarray
    statistics: np.ndarray
    force_range: np.ndarray


@numba.njit(cache=True)
def new_scratch() -> Scratch:
    return Scratch(np.empty((dop853.N_STAGES_EXTENDED, 8)), np.empty(8), new_work(), np.empty(N_FORCES),
                   np.empty(8), np.empty(N_FORCES), np.zeros(3, dtype=np.int64), np.empty((2, 4)))


@numba.njit(**LEAF)
def only_stops(system: System, mode: Mode) -> bool:
    """Whether nothing but rigid stops acts in this mode (the fast right-hand side)."""
    return not system.contact.compliant and not (system.wall.enabled and in_contact(mode))


@numba.njit(**LEAF)
def _stop_rate(y: np.ndarray, system: System, mode: Mode, scratch: Scratch, row: int, forces: np.ndarray) -> None:
    """The rate at ``y`` into ``scratch.k[row]`` and the stop forces into ``forces``, where
    :func:`only_stops`."""
    reduced_rates(y, system, mode.active, scratch.work, scratch.k, row, forces)


@numba.njit(cache=True)
def _any_rate(y: np.ndarray, system: System, mode: Mode, scratch: Scratch, row: int, forces: np.ndarray) -> None:
    """The rate at ``y`` into ``scratch.k[row]`` and the contact forces into ``forces``, in any mode."""
    rates_into(y, system, mode.active, mode, scratch.work, scratch.k[row], forces)


@numba.njit(cache=True)
def rate(y: np.ndarray, system: System, mode: Mode, scratch: Scratch, row: int, forces: np.ndarray) -> None:
    """The rate at ``y`` into ``scratch.k[row]`` and the contact forces into ``forces``."""
    if only_stops(system, mode):
        _stop_rate(y, system, mode, scratch, row, forces)
    else:
        _any_rate(y, system, mode, scratch, row, forces)


@numba.njit(**LEAF)
def _fold_forces(forces: np.ndarray, active: np.ndarray, force_range: np.ndarray) -> None:
    """Widen ``force_range`` to the stop forces of the held columns in ``forces``."""
    for c in range(active.shape[0]):
        if not active[c]:
            force_range[0, c] = min(force_range[0, c], forces[c])
            force_range[1, c] = max(force_range[1, c], forces[c])


# Compiled into :func:`advance_stops` and :func:`advance_any` (``inline``) with their
# right-hand side ``stage_rate``: the first compiled without reference counting, which
# a call that takes the records would otherwise pay as an atomic update for every array
# they hold, at every stage (measured: half of the loop's reference counts).
@numba.njit(cache=True, inline="always")
def _stages(y: np.ndarray, h: float, first: int, last: int, system: System, mode: Mode, scratch: Scratch,
            stage_rate: Callable[..., None]) -> None:
    """The stages ``first`` to ``last - 1`` of a step of ``h`` from ``y`` into ``scratch.k``,
    their stop forces folded into ``scratch.force_range``."""
    # the fields read once for all the stages: in advance_any each read of an array
    # field counts a reference
    k, stage, forces, force_range, active = scratch.k, scratch.stage, scratch.stage_forces, scratch.force_range, \
        mode.active
    for s in range(first, last):
        dop853.stage_state(k, s, h, y, stage)
        stage_rate(stage, system, mode, scratch, s, forces)
        _fold_forces(forces, active, force_range)


@numba.njit(cache=True, inline="always")
def _advance(y: np.ndarray, t: float, h: float, system: System, mode: Mode, settings: EngineSettings,
             scratch: Scratch, stage_rate: Callable[..., None]) -> tuple[float, float, int]:
    """:func:`advance_stops` with the right-hand side ``stage_rate``."""
    k, y_new, statistics = scratch.k, scratch.y_new, scratch.statistics
    while True:
        scratch.force_range[0, :] = np.inf
        scratch.force_range[1, :] = -np.inf
        _stages(y, h, 1, dop853.N_STAGES, system, mode, scratch, stage_rate)
        dop853.solution(k, h, y, y_new)
        stage_rate(y_new, system, mode, scratch, dop853.N_STAGES, scratch.forces)
        statistics[RHS_EVALUATIONS] += dop853.N_STAGES
        norm = dop853.error_norm(k, h, y, y_new, settings.rtol, settings.atol)
        if np.isfinite(norm) and norm <= 1.0:
            # the dense output's extra stages
            _stages(y, h, dop853.N_STAGES + 1, dop853.N_STAGES_EXTENDED, system, mode, scratch, stage_rate)
            statistics[RHS_EVALUATIONS] += dop853.N_STAGES_EXTENDED - dop853.N_STAGES - 1
            return norm, h, OK
        statistics[REJECTED] += 1
        h *= dop853.MIN_FACTOR if not np.isfinite(norm) else dop853.step_factor(norm)
        if h < 1e-14 * max(1.0, t):
            return norm, h, STEP_TOO_SMALL


@numba.njit(**LEAF)
def advance_stops(y: np.ndarray, t: float, h: float, system: System, mode: Mode, settings: EngineSettings,
                  scratch: Scratch) -> tuple[float, float, int]:
    """Try steps from ``(t, y)`` until one meets the tolerances; ``scratch.k[0]`` holds the rate at ``y``.
    Only where :func:`only_stops` (else :func:`advance_any`).

    Fills the stages (the dense output's included), the new state ``scratch.y_new``
    and its contact forces ``scratch.forces``, and returns ``(error norm, h, status)``
    with ``h`` the accepted step (status STEP_TOO_SMALL if it shrank below 1e-14 s).
    """
    return _advance(y, t, h, system, mode, settings, scratch, _stop_rate)


@numba.njit(cache=True)
def advance_any(y: np.ndarray, t: float, h: float, system: System, mode: Mode, settings: EngineSettings,
                scratch: Scratch) -> tuple[float, float, int]:
    """:func:`advance_stops` in any mode (compliant stops, a point on the wall)."""
    return _advance(y, t, h, system, mode, settings, scratch, _any_rate)


@numba.njit(cache=True)
def step_bound(y: np.ndarray, h: float, system: System, mode: Mode, settings: EngineSettings) -> float:
    """The longest step event location allows from ``y`` for a proposed step ``h``:
    ``max_step`` where an event function is only checked at a step's ends or sampled
    inside it, unbounded elsewhere.

    Bounded: a locked arm (its stop force, watched at the step's nodes: ``max_step /
    WIDEST_NODE_GAP``), a point on the wall, a point that may reach
    the wall within the step (its gap less WALL_MARGIN times the distance the largest levers
    would carry it at the present rates). Unbounded: free arms, compliant stops, far
    from the wall: the crossings of those slots are isolated exactly on the
    interpolant (:func:`siro.simulation.engine.events.earliest_event`), and a step
    that comes near the wall after all is taken again, bounded
    (:func:`siro.simulation.engine.events._clear_during` decides). In free space this
    is :func:`stop_bound`.
    """
    if system.wall.enabled:
        if in_contact(mode):
            return settings.max_step
        p = system.p
        speed = p[CABLE_LENGTH] * abs(y[4]) + reach(p) * abs(y[5]) + p[ARM_LENGTH] * (abs(y[6]) + abs(y[7]))
        if smallest_gap(y[:4], p, right_wall(system), left_wall(system)) <= WALL_MARGIN * speed * h:
            return settings.max_step
    return stop_bound(system, mode, settings)


@numba.njit(**LEAF)
def stop_bound(system: System, mode: Mode, settings: EngineSettings) -> float:
    """The stops' part of :func:`step_bound`: ``max_step / WIDEST_NODE_GAP`` while a rigid
    arm is locked, else unbounded. Compiled without reference counting, for the steps
    in free space."""
    if not system.contact.compliant and system.arm_mode != FIXED:
        for arm in range(2):
            if mode.ints[PHASE, arm] != FREE:
                return settings.max_step / WIDEST_NODE_GAP
    return np.inf
