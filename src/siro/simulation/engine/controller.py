"""A sampled controller inside the engine: measure, compute, hold (zero-order hold).

Every ``period`` seconds the loop stops a step at the tick and calls :func:`tick`. It
measures the state (optionally noisy, optionally from ``delay`` ticks ago), forms the
controller's state ``x`` (:data:`STATE_NAMES`: the swing, each arm's error from the
reference opening ``alpha_ref(t)``, the hanging point), computes

    u = feedforward - K(alpha) x,     u = (tau1, tau2, x_p_ddot)   (:data:`INPUT_NAMES`)

with the gain ``K`` interpolated along the measured mean arm angle and the hinge
feedforward the holding torque at that angle, clips it to the actuators' limits, passes
it through the actuators' first-order lag and writes it into ``system.drive``, which
the right-hand side reads until the next tick (:mod:`siro.simulation.engine.dynamics`).

The hinge drives act while an arm is free; an arm resting on a stop idles its drive
(the stop holds it). The hanging point moves at the commanded acceleration between
ticks; its position and speed are integrated exactly here (a quadratic between ticks)
and each tick is logged: time, the three inputs applied, ``x_p`` and ``x_p'``.
Units: rad, rad/s, m, m/s, N m, m/s^2, s.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.simulation.engine.records import FREE, Mode, System

#: The controller's state ``x``, the columns of its gains.
STATE_NAMES: tuple[str, ...] = ("theta", "psi", "alpha1_error", "alpha2_error", "x_p",
                                "theta_dot", "psi_dot", "alpha1_dot_error", "alpha2_dot_error", "x_p_dot")
#: The controller's outputs, the rows of its gains and the entries of ``System.drive``.
INPUT_NAMES: tuple[str, ...] = ("tau1", "tau2", "x_p_ddot")
N_STATE = len(STATE_NAMES)
N_INPUT = len(INPUT_NAMES)

# Controller.limits
HINGE_TORQUE, HINGE_SPEED, BRAKE_ONLY, TROLLEY_ACCELERATION, TROLLEY_SPEED, TROLLEY_STROKE = range(6)
N_LIMITS = 6
# Controller.memory: the hanging point, the next tick, the ticks logged, the lagged inputs
X_P, X_P_DOT, NEXT_TICK, LOGGED = range(4)
APPLIED = 4  # memory[APPLIED:APPLIED + N_INPUT]
MEMORY_SIZE = APPLIED + N_INPUT
# Controller.log columns
LOG_COLUMNS: tuple[str, ...] = ("time", *INPUT_NAMES, "x_p", "x_p_dot")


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
    reference : ndarray, shape (r, 3)
        The reference opening: rows ``(t, alpha_ref, alpha_ref')``, linear between
        rows, the last row's angle held after it (and zero rate); none (r = 0): the
        reference is the measured angle (no arm error).
    limits : ndarray, shape (N_LIMITS,)
        Hinge torque (N m), hinge speed (rad/s), brake only (1.0: a torque only
        resists the arm's motion), the trolley's acceleration (m/s^2), speed (m/s) and
        stroke (m, each way).
    lag : float
        Time constant of the actuators' first-order lag, s (0: none).
    noise : ndarray, shape (2,)
        Standard deviations of the measurement noise on angles (rad) and rates (rad/s).
    history : ndarray, shape (delay + 1, 8)
        The last measurements, newest first (``delay`` ticks of measurement delay).
    memory : ndarray, shape (MEMORY_SIZE,)
    log : ndarray, shape (n, len(LOG_COLUMNS))
    """

    period: float
    alphas: np.ndarray
    gains: np.ndarray
    holding: np.ndarray
    reference: np.ndarray
    limits: np.ndarray
    lag: float
    noise: np.ndarray
    history: np.ndarray
    memory: np.ndarray
    log: np.ndarray


@numba.njit(cache=True)
def no_controller() -> Controller:
    """The :class:`Controller` of a passive run (never ticks)."""
    return Controller(np.inf, np.zeros(1), np.zeros((1, N_INPUT, N_STATE)), np.zeros(1), np.zeros((0, 3)),
                      np.zeros(N_LIMITS), 0.0, np.zeros(2), np.zeros((1, 8)), np.zeros(MEMORY_SIZE),
                      np.zeros((0, len(LOG_COLUMNS))))


@numba.njit(cache=True)
def seed_noise(seed: int) -> None:
    """Seed the measurement noise of the runs that follow (numba's own generator)."""
    np.random.seed(seed)


@numba.njit(cache=True)
def _reference(reference: np.ndarray, t: float) -> tuple[float, float]:
    """``(alpha_ref, alpha_ref')`` at ``t``."""
    rows = reference.shape[0]
    if t >= reference[rows - 1, 0]:
        return reference[rows - 1, 1], 0.0
    if t <= reference[0, 0]:
        return reference[0, 1], reference[0, 2]
    i = np.searchsorted(reference[:, 0], t) - 1
    w = (t - reference[i, 0]) / (reference[i + 1, 0] - reference[i, 0])
    return ((1.0 - w) * reference[i, 1] + w * reference[i + 1, 1],
            (1.0 - w) * reference[i, 2] + w * reference[i + 1, 2])


@numba.njit(cache=True)
def _clip_hinge(torque: float, rate: float, limits: np.ndarray) -> float:
    """A hinge drive's torque within its limits: magnitude, speed (above it the drive
    only brakes), and a brake's passivity (it only resists the motion)."""
    largest = limits[HINGE_TORQUE]
    torque = min(max(torque, -largest), largest)
    if (limits[BRAKE_ONLY] > 0.0 or abs(rate) >= limits[HINGE_SPEED]) and torque * rate > 0.0:
        return 0.0
    return torque


@numba.njit(cache=True)
def _clip_trolley(acceleration: float, x: float, v: float, period: float, limits: np.ndarray) -> float:
    """The hanging point's acceleration within its limits: magnitude, speed, and the
    stroke (it brakes at full acceleration when stopping would otherwise overrun)."""
    largest = limits[TROLLEY_ACCELERATION]
    acceleration = min(max(acceleration, -largest), largest)
    if abs(v) >= limits[TROLLEY_SPEED] and acceleration * v > 0.0:
        acceleration = 0.0
    ahead = v + acceleration * period
    stopping = x + ahead * period + ahead * abs(ahead) / (2.0 * largest)
    if abs(stopping) >= limits[TROLLEY_STROKE] and ahead * x > 0.0:
        acceleration = -largest if v > 0.0 else largest
    return acceleration


@numba.njit(cache=True)
def tick(controller: Controller, t: float, y: np.ndarray, system: System, mode: Mode) -> None:
    """Update ``system.drive`` at the tick at ``t`` from the state ``y``; log it."""
    memory, drive = controller.memory, system.drive
    # the hanging point moved at the held acceleration since the last tick
    elapsed = t - (memory[NEXT_TICK] - controller.period) if memory[LOGGED] > 0 else 0.0
    memory[X_P] += memory[X_P_DOT] * elapsed + 0.5 * drive[2] * elapsed**2
    memory[X_P_DOT] += drive[2] * elapsed
    history = controller.history
    for row in range(history.shape[0] - 1, 0, -1):
        history[row] = history[row - 1]
    history[0] = y
    if memory[LOGGED] < history.shape[0] - 1:
        measured = history[int(memory[LOGGED])].copy()  # the delay line is not yet full
    else:
        measured = history[history.shape[0] - 1].copy()
    measured[:4] += controller.noise[0] * np.random.standard_normal(4)
    measured[4:] += controller.noise[1] * np.random.standard_normal(4)

    x = np.empty(N_STATE)
    x[0], x[1], x[5], x[6] = measured[0], measured[1], measured[4], measured[5]
    x[4], x[9] = memory[X_P], memory[X_P_DOT]
    if controller.reference.shape[0] > 0:
        alpha_ref, rate_ref = _reference(controller.reference, t)
    else:
        alpha_ref, rate_ref = 0.5 * (measured[2] + measured[3]), 0.5 * (measured[6] + measured[7])
    for arm in range(2):
        x[2 + arm] = measured[2 + arm] - alpha_ref
        x[7 + arm] = measured[6 + arm] - rate_ref
    alpha = 0.5 * (measured[2] + measured[3])
    gain = np.empty((N_INPUT, N_STATE))
    for i in range(N_INPUT):
        for j in range(N_STATE):
            gain[i, j] = np.interp(alpha, controller.alphas, controller.gains[:, i, j])
    command = -(gain @ x)
    hold = np.interp(alpha, controller.alphas, controller.holding)
    for arm in range(2):
        if mode.phase[arm] != FREE:
            command[arm] = 0.0
        else:
            command[arm] = _clip_hinge(command[arm] + hold, y[6 + arm], controller.limits)
    command[2] = _clip_trolley(command[2], memory[X_P], memory[X_P_DOT], controller.period, controller.limits)

    blend = 1.0 if controller.lag <= 0.0 else controller.period / (controller.period + controller.lag)
    applied = memory[APPLIED:APPLIED + N_INPUT]
    for i in range(N_INPUT):
        applied[i] += blend * (command[i] - applied[i])
        drive[i] = applied[i]
    row = int(memory[LOGGED])
    if row < controller.log.shape[0]:
        log = controller.log[row]
        log[0] = t
        log[1:1 + N_INPUT] = applied
        log[1 + N_INPUT] = memory[X_P]
        log[2 + N_INPUT] = memory[X_P_DOT]
        memory[LOGGED] += 1
    memory[NEXT_TICK] = t + controller.period
