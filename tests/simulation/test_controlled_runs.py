"""The engine under a sampled controller: against an independent integration of the
actuated model, held still it is the passive engine, and no actuator limit is passed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from siro.control.strategies import STRATEGIES, design
from siro.description import default_robot
from siro.model.actuation import ROBOT_FREE, X_P, accelerations
from siro.model.parameters import parameter_vector
from siro.simulation import SolverSettings, simulate
from siro.simulation.sampled_law import INPUT_NAMES, STATE_NAMES, SampledLaw

THETA0 = math.radians(2.5)
TIGHT = SolverSettings(rtol=1e-11, atol=1e-12)


@pytest.fixture(scope="module")
def robot():
    return default_robot()


def _replay(robot, result, t_end: float, free: np.ndarray) -> np.ndarray:
    """The actuated model's six coordinates (siro.model.actuation: its own generated
    equations, the hanging point a coordinate) integrated by SciPy under the inputs
    the engine's controller logged, tick by tick, the coordinates not ``free`` held still;
    the state at ``t_end``."""
    p = parameter_vector(robot)
    actuation = result.actuation
    y = np.concatenate([result.states[0, :4], [0.0, robot.cable.length], result.states[0, 4:], [0.0, 0.0]])
    ticks = actuation.time
    for k in range(np.searchsorted(ticks, t_end)):
        tau, trolley = actuation.inputs[k, :2], actuation.inputs[k, 2]
        prescribed = np.zeros(6)
        prescribed[X_P] = trolley

        def rates(_t, state, tau=tau, prescribed=prescribed):
            qdd, _ = accelerations(state[:6], state[6:], free, prescribed, tau, p)
            return np.concatenate([state[6:], qdd])

        end = min(ticks[k + 1], t_end) if k + 1 < ticks.size else t_end
        y = solve_ivp(rates, (ticks[k], end), y, method="DOP853", rtol=1e-12, atol=1e-13).y[:, -1]
    return y


@pytest.mark.parametrize("strategy, arms", [("combined", "independent"), ("trolley-energy", "fixed")])
def test_a_controlled_run_is_the_actuated_model_under_the_logged_inputs(robot, strategy, arms):
    """Before the first stop hit, the engine's motion (reduced passive equations plus the
    drives' generalised forces) is the actuated model's under the same held inputs."""
    law = design(robot, strategy)
    result = simulate(robot, theta0=THETA0, duration=2.0, sample_rate=100, controller=law, wall=False, solver=TIGHT,
                      arms=arms, alpha0=robot.arms.stop_angle if arms == "fixed" else None)
    assert not result.events, "the window must end before the first event"
    assert np.abs(result.actuation.inputs).max() > 0.5  # the actuators act
    free = ROBOT_FREE if arms == "independent" else np.array([True, True, False, False, False, False])
    replayed = _replay(robot, result, 2.0, free)
    np.testing.assert_allclose(result.states[-1, :4], replayed[:4], atol=1e-8)
    np.testing.assert_allclose(result.states[-1, 4:], replayed[6:10], atol=1e-7)
    # the hanging point the controller integrated is the replay's coordinate
    last = result.actuation
    x_p_end = last["x_p"][-1] + last["x_p_dot"][-1] * (2.0 - last.time[-1]) + 0.5 * last["x_p_ddot"][-1] * (
        2.0 - last.time[-1]) ** 2
    assert x_p_end == pytest.approx(replayed[X_P], abs=1e-9)


def test_a_controller_that_does_nothing_leaves_the_passive_run(robot):
    """Zero gains and no feedforward: every step is cut at the ticks, the motion is the same."""
    idle = SampledLaw(alphas=np.zeros(1), gains=np.zeros((1, len(INPUT_NAMES), len(STATE_NAMES))),
                      holding=np.zeros(1), hinges="none")
    passive = simulate(robot, theta0=THETA0, duration=5.0, sample_rate=100, wall=False, solver=TIGHT)
    idled = simulate(robot, theta0=THETA0, duration=5.0, sample_rate=100, wall=False, solver=TIGHT, controller=idle)
    np.testing.assert_allclose(idled.states, passive.states, atol=1e-7)
    assert [e.kind for e in idled.events] == [e.kind for e in passive.events]
    assert np.all(idled.actuation.inputs == 0.0)
    assert idled.actuation.time.size == 501


@pytest.mark.parametrize("strategy", sorted(set(STRATEGIES) - {"passive"}))
def test_no_strategy_passes_an_actuator_limit(robot, strategy):
    """Checked on the logged inputs of a whole run in the silo: torque, the hanging
    point's acceleration, speed and stroke."""
    limits = robot.actuators
    result = simulate(robot, theta0=THETA0, duration=20.0, sample_rate=100,
                      controller=design(robot, strategy))
    log = result.actuation
    torque = limits.brake_torque if STRATEGIES[strategy].hinges == "brake" else limits.hinge_torque
    assert np.abs(log.inputs[:, :2]).max() <= torque * (1 + 1e-12)
    assert np.abs(log["x_p_ddot"]).max() <= limits.trolley_acceleration * (1 + 1e-12)
    assert np.abs(log["x_p_dot"]).max() <= limits.trolley_speed * (1 + 1e-9)
    assert np.abs(log["x_p"]).max() <= limits.trolley_stroke * (1 + 1e-9)


def test_a_brake_only_resists(robot):
    """Brake torque times the arm's rate at the tick is never positive."""
    result = simulate(robot, theta0=THETA0, duration=8.0, sample_rate=100, wall=False,
                      controller=design(robot, "brake-opening"))
    log = result.actuation
    rates = np.array([np.interp(log.time, result.time, result.states[:, 6 + arm]) for arm in range(2)]).T
    assert np.all(log.inputs[:, :2] * rates <= 1e-9)
    assert np.abs(log.inputs[:, :2]).max() > 10.0


def test_the_paper_model_refuses_a_controller(robot):
    with pytest.raises(ValueError, match="model = 'paper'"):
        simulate(robot, arms="symmetric", model="paper", controller=design(robot, "driven-opening"))


@pytest.mark.parametrize("strategy", ["driven-opening", "shaped-opening", "brake-opening", "combined"])
def test_a_driven_opening_reaches_the_stop_slowly_and_within_the_motors_speed(robot, strategy):
    """The passive arms hit the shoulder at about 6 rad/s; a planned opening arrives below
    0.5 rad/s, and while a drive acts an arm stays within the motor's speed (a tick late
    at most: gravity's acceleration over one period)."""
    result = simulate(robot, theta0=THETA0, duration=12.0, sample_rate=1000, controller=design(robot, strategy))
    hits = [e for e in result.events if e.kind == "stop_hit" and e.stop == "shoulder"]
    assert {e.arm for e in hits} == {1, 2}
    first = {arm: next(e for e in hits if e.arm == arm) for arm in (1, 2)}
    for arm, hit in first.items():
        assert abs(hit.state_before[f"alpha{arm}_dot"]) < 0.5
    opening = result.time < min(hit.time for hit in first.values())
    slack = robot.gravity / (robot.arms.length / 2) * result.actuation.law.period  # an arm falling freely, one tick
    assert np.abs(result.states[opening, 6:8]).max() <= robot.actuators.hinge_speed + slack
    passive = simulate(robot, theta0=THETA0, duration=3.0, sample_rate=100)
    passive_hit = next(e for e in passive.events if e.kind == "stop_hit" and e.stop == "shoulder")
    assert abs(passive_hit.state_before[f"alpha{passive_hit.arm}_dot"]) > 3.0


def test_a_controlled_runs_netcdf_holds_what_the_actuators_applied(robot, tmp_path):
    import xarray as xr

    from siro.simulation.io import write_result

    result = simulate(robot, theta0=THETA0, duration=2.0, sample_rate=100, controller=design(robot, "combined"))
    write_result(result, tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as stored:
        np.testing.assert_array_equal(stored["tick"].values, result.actuation.time)
        for name in ("tau1", "tau2", "x_p_ddot", "x_p", "x_p_dot"):
            np.testing.assert_array_equal(stored[name].values, result.actuation[name])
        assert stored["tau1"].attrs["units"] == "N m"
