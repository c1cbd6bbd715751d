"""A sampled controller inside the engine: measure, compute, hold (zero-order hold).

Every ``period`` seconds the loop stops a step at the tick and calls :func:`tick`. It
measures the state (optionally noisy, optionally from ``delay`` ticks ago), forms the
controller's state ``x`` (:data:`STATE_NAMES`: the swing, each arm's error from the
reference opening ``alpha_ref(t)``, the hanging point), computes

    u = feedforward - K(alpha) x,     u = (tau1, tau2, x_p_ddot)   (:data:`INPUT_NAMES`)

with the gain ``K`` interpolated along the measured mean arm angle, the hinge
feedforward the holding torque at that angle and the trolley's the reference's
acceleration, clips it to the actuators' limits, passes
it through the actuators' first-order lag and writes it into ``system.drive``, which
the right-hand side reads until the next tick (:mod:`siro.simulation.engine.dynamics`).

The hinge drives act while an arm is free or rests on the body (a drive opens it off
there: the stop's force turns tensile and the loop releases it); an arm resting on its
shoulder idles its drive (the stop holds it open). The hanging point moves at the commanded acceleration between
ticks; its position and speed are integrated exactly here (a quadratic between ticks)
and each tick is logged: time, the three inputs applied, ``x_p`` and ``x_p'``. The
silo's walls are placed from the hanging point's position at the last tick until the
next: between ticks they are off by at most ``period`` times the trolley's speed
plus half its acceleration times ``period^2`` (5 mm at 100 Hz and the default limits).
Units: rad, rad/s, m, m/s, N m, m/s^2, s.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.equations import FIXED, SYMMETRIC
from siro.simulation.engine.records import HANGING_POINT, HOOK_LOCKED, LOCKED_SHOULDER, PHASE, Mode, System

#: The controller's state ``x``, the columns of its gains.
STATE_NAMES: tuple[str, ...] = ("theta", "psi", "alpha1_error", "alpha2_error", "x_p",
                                "theta_dot", "psi_dot", "alpha1_dot_error", "alpha2_dot_error", "x_p_dot")
#: The controller's outputs, the rows of its gains and the entries of ``System.drive``.
INPUT_NAMES: tuple[str, ...] = ("tau1", "tau2", "x_p_ddot")
N_STATE = len(STATE_NAMES)
N_INPUT = len(INPUT_NAMES)

#: The columns of a reference: the arms' opening and the hanging point's motion.
REFERENCE_COLUMNS: tuple[str, ...] = ("time", "alpha", "alpha_dot", "x_p", "x_p_dot", "x_p_ddot")
R_ALPHA, R_ALPHA_DOT, R_X_P, R_X_P_DOT, R_X_P_DDOT = range(1, 6)

# Controller.limits
HINGE_TORQUE, HINGE_SPEED, HINGE_KIND, TROLLEY_ACCELERATION, TROLLEY_SPEED, TROLLEY_STROKE = range(6)
#: Controller.limits[HINGE_KIND]: what the hinge actuators are
NO_HINGE_DRIVE, MOTOR, BRAKE = 0.0, 1.0, 2.0
N_LIMITS = 6
# Controller.memory: the hanging point, the next tick, the ticks logged, the lagged inputs,
# the relative rate psi' - theta' at the last tick, whether the hook should lock now
X_P, X_P_DOT, NEXT_TICK, LOGGED = range(4)
APPLIED = 4  # memory[APPLIED:APPLIED + N_INPUT]
RELATIVE_RATE = APPLIED + N_INPUT
LOCK_NOW = RELATIVE_RATE + 1
MEMORY_SIZE = LOCK_NOW + 1
# Controller.scratch: the measured state, the reference now, the controller's state, the command
N_GOAL = 5
S_MEASURED, S_GOAL = 0, 8
S_STATE = S_GOAL + N_GOAL
S_COMMAND = S_STATE + N_STATE
SCRATCH_SIZE = S_COMMAND + N_INPUT
# Controller.log columns
LOG_COLUMNS: tuple[str, ...] = ("time", *INPUT_NAMES, "x_p", "x_p_dot", "hook_torque")
#: The log's column of the hook lock's torque (N m, 0 while unlocked), written after the tick's solve.
HOOK_TORQUE_COLUMN = LOG_COLUMNS.index("hook_torque")


class Controller(NamedTuple):
    """A sampled state-feedback law and what it remembers (see the module docstring).

    Attributes
    ----------
    period : float
        Sampling period, s; ``inf`` for no controller.
    alphas : ndarray, shape (k,)
        The schedule's opening angles, rad, ascending.
    gains : ndarray, shape (k, N_INPUT, N_STATE)
        ``K`` at each angle.
    holding : ndarray, shape (k,)
        Each hinge drive's feedforward torque at each angle, N m.
    reference : ndarray, shape (r, len(REFERENCE_COLUMNS))
        The reference: rows ``(t, alpha_ref, alpha_ref', x_p_ref, x_p_ref', x_p_ref'')``,
        linear between rows, the last row's positions held after it (zero rates); none
        (r = 0): the arms' reference is their measured mean (no arm error) and the
        hanging point's its centre at rest.
    limits : ndarray, shape (N_LIMITS,)
        Hinge torque (N m), hinge speed (rad/s), what the hinge actuators are
        (NO_HINGE_DRIVE, MOTOR or BRAKE: a torque that only resists the arm's motion),
        the trolley's acceleration (m/s^2), speed (m/s) and stroke (m, each way).
    lag : float
        Time constant of the actuators' first-order lag, s (0: none).
    hook_after : float
        The hook locks at the first tick from this time on (s; ``inf``: never) at which
        both arms rest on their shoulders and the relative rate ``psi' - theta'`` has
        changed sign since the last tick, so that it locks with almost no impulse.
    noise : ndarray, shape (2,)
        Standard deviations of the measurement noise on angles (rad) and rates (rad/s).
    seed : int
        Of the noise: the run seeds numba's generator with it in the thread it runs in
        (the generator's state is the thread's), so a run's noise is the same every time.
    history : ndarray, shape (delay + 1, 8)
        The last measurements, newest first (``delay`` ticks of measurement delay).
    memory : ndarray, shape (MEMORY_SIZE,)
    log : ndarray, shape (n, len(LOG_COLUMNS))
    scratch : ndarray, shape (SCRATCH_SIZE,)
        Working vectors of :func:`tick`.
    """

    period: float
    alphas: np.ndarray
    gains: np.ndarray
    holding: np.ndarray
    reference: np.ndarray
    limits: np.ndarray
    lag: float
    hook_after: float
    noise: np.ndarray
    seed: int
    history: np.ndarray
    memory: np.ndarray
    log: np.ndarray
    scratch: np.ndarray


@numba.njit(cache=True)
def no_controller() -> Controller:
    """The :class:`Controller` of a passive run (never ticks)."""
    return Controller(np.inf, np.zeros(1), np.zeros((1, N_INPUT, N_STATE)), np.zeros(1),
                      np.zeros((0, len(REFERENCE_COLUMNS))),
                      np.zeros(N_LIMITS), 0.0, np.inf, np.zeros(2), 0, np.zeros((1, 8)), np.zeros(MEMORY_SIZE),
                      np.zeros((0, len(LOG_COLUMNS))), np.zeros(SCRATCH_SIZE))


@numba.njit(cache=True)
def _reference(reference: np.ndarray, t: float, out: np.ndarray) -> None:
    """The reference's row at ``t`` into ``out`` (REFERENCE_COLUMNS after the time),
    linear between rows; after the last row its positions, with zero rates."""
    rows = reference.shape[0]
    if t >= reference[rows - 1, 0]:
        out[:] = 0.0
        out[R_ALPHA - 1] = reference[rows - 1, R_ALPHA]
        out[R_X_P - 1] = reference[rows - 1, R_X_P]
        return
    if t <= reference[0, 0]:
        out[:] = reference[0, 1:]
        return
    i = np.searchsorted(reference[:, 0], t) - 1
    w = (t - reference[i, 0]) / (reference[i + 1, 0] - reference[i, 0])
    out[:] = (1.0 - w) * reference[i, 1:] + w * reference[i + 1, 1:]


@numba.njit(cache=True)
def _clip_hinge(torque: float, rate: float, limits: np.ndarray) -> float:
    """A hinge drive's torque within its limits: none without a drive; magnitude; a
    brake's passivity (it only resists the motion); and the speed: at or above it a motor
    brakes with all its torque, so that gravity cannot carry the arm much past it."""
    if limits[HINGE_KIND] == NO_HINGE_DRIVE:
        return 0.0
    largest = limits[HINGE_TORQUE]
    torque = min(max(torque, -largest), largest)
    if abs(rate) >= limits[HINGE_SPEED]:
        return -largest if rate > 0.0 else largest
    if limits[HINGE_KIND] == BRAKE and torque * rate > 0.0:
        return 0.0
    return torque


@numba.njit(cache=True)
def _clip_trolley(acceleration: float, x: float, v: float, period: float, limits: np.ndarray) -> float:
    """The hanging point's acceleration within its limits over the coming period: its
    magnitude, the speed it reaches, and the stroke (full braking once stopping from
    where the period ends would overrun it; braking a period at a time covers exactly
    ``v^2 / (2 a)``, so the point stops inside)."""
    largest, fastest = limits[TROLLEY_ACCELERATION], limits[TROLLEY_SPEED]
    acceleration = min(max(acceleration, -largest), largest)
    acceleration = min(max(acceleration, (-fastest - v) / period), (fastest - v) / period)
    v_end = v + acceleration * period
    x_end = x + (v + 0.5 * acceleration * period) * period
    if abs(x_end + v_end * abs(v_end) / (2.0 * largest)) > limits[TROLLEY_STROKE] and v_end * x_end > 0.0:
        # full braking toward the centre, even if it turns the point back within the
        # period: back is inward
        acceleration = -largest if x_end > 0.0 else largest
    return acceleration


@numba.njit(cache=True)
def _bracket(grid: np.ndarray, value: float) -> tuple[int, int, float]:
    """``(i, j, w)``: ``value`` lies a fraction ``w`` of the way from ``grid[i]`` to ``grid[j]``
    (``i == j`` beyond the ends: the end value is held)."""
    last = grid.shape[0] - 1
    if value <= grid[0]:
        return 0, 0, 0.0
    if value >= grid[last]:
        return last, last, 0.0
    j = np.searchsorted(grid, value)
    return j - 1, j, (value - grid[j - 1]) / (grid[j] - grid[j - 1])


@numba.njit(cache=True)
def tick(controller: Controller, t: float, y: np.ndarray, system: System, mode: Mode) -> None:
    """Update ``system.drive`` at the tick at ``t`` from the state ``y``; log it.

    Allocates nothing (a run has a tick every few steps): its vectors live in
    ``controller.scratch``.
    """
    memory, drive, scratch = controller.memory, system.drive, controller.scratch
    measured, goal = scratch[S_MEASURED:S_MEASURED + 8], scratch[S_GOAL:S_GOAL + N_GOAL]
    x, command = scratch[S_STATE:S_STATE + N_STATE], scratch[S_COMMAND:S_COMMAND + N_INPUT]
    # the hanging point moved at the held acceleration since the last tick
    elapsed = t - (memory[NEXT_TICK] - controller.period) if memory[LOGGED] > 0 else 0.0
    memory[X_P] += memory[X_P_DOT] * elapsed + 0.5 * drive[2] * elapsed**2
    memory[X_P_DOT] += drive[2] * elapsed
    history = controller.history
    for row in range(history.shape[0] - 1, 0, -1):
        history[row] = history[row - 1]
    history[0] = y
    # until the delay line is full, the oldest measurement there is
    measured[:] = history[min(int(memory[LOGGED]), history.shape[0] - 1)]
    if controller.noise[0] > 0.0 or controller.noise[1] > 0.0:
        for i in range(8):
            measured[i] += controller.noise[0 if i < 4 else 1] * np.random.standard_normal()

    if controller.reference.shape[0] > 0:
        _reference(controller.reference, t, goal)
    else:
        goal[:] = 0.0
        goal[R_ALPHA - 1], goal[R_ALPHA_DOT - 1] = 0.5 * (measured[2] + measured[3]), 0.5 * (measured[6] + measured[7])
    x[0], x[1], x[5], x[6] = measured[0], measured[1], measured[4], measured[5]
    x[4], x[9] = memory[X_P] - goal[R_X_P - 1], memory[X_P_DOT] - goal[R_X_P_DOT - 1]
    for arm in range(2):
        x[2 + arm] = measured[2 + arm] - goal[R_ALPHA - 1]
        x[7 + arm] = measured[6 + arm] - goal[R_ALPHA_DOT - 1]
    i0, i1, w = _bracket(controller.alphas, 0.5 * (measured[2] + measured[3]))
    gains = controller.gains
    for i in range(N_INPUT):
        total = 0.0
        for j in range(N_STATE):
            total += ((1.0 - w) * gains[i0, i, j] + w * gains[i1, i, j]) * x[j]
        command[i] = -total
    command[2] += goal[R_X_P_DDOT - 1]
    hold = (1.0 - w) * controller.holding[i0] + w * controller.holding[i1]
    for arm in range(2):
        if mode.ints[PHASE, arm] == LOCKED_SHOULDER:
            command[arm] = 0.0
        else:
            command[arm] = _clip_hinge(command[arm] + hold, y[6 + arm], controller.limits)
    command[2] = _clip_trolley(command[2], memory[X_P], memory[X_P_DOT], controller.period, controller.limits)

    blend = 1.0 if controller.lag <= 0.0 else controller.period / (controller.period + controller.lag)
    for i in range(N_INPUT):
        memory[APPLIED + i] += blend * (command[i] - memory[APPLIED + i])
        drive[i] = memory[APPLIED + i]
    drive[HANGING_POINT] = memory[X_P]
    row = int(memory[LOGGED])
    if row < controller.log.shape[0]:
        log = controller.log
        log[row, 0] = t
        for i in range(N_INPUT):
            log[row, 1 + i] = memory[APPLIED + i]
        log[row, 1 + N_INPUT] = memory[X_P]
        log[row, 2 + N_INPUT] = memory[X_P_DOT]
        memory[LOGGED] += 1
    relative = y[5] - y[4]
    memory[LOCK_NOW] = 0.0
    if (t >= controller.hook_after and drive[HOOK_LOCKED] == 0.0 and memory[LOGGED] > 1
            and relative * memory[RELATIVE_RATE] <= 0.0 and _on_shoulders(system, mode)):
        memory[LOCK_NOW] = 1.0
    memory[RELATIVE_RATE] = relative
    memory[NEXT_TICK] = t + controller.period


@numba.njit(cache=True)
def note_hook_torque(controller: Controller, torque: float) -> None:
    """The hook lock's torque after this tick's solve (N m), into the tick's log row."""
    row = int(controller.memory[LOGGED]) - 1
    if 0 <= row < controller.log.shape[0]:
        controller.log[row, HOOK_TORQUE_COLUMN] = torque


@numba.njit(cache=True)
def _on_shoulders(system: System, mode: Mode) -> bool:
    """Whether the arms rest on their shoulders (fixed arms always do for the lock)."""
    if system.arm_mode == FIXED:
        return True
    arms = 1 if system.arm_mode == SYMMETRIC else 2
    for arm in range(arms):
        if mode.ints[PHASE, arm] != LOCKED_SHOULDER:
            return False
    return True
