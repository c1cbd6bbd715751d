"""A sampled controller as a user describes it, and what the engine makes of it.

:class:`SampledLaw` is the data of a state-feedback law with a reference opening
(:mod:`siro.simulation.engine.controller` says how it acts); :mod:`siro.control`
designs them. :func:`engine_controller` packs one for a run, its limits read from the
robot's ``[actuators]``. :class:`Actuation` is what a run's actuators did, tick by tick.
:func:`law_to_toml` and :func:`load_law` write and read a law as a controller file.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from siro.description import Robot
from siro.description.errors import DescriptionError, line, require
from siro.description.toml_files import read_description
from siro.simulation.engine.controller import (
    INPUT_NAMES,
    LOG_COLUMNS,
    LOGGED,
    MEMORY_SIZE,
    N_INPUT,
    N_LIMITS,
    N_STATE,
    REFERENCE_COLUMNS,
    SCRATCH_SIZE,
    STATE_NAMES,
    BRAKE,
    MOTOR,
    NO_HINGE_DRIVE,
    Controller,
)

#: A law's hinge actuators, as the engine codes them.
HINGE_KINDS: dict[str, float] = {"motor": MOTOR, "brake": BRAKE, "none": NO_HINGE_DRIVE}

__all__ = ["INPUT_NAMES", "REFERENCE_COLUMNS", "STATE_NAMES", "Actuation", "SampledLaw", "engine_controller",
           "law_to_toml", "load_law"]


# eq=False: array fields (identity is the honest equality).
@dataclass(frozen=True, eq=False)
class SampledLaw:
    """``u = feedforward(alpha) - K(alpha) x`` every ``period`` seconds, held between ticks.

    Attributes
    ----------
    alphas : ndarray, shape (k,)
        Opening angles of the gain schedule, rad, ascending.
    gains : ndarray, shape (k, 3, 10)
        ``K`` at each angle: rows :data:`INPUT_NAMES`, columns :data:`STATE_NAMES`.
    holding : ndarray, shape (k,)
        Each hinge drive's feedforward torque at each angle, N m.
    reference : ndarray, shape (r, 6) or None
        The reference, rows :data:`REFERENCE_COLUMNS` ``(t, alpha, alpha', x_p, x_p',
        x_p'')`` (s, rad, rad/s, m, m/s, m/s^2): the arms' opening and the hanging
        point's motion; ``None``: no reference (no arm error, the hanging point's
        centre at rest).
    period : float
        Sampling period, s.
    hinges : {"motor", "brake", "none"}
        What the hinge actuators are: motors, brakes (a torque only resists the arm's
        motion) or none (the arms are passive whatever the gains say).
    lag : float
        First-order lag of every actuator, s (0: none).
    hook_after : float or None
        The hook lock: from this time on (s) the hook locks at the first tick with both
        arms on their shoulders and the relative rate ``psi' - theta'`` through zero
        (:mod:`siro.simulation.engine.controller`); ``None``: the hook stays free. It
        releases when a point meets the wall.
    delay : int
        Measurement delay, in ticks.
    noise : tuple of float
        Standard deviations of the measured angles (rad) and rates (rad/s).
    seed : int
        Of the measurement noise.
    name : str
        What the law is, for reports.
    """

    alphas: np.ndarray
    gains: np.ndarray
    holding: np.ndarray
    reference: np.ndarray | None = None
    period: float = 0.01
    hinges: str = "motor"
    lag: float = 0.0
    hook_after: float | None = None
    delay: int = 0
    noise: tuple[float, float] = (0.0, 0.0)
    seed: int = 0
    name: str = "sampled law"

    def __post_init__(self) -> None:
        alphas = np.asarray(self.alphas, dtype=float)
        k = alphas.size
        require(alphas.ndim == 1 and k >= 1 and bool(np.all(np.isfinite(alphas))) and bool(np.all(np.diff(alphas) > 0)),
                "controller.alphas", self.alphas, "must be an ascending array of finite angles in rad")
        gains = np.asarray(self.gains, dtype=float)
        require(gains.shape == (k, N_INPUT, N_STATE) and bool(np.all(np.isfinite(gains))), "controller.gains",
                f"shape {gains.shape}", f"must be finite, of shape ({k}, {N_INPUT}, {N_STATE})")
        holding = np.asarray(self.holding, dtype=float)
        require(holding.shape == (k,) and bool(np.all(np.isfinite(holding))), "controller.holding",
                f"shape {holding.shape}", f"must be {k} finite torques")
        if self.reference is not None:
            reference = np.asarray(self.reference, dtype=float)
            require(reference.ndim == 2 and reference.shape[1] == len(REFERENCE_COLUMNS) and reference.shape[0] >= 1
                    and bool(np.all(np.isfinite(reference))) and bool(np.all(np.diff(reference[:, 0]) > 0)),
                    "controller.reference", f"shape {reference.shape}",
                    f"must be rows {REFERENCE_COLUMNS} of finite numbers at increasing times")
        require(isinstance(self.period, int | float) and math.isfinite(self.period) and self.period > 0,
                "controller.period", self.period, "must be a positive number of seconds")
        require(isinstance(self.lag, int | float) and math.isfinite(self.lag) and self.lag >= 0,
                "controller.lag", self.lag, "must be a number of seconds >= 0")
        require(self.hook_after is None or (isinstance(self.hook_after, int | float) and math.isfinite(self.hook_after)
                                            and self.hook_after >= 0), "controller.hook_after", self.hook_after,
                "must be a number of seconds >= 0, or absent (the hook stays free)")
        require(self.hinges in HINGE_KINDS, "controller.hinges", self.hinges,
                f"must be one of {', '.join(HINGE_KINDS)}")
        require(isinstance(self.delay, int) and not isinstance(self.delay, bool) and self.delay >= 0,
                "controller.delay", self.delay, "must be a whole number of ticks >= 0")
        require(len(self.noise) == 2 and all(math.isfinite(v) and v >= 0 for v in self.noise),
                "controller.noise", self.noise, "must be two standard deviations >= 0 (rad, rad/s)")


# eq=False: array fields.
@dataclass(frozen=True, eq=False)
class Actuation:
    """What the actuators of a controlled run applied, one row per tick.

    Attributes
    ----------
    time : ndarray, shape (n,)
        The ticks, s.
    inputs : ndarray, shape (n, 3)
        :data:`INPUT_NAMES` as applied from each tick to the next (N m, N m, m/s^2).
    trolley : ndarray, shape (n, 2)
        The hanging point's position (m) and speed (m/s) at each tick.
    hook_torque : ndarray, shape (n,)
        The hook lock's torque at each tick, N m (0 while the hook is free).
    law : SampledLaw
    """

    time: np.ndarray
    inputs: np.ndarray
    trolley: np.ndarray
    hook_torque: np.ndarray
    law: SampledLaw

    def hanging_point(self, times: np.ndarray) -> np.ndarray:
        """The hanging point's position at ``times`` (s), m: exact, a quadratic from each tick."""
        times = np.asarray(times, dtype=float)
        tick = np.clip(np.searchsorted(self.time, times, side="right") - 1, 0, max(self.time.size - 1, 0))
        if self.time.size == 0:
            return np.zeros(times.shape)
        elapsed = times - self.time[tick]
        return self.trolley[tick, 0] + self.trolley[tick, 1] * elapsed + 0.5 * self.inputs[tick, 2] * elapsed**2

    def __getitem__(self, name: str) -> np.ndarray:
        """A column of the log by name (``tau1``, ``tau2``, ``x_p_ddot``, ``x_p``, ``x_p_dot``, ``hook_torque``)."""
        if name not in LOG_COLUMNS:
            raise KeyError(f"{name!r}: not a column; columns are {', '.join(LOG_COLUMNS)}")
        column = LOG_COLUMNS.index(name)
        if column == 0:
            return self.time
        if column <= N_INPUT:
            return self.inputs[:, column - 1]
        return self.hook_torque if name == "hook_torque" else self.trolley[:, column - 1 - N_INPUT]


def engine_controller(law: SampledLaw, robot: Robot, duration: float) -> Controller:
    """The engine's record of ``law`` for a run of ``duration`` seconds of ``robot``."""
    limits = robot.actuators
    values = np.zeros(N_LIMITS)
    values[:] = (limits.brake_torque if law.hinges == "brake" else limits.hinge_torque, limits.hinge_speed,
                 HINGE_KINDS[law.hinges], limits.trolley_acceleration, limits.trolley_speed,
                 limits.trolley_stroke)
    reference = np.zeros((0, len(REFERENCE_COLUMNS))) if law.reference is None else np.ascontiguousarray(law.reference, dtype=float)
    ticks = int(math.ceil(duration / law.period)) + 2
    return Controller(float(law.period), np.ascontiguousarray(law.alphas, dtype=float),
                      np.ascontiguousarray(law.gains, dtype=float), np.ascontiguousarray(law.holding, dtype=float),
                      reference, values, float(law.lag), math.inf if law.hook_after is None else float(law.hook_after),
                      np.array(law.noise, dtype=float), int(law.seed),
                      np.zeros((law.delay + 1, 8)), np.zeros(MEMORY_SIZE), np.zeros((ticks, len(LOG_COLUMNS))),
                      np.zeros(SCRATCH_SIZE))


def actuation_of(controller: Controller, law: SampledLaw) -> Actuation:
    """The log of a run's ``controller`` as an :class:`Actuation`."""
    rows = int(controller.memory[LOGGED])
    log = controller.log[:rows]
    return Actuation(time=log[:, 0].copy(), inputs=log[:, 1:1 + N_INPUT].copy(),
                     trolley=log[:, 1 + N_INPUT:3 + N_INPUT].copy(), hook_torque=log[:, 3 + N_INPUT].copy(), law=law)


# -- controller files ----------------------------------------------------------------
# A designed law as a TOML file (`siro control` writes them, `siro simulate --controller`
# reads them). Angles at the user's boundary are in degrees: the schedule's angles and the
# reference's arm columns; gains stay in SI per radian (N m/rad, N m s/rad, m/s^2 per m...).

#: The reference's columns as the file holds them (degrees for the arm).
FILE_REFERENCE_COLUMNS: tuple[str, ...] = ("t_s", "alpha_deg", "alpha_dot_deg_s", "x_p_m", "x_p_dot_m_s",
                                           "x_p_ddot_m_s2")


def law_to_toml(law: SampledLaw, *, comment: str = "") -> str:
    """The text of a controller file that :func:`load_law` reads back to the same law.

    Parameters
    ----------
    law : SampledLaw
    comment : str, optional
        Lines put at the top as TOML comments (what designed it, for which robot).
    """
    def numbers(values: np.ndarray) -> str:
        return "[" + ", ".join(repr(float(v)) for v in np.ravel(values)) + "]"

    lines = [f"# {text}" if text else "#" for text in comment.splitlines()]
    lines += ["# siro controller: a sampled state-feedback law (siro simulate --controller FILE)",
              f"# gains: rows {', '.join(INPUT_NAMES)}; columns {', '.join(STATE_NAMES)} (SI, per rad)", "",
              "[controller]", f"name = {law.name!r}".replace("'", '"'), f"period = {law.period!r}",
              f'hinges = "{law.hinges}"', f"lag = {law.lag!r}", f"delay = {law.delay}",
              *([] if law.hook_after is None else [f"hook_after = {law.hook_after!r}"]),
              f"noise = {numbers(law.noise)}", f"seed = {law.seed}", "",
              "[schedule]", f"alphas_deg = {numbers(np.degrees(law.alphas))}", f"holding = {numbers(law.holding)}",
              "gains = ["]
    lines += [f"  {numbers(gain)}," for gain in np.asarray(law.gains)]
    lines.append("]")
    if law.reference is not None:
        reference = np.array(law.reference, dtype=float)
        reference[:, 1:3] = np.degrees(reference[:, 1:3])
        lines += ["", "[reference]", f"columns = [{', '.join(repr(c).replace(chr(39), chr(34)) for c in FILE_REFERENCE_COLUMNS)}]",
                  "rows = ["]
        lines += [f"  {numbers(row)}," for row in reference]
        lines.append("]")
    return "\n".join(lines) + "\n"


#: The keys of each table of a controller file.
_FILE_KEYS: dict[str, set[str]] = {
    "controller": {"name", "period", "hinges", "lag", "hook_after", "delay", "noise", "seed"},
    "schedule": {"alphas_deg", "holding", "gains"},
    "reference": {"columns", "rows"},
}


def load_law(path: str | os.PathLike[str]) -> SampledLaw:
    """Read a controller file (:func:`law_to_toml`).

    Raises
    ------
    DescriptionError
        (a ``ValueError``) on an unreadable file or a bad value, one line naming the
        file, the key and the rule.
    """
    data, source = read_description(path, "controller")
    controller, schedule = data.get("controller"), data.get("schedule")
    for name, table in (("controller", controller), ("schedule", schedule)):
        if not isinstance(table, dict):
            raise DescriptionError(f"{source}: [{name}]: missing required section", key=name, source=source)
    for name, table in data.items():
        known = _FILE_KEYS.get(name)
        unknown = sorted(set(table) - known) if known is not None and isinstance(table, dict) else [name]
        if unknown:
            what = f"{name}.{unknown[0]}" if known is not None else name
            allowed = ", ".join(sorted(known)) if known is not None else ", ".join(_FILE_KEYS)
            raise DescriptionError(line(f"{source}: {what}", "given", f"unknown key (the keys are {allowed})"),
                                   key=what, source=source)
    k = len(schedule.get("alphas_deg", []))
    try:
        gains = np.array(schedule.get("gains", []), dtype=float).reshape(k, N_INPUT, N_STATE)
    except (TypeError, ValueError):
        raise DescriptionError(line(f"{source}: schedule.gains", "the table",
                                    f"must be {k} rows of {N_INPUT * N_STATE} numbers"), key="schedule.gains",
                               source=source) from None
    reference = None
    if "reference" in data:
        try:
            reference = np.array(data["reference"].get("rows"), dtype=float)
        except (TypeError, ValueError, AttributeError):
            reference = np.zeros((0, 0))
        if reference.ndim == 2 and reference.shape[1] == len(FILE_REFERENCE_COLUMNS):
            reference[:, 1:3] = np.radians(reference[:, 1:3])
    try:
        return SampledLaw(alphas=np.radians(np.array(schedule.get("alphas_deg"), dtype=float)), gains=gains,
                          holding=np.array(schedule.get("holding"), dtype=float), reference=reference,
                          period=controller.get("period", 0.01), hinges=controller.get("hinges", "motor"),
                          lag=controller.get("lag", 0.0), hook_after=controller.get("hook_after"),
                          delay=controller.get("delay", 0),
                          noise=tuple(controller.get("noise", (0.0, 0.0))), seed=int(controller.get("seed", 0)),
                          name=str(controller.get("name", "sampled law")))
    except (DescriptionError, TypeError, ValueError) as error:
        raise DescriptionError(f"{source}: {error}", key="controller", source=source) from None
