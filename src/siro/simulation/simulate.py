"""The Python entry point for one simulation: :func:`simulate`."""

from __future__ import annotations

import functools
import inspect
import math
import warnings
from typing import Any, NamedTuple

import numpy as np

from siro.description import Robot
from siro.description.errors import DescriptionError, line, require
from siro.description.silo import Silo, default_silo
from siro.model.contact_points import POINT_NAMES, contact_positions
from siro.model.equations import (
    ARM_MODES,
    FIXED,
    INDEPENDENT,
    MODEL_IDS,
    PAPER_EQ6,
    SYMMETRIC,
)
from siro.model.parameters import parameter_vector
from siro.simulation import hybrid
from siro.simulation.diagnosis import stop_message
from siro.simulation.engine.records import (
    OK,
    ContactLaw,
    EngineSettings,
    System,
    WallLaw,
    new_system,
    no_wall,
)
from siro.simulation.result import Event, InitialConditions, SimulationResult, energies
from siro.simulation.sampled_law import SampledLaw, actuation_of, engine_controller
from siro.simulation.settings import (
    WALL_TIME,
    SolverSettings,
    check_between_stops,
    check_initial,
)

#: Most output samples a run may ask for (``duration * sample_rate``): 50 million rows
#: of 8 states are 3.2 GB, so a mistyped duration or rate is refused before allocating.
MAX_SAMPLES = 50_000_000
#: Most event records a run may ask for (``solver.event_capacity``): 144 bytes each.
MAX_EVENTS = 10_000_000
#: How far past a compliant stop an arm may go, rad (10 deg), before
#: :class:`PenetrationWarning` says that the contact is too soft to hold it.
PENETRATION_LIMIT = math.radians(10.0)


class SiroWarning(UserWarning):
    """A run that finished, but whose result the user should not trust as it is."""


class PenetrationWarning(SiroWarning):
    """An arm went further past a compliant stop than :data:`PENETRATION_LIMIT`."""


class EngineInputs(NamedTuple):
    """What the compiled engine integrates, besides the initial state and the times."""

    system: System
    settings: EngineSettings


class SimulationError(RuntimeError):
    """The integrator could not finish (the partial result is attached)."""

    def __init__(self, message: str, result: SimulationResult) -> None:
        super().__init__(message)
        self.result = result

    def __reduce__(self) -> tuple[type, tuple[str, SimulationResult]]:
        # an exception pickles as its class and ``args`` (the message alone), which
        # this ``__init__`` cannot take back: a worker process's error would not
        # reach its parent
        return type(self), (str(self), self.result)


def check_sizes(duration: float, sample_rate: float) -> None:
    """Refuse a run of more than :data:`MAX_SAMPLES` samples, before anything is allocated.

    Shared by every engine that samples at ``sample_rate`` (the hybrid one, MuJoCo's).

    Raises
    ------
    DescriptionError
        (a ``ValueError``) ``duration * sample_rate = D s * R Hz = N samples: must be
        at most 50,000,000 (shorten the run or lower the sample rate)``.
    """
    samples = duration * sample_rate
    if not samples <= MAX_SAMPLES:
        shown = f"{duration:g} s * {sample_rate:g} Hz = {samples:.3g} samples"
        raise DescriptionError(line("duration * sample_rate", shown, f"must be at most {MAX_SAMPLES:,} "
                                    "(shorten the run or lower the sample rate)"), key="duration")


def sample_times(duration: float, sample_rate: float) -> np.ndarray:
    """Output times ``k / sample_rate`` for ``k = 0 .. floor(duration * rate)``, s."""
    count = int(math.floor(duration * sample_rate * (1 + 1e-12))) + 1
    return np.arange(count) / sample_rate


def wall_law(silo: Silo | None, solver: SolverSettings) -> WallLaw:
    """The engine's record of the silo wall in the swing plane; ``None``: free space."""
    if silo is None:
        return no_wall()
    right, left = silo.wall_distances()
    wall = silo.wall
    return WallLaw(True, float(right), float(left), float(silo.cylinder.wall_friction), float(wall.restitution),
                   float(wall.stiffness), float(wall.exponent), float(wall.damping), float(solver.rest_speed),
                   float(solver.slip_speed))


def engine_inputs(robot: Robot, *, arms: str, model: str, solver: SolverSettings,
                  silo: Silo | None = None) -> EngineInputs:
    """The compiled engine's records of a run: the system and the integrator settings.

    One place packs a description into the engine's records, for :func:`simulate`, the
    batch engine and anything else that drives the engine directly; ``silo`` is the
    silo whose wall the robot meets, ``None`` for free space.
    """
    contact = robot.contact
    law = ContactLaw(contact.model == "compliant", float(contact.restitution), float(contact.stiffness),
                     float(contact.exponent), float(contact.damping), float(solver.lock_velocity))
    stops = np.array([robot.arms.stop_angle, robot.arms.fold_angle], dtype=np.float64)
    system = new_system(MODEL_IDS[model], ARM_MODES[arms], parameter_vector(robot), stops, law,
                        wall_law(silo, solver))
    settings = EngineSettings(float(solver.rtol), float(solver.atol), float(solver.first_step),
                              float(solver.max_step), int(solver.max_steps), int(solver.event_capacity))
    return EngineInputs(system, settings)


@functools.cache
def _defaults() -> dict[str, Any]:
    """:func:`simulate`'s keyword arguments and their defaults, read from its signature once
    (binding the signature at each run cost 8 us of a 0.4 ms run)."""
    return {name: parameter.default for name, parameter in inspect.signature(simulate).parameters.items()
            if parameter.kind is inspect.Parameter.KEYWORD_ONLY}


def prepare_run(robot: Robot, **arguments: Any) -> tuple[np.ndarray, np.ndarray, EngineInputs]:
    """Validate the arguments of a run and pack them for the compiled engine.

    The arguments are the keyword arguments of :func:`simulate`, with its defaults
    (declared there, once); :func:`simulate` calls this first, and so does the batch
    engine (:mod:`siro.simulation.batch`), so both accept and reject the same runs.

    Returns
    -------
    y0 : ndarray, shape (8,)
        Initial state, rad and rad/s.
    times : ndarray, shape (n,)
        Sample times, s (:func:`sample_times`).
    inputs : EngineInputs
        :func:`engine_inputs`.

    Raises
    ------
    ValueError
        On an invalid argument, naming it with its value and the rule.
    """
    # an unknown keyword is a TypeError, as for simulate itself
    unknown = arguments.keys() - _defaults().keys()
    if unknown:
        raise TypeError(f"prepare_run() got an unexpected keyword argument {min(unknown)!r}")
    run = {**_defaults(), **arguments}
    theta0, psi0, theta_rate0, psi_rate0 = run["theta0"], run["psi0"], run["theta_rate0"], run["psi_rate0"]
    alpha0, state0, arms, model = run["alpha0"], run["state0"], run["arms"], run["model"]
    duration, sample_rate, solver, wall_time = run["duration"], run["sample_rate"], run["solver"], run["wall_time"]
    require(isinstance(run["wall"], bool), "wall", run["wall"], "must be true or false")
    require(run["silo"] is None or isinstance(run["silo"], Silo), "silo", run["silo"],
            "must be a Silo (siro.load_silo(path)) or None for the default silo")
    require(run["silo"] is None or run["wall"], "silo", "a Silo",
            "wall=False runs in free space, without a silo: give one or the other")
    silo = (run["silo"] or default_silo()) if run["wall"] else None
    require(arms in ARM_MODES, "arms", arms, f"must be one of {sorted(ARM_MODES)}")
    require(model in MODEL_IDS, "model", model, f"must be one of {sorted(MODEL_IDS)}")
    require(not (MODEL_IDS[model] == PAPER_EQ6 and ARM_MODES[arms] == INDEPENDENT), "arms", arms,
            "the paper's model has symmetric arms: use 'symmetric' or 'fixed'")
    require(run["controller"] is None or isinstance(run["controller"], SampledLaw), "controller",
            run["controller"], "must be a SampledLaw (siro.control designs them) or None")
    require(run["controller"] is None or MODEL_IDS[model] != PAPER_EQ6, "model", model,
            "a controlled run needs the rigid-body model (the paper's has no actuators)")
    check_initial(theta0=theta0, psi0=psi0, theta_rate0=theta_rate0, psi_rate0=psi_rate0,
                  duration=duration, sample_rate=sample_rate)
    check_sizes(duration, sample_rate)
    require(solver.event_capacity <= MAX_EVENTS, "solver.event_capacity", solver.event_capacity,
            f"must be at most {MAX_EVENTS:,}")
    seconds = isinstance(wall_time, int | float) and not isinstance(wall_time, bool) and wall_time > 0
    require(wall_time is None or seconds, "wall_time", wall_time, "must be a positive number of seconds or None")
    fold, stop = robot.arms.fold_angle, robot.arms.stop_angle
    alpha_start = robot.arms.release_angle if alpha0 is None else float(alpha0)
    check_between_stops("alpha0", alpha_start, fold, stop)

    if state0 is None:
        y0 = np.array([theta0, psi0, alpha_start, alpha_start, theta_rate0, psi_rate0, 0.0, 0.0])
    else:
        y0 = np.array(state0, dtype=np.float64)
        require(y0.shape == (8,) and bool(np.all(np.isfinite(y0))), "state0", state0,
                "must be 8 finite numbers (theta, psi, alpha1, alpha2 and their rates)")
        for name, value in (("state0 alpha1", y0[2]), ("state0 alpha2", y0[3])):
            check_between_stops(name, float(value), fold, stop)
        symmetric_ok = ARM_MODES[arms] != SYMMETRIC or (y0[2] == y0[3] and y0[6] == y0[7])
        require(bool(symmetric_ok), "state0", state0, "symmetric arms need equal angles and rates")
        fixed_ok = ARM_MODES[arms] != FIXED or (y0[6] == 0.0 and y0[7] == 0.0)
        require(bool(fixed_ok), "state0", state0, "fixed arms need zero arm rates")
    inputs = engine_inputs(robot, arms=arms, model=model, solver=solver, silo=silo)
    if silo is not None:
        check_inside(y0, inputs.system)
    return y0, sample_times(duration, sample_rate), inputs


def check_inside(y0: np.ndarray, system: System) -> None:
    """Require every contact point of the initial state inside the silo.

    Raises
    ------
    DescriptionError
        (a ``ValueError``) ``initial state = tip1 at x = 2.1 m: must lie between the
        walls at x = -2 and 2 m (a wider silo, or a smaller initial swing)``.
    """
    wall = system.wall
    for name, (x, _) in zip(POINT_NAMES, contact_positions(y0[:4], system.p)):
        if not -wall.left <= x <= wall.right:
            raise DescriptionError(line("initial state", f"{name} at x = {x:.6g} m",
                                        f"must lie between the walls at x = {-wall.left:g} and {wall.right:g} m "
                                        "(a wider silo, or a smaller initial swing)"), key="theta0")


def simulate(
    robot: Robot,
    *,
    theta0: float = 0.0,
    psi0: float = 0.0,
    theta_rate0: float = 0.0,
    psi_rate0: float = 0.0,
    alpha0: float | None = None,
    state0: np.ndarray | None = None,
    arms: str = "independent",
    model: str = "rigid-body",
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    solver: SolverSettings = SolverSettings(),
    wall_time: float | None = WALL_TIME,
    silo: Silo | None = None,
    wall: bool = True,
    controller: SampledLaw | None = None,
) -> SimulationResult:
    """Simulate the unfolding robot from rest of the arms.

    Parameters
    ----------
    robot : Robot
        The robot description.
    theta0, psi0 : float
        Initial cable angle and body tilt, rad (counter-clockwise from the downward
        vertical).
    theta_rate0, psi_rate0 : float
        Their initial rates, rad/s. The arms start at rest.
    alpha0 : float, optional
        Initial opening angle of both arms, rad; defaults to the release angle. It
        must lie between the fold and stop angles.
    state0 : ndarray, shape (8,), optional
        A full initial state ``(theta, psi, alpha1, alpha2, rates)`` (rad, rad/s) that
        replaces all the above, e.g. to continue from a state of an earlier run. An arm
        at rest on a stop starts locked there if the stop presses on it.
    arms : {"independent", "symmetric", "fixed"}
        Arm kinematics: each arm free, ``alpha1 = alpha2``, or both held at ``alpha0``.
    model : {"rigid-body", "paper"}
        The rigid-body model, or the paper's eq. (6) as printed (symmetric or fixed
        arms only).
    duration : float
        Simulated time, s.
    sample_rate : float
        Output rate, Hz; rows are at exact multiples of ``1 / sample_rate``.
    solver : SolverSettings
        Integrator settings.
    wall_time : float or None
        Wall-clock seconds the integration may take (:data:`WALL_TIME` by default);
        ``None``: no limit. A robot too stiff to integrate stops there, with a
        message that names the key most likely at fault.
    silo : Silo, optional
        The silo the robot hangs in; ``None``: the built-in default silo. Its wall
        is the two lines of the swing plane at ``radius -+ lifting_arm.pivot_offset``
        from the cable pivot, met by the hook, the hinges and the arm tips with the
        robot's ``contact.model`` (the silo's ``[wall]`` section gives the law).
    wall : bool
        ``False``: free space, no wall at all (the motion of a robot in an
        unbounded silo).
    controller : SampledLaw, optional
        A sampled controller driving the hinge motors (or brakes) and the hanging
        point (:mod:`siro.control` designs them); ``None``: the passive robot. The
        rigid-body model only. What the actuators applied is ``result.actuation``.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        On an invalid option, naming it with its value and the rule, and on a run
        of more than :data:`MAX_SAMPLES` samples (before allocating them).
    SimulationError
        When the integrator stops early (its step or wall-time budget spent, ...);
        ``error.result`` holds what was computed.
    KeyboardInterrupt
        On Ctrl-C, within a step of the integration.

    Warns
    -----
    PenetrationWarning
        When an arm goes more than :data:`PENETRATION_LIMIT` past a compliant stop.
    """
    y0, times, inputs = prepare_run(
        robot, theta0=theta0, psi0=psi0, theta_rate0=theta_rate0, psi_rate0=psi_rate0, alpha0=alpha0,
        state0=state0, arms=arms, model=model, duration=duration, sample_rate=sample_rate, solver=solver,
        wall_time=wall_time, silo=silo, wall=wall, controller=controller)
    initial = InitialConditions.from_state(y0)
    engine_law = None if controller is None else engine_controller(controller, robot, float(duration))
    samples, written, records, n_events, status, statistics = hybrid.integrate(
        y0, times, float(duration), *inputs, wall_time=wall_time, controller=engine_law)
    states = samples[:written]
    result = SimulationResult(
        time=times[:written],
        states=states,
        energy=energies(inputs.system.model, states, inputs.system.p),
        events=Event.from_records(records, n_events),
        robot=robot,
        initial=initial,
        arms=arms,
        model=model,
        solver=solver,
        statistics={"accepted_steps": int(statistics[0]), "rejected_steps": int(statistics[1]),
                    "rhs_evaluations": int(statistics[2])},
        sample_rate=sample_rate,
        duration=duration,
        silo=(silo or default_silo()) if wall else None,
        actuation=None if engine_law is None else actuation_of(engine_law, controller),
    )
    if status != OK:
        last = states[-1] if written else y0
        raise SimulationError(stop_message(int(status), float(result.time[-1]) if written else 0.0, inputs.system,
                                           last, wall_time), result)
    if robot.contact.model == "compliant":
        warn_penetration(states, robot)
    return result


def warn_penetration(states: np.ndarray, robot: Robot) -> None:
    """Warn (:class:`PenetrationWarning`) if an arm went past a stop by more than :data:`PENETRATION_LIMIT`.

    Parameters
    ----------
    states : ndarray, shape (n, 8)
        The sampled states of a run with compliant contact.
    robot : Robot
    """
    if states.shape[0] == 0:
        return
    alpha = states[:, 2:4]
    depth = np.maximum(alpha - robot.arms.stop_angle, robot.arms.fold_angle - alpha)
    deepest = float(np.max(depth))
    if deepest > PENETRATION_LIMIT:
        warnings.warn(
            f"contact.stiffness = {robot.contact.stiffness:g}: an arm went {math.degrees(deepest):.3g} deg past a "
            f"stop (more than {math.degrees(PENETRATION_LIMIT):g} deg): the compliant contact is too soft to hold "
            "it", PenetrationWarning, stacklevel=3)
