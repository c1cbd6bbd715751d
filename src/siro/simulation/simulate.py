"""The Python entry point for one simulation: :func:`simulate`."""

from __future__ import annotations

import inspect
import math
from typing import Any, NamedTuple

import numpy as np

from siro.description import Robot
from siro.description.errors import require
from siro.model.equations import ARM_MODES, INDEPENDENT, MODEL_IDS, PAPER_EQ6, SYMMETRIC
from siro.model.parameters import parameter_vector
from siro.simulation import hybrid
from siro.simulation.engine.records import (
    ContactLaw,
    EngineSettings,
    System,
    new_system,
)
from siro.simulation.result import Event, InitialConditions, SimulationResult, energies
from siro.simulation.settings import SolverSettings, check_between_stops, check_initial


class EngineInputs(NamedTuple):
    """What the compiled engine integrates, besides the initial state and the times."""

    system: System
    settings: EngineSettings


class SimulationError(RuntimeError):
    """The integrator could not finish (the partial result is attached)."""

    def __init__(self, message: str, result: SimulationResult) -> None:
        super().__init__(message)
        self.result = result


def sample_times(duration: float, sample_rate: float) -> np.ndarray:
    """Output times ``k / sample_rate`` for ``k = 0 .. floor(duration * rate)``, s."""
    count = int(math.floor(duration * sample_rate * (1 + 1e-12))) + 1
    return np.arange(count) / sample_rate


def engine_inputs(robot: Robot, *, arms: str, model: str, solver: SolverSettings) -> EngineInputs:
    """The compiled engine's records of a run: the system and the integrator settings.

    One place packs a description into the engine's records, for :func:`simulate`, the
    batch engine and anything else that drives the engine directly.
    """
    contact = robot.contact
    law = ContactLaw(contact.model == "compliant", float(contact.restitution), float(contact.stiffness),
                     float(contact.exponent), float(contact.damping), float(solver.lock_velocity))
    stops = np.array([robot.arms.stop_angle, robot.arms.fold_angle], dtype=np.float64)
    system = new_system(MODEL_IDS[model], ARM_MODES[arms], parameter_vector(robot), stops, law)
    settings = EngineSettings(float(solver.rtol), float(solver.atol), float(solver.first_step),
                              float(solver.max_step), int(solver.max_steps), int(solver.event_capacity))
    return EngineInputs(system, settings)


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
    bound = inspect.signature(simulate).bind(robot, **arguments)
    bound.apply_defaults()
    run = bound.arguments
    theta0, psi0, theta_rate0, psi_rate0 = run["theta0"], run["psi0"], run["theta_rate0"], run["psi_rate0"]
    alpha0, state0, arms, model = run["alpha0"], run["state0"], run["arms"], run["model"]
    duration, sample_rate, solver = run["duration"], run["sample_rate"], run["solver"]
    require(arms in ARM_MODES, "arms", arms, f"must be one of {sorted(ARM_MODES)}")
    require(model in MODEL_IDS, "model", model, f"must be one of {sorted(MODEL_IDS)}")
    require(not (MODEL_IDS[model] == PAPER_EQ6 and ARM_MODES[arms] == INDEPENDENT), "arms", arms,
            "the paper's model has symmetric arms: use 'symmetric' or 'fixed'")
    check_initial(theta0=theta0, psi0=psi0, theta_rate0=theta_rate0, psi_rate0=psi_rate0,
                  duration=duration, sample_rate=sample_rate)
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
    return y0, sample_times(duration, sample_rate), engine_inputs(robot, arms=arms, model=model, solver=solver)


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

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        On an invalid option, naming it with its value and the rule.
    SimulationError
        When the integrator stops early; ``error.result`` holds what was computed.
    """
    y0, times, inputs = prepare_run(
        robot, theta0=theta0, psi0=psi0, theta_rate0=theta_rate0, psi_rate0=psi_rate0, alpha0=alpha0,
        state0=state0, arms=arms, model=model, duration=duration, sample_rate=sample_rate, solver=solver)
    initial = InitialConditions.from_state(y0)
    samples, written, records, n_events, status, statistics = hybrid.integrate(
        y0, times, float(duration), *inputs)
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
    )
    if status != hybrid.OK:
        raise SimulationError(
            f"integration stopped at t = {result.time[-1] if written else 0.0:.6g} s: "
            f"{hybrid.STATUS_MESSAGES[int(status)]}", result)
    return result
