"""The hook lock in the engine: the compound pendulum, a plastic lock that keeps the
locked momentum, and the lock's events."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.description import default_robot, mass_properties
from siro.model.equations import FIXED, RIGID_BODY, mass_and_forcing, structural_basis
from siro.model.parameters import parameter_vector
from siro.simulation import SolverSettings, simulate
from siro.simulation.sampled_law import INPUT_NAMES, STATE_NAMES, SampledLaw

TIGHT = SolverSettings(rtol=1e-12, atol=1e-13)


def _lock_only(after: float = 0.0) -> SampledLaw:
    """No actuator but the hook's lock."""
    return SampledLaw(alphas=np.zeros(1), gains=np.zeros((1, len(INPUT_NAMES), len(STATE_NAMES))),
                      holding=np.zeros(1), hinges="none", hook_after=after)


def _crossings(time: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Times of the upward zero crossings, linearly interpolated."""
    k = np.nonzero((values[:-1] < 0) & (values[1:] >= 0))[0]
    return time[k] - values[k] * (time[k + 1] - time[k]) / (values[k + 1] - values[k])


def test_a_locked_hook_with_fixed_arms_swings_as_the_compound_pendulum():
    """psi = theta and rigid arms: one body about the pivot, omega^2 = g (m_h l + M (l + r)) / I_O."""
    robot = default_robot().replace(**{"platform.cm_depth": 0.4})
    alpha = robot.arms.stop_angle
    theta0 = math.radians(0.2)
    result = simulate(robot, state0=np.array([theta0, theta0, alpha, alpha, 0, 0, 0, 0]), arms="fixed",
                      duration=30.0, sample_rate=2000, wall=False, solver=TIGHT, controller=_lock_only())
    locks = [e for e in result.events if e.kind == "hook_lock"]
    # locked two ticks in, when cable and body have barely begun to turn apart
    assert len(locks) == 1 and 0.0 <= locks[0].energy_lost < 1e-6
    after = result.time > locks[0].time
    assert np.ptp(result["psi"][after] - result["theta"][after]) < 1e-12
    m_h, l, g = robot.cable.hook_mass, robot.cable.length, robot.gravity
    body = mass_properties.body_mass(robot)
    r = mass_properties.hook_to_centre_of_mass(robot, alpha)
    i_pivot = m_h * l**2 + mass_properties.inertia_about_hook(robot, alpha, alpha) + body * (l**2 + 2 * l * r)
    period = 2 * math.pi / math.sqrt(g * (m_h * l + body * (l + r)) / i_pivot)
    measured = np.diff(_crossings(result.time[after], result["theta"][after])).mean()
    assert measured == pytest.approx(period, rel=2e-5)  # small-swing limit at 0.2 deg: 8e-7 away
    energy = result.energy[after]
    assert np.ptp(energy) < 1e-9 * abs(energy).max()


def test_locking_is_plastic_and_keeps_the_locked_momentum():
    """Locked while cable and body turn apart: the impulse is along psi - theta only, so
    J^T M u along the locked direction (e0 + e1) is the same before and after, and the
    energy lost is what the rates say."""
    robot = default_robot()
    alpha = robot.arms.stop_angle
    state = np.array([0.02, -0.03, alpha, alpha, 0.0, 0.0, 0.0, 0.0])
    result = simulate(robot, state0=state, arms="fixed", duration=6.0, sample_rate=200, wall=False,
                      solver=TIGHT, controller=_lock_only(after=0.5))
    lock = next(e for e in result.events if e.kind == "hook_lock")
    before = np.array(list(lock.state_before.values()))
    after = np.array(list(lock.state_after.values()))
    assert after[5] == after[4] and abs(before[5] - before[4]) < 0.05  # the lock waits for a small relative rate
    p = parameter_vector(robot)
    mass, _ = mass_and_forcing(RIGID_BODY, before[:4], before[4:], p)
    basis = structural_basis(FIXED)
    reduced = basis.T @ mass @ basis
    u_before, u_after = before[4:6], after[4:6]
    direction = np.array([1.0, 1.0])
    assert direction @ reduced @ u_after == pytest.approx(direction @ reduced @ u_before, rel=1e-12)
    lost = 0.5 * (u_before @ reduced @ u_before - u_after @ reduced @ u_after)
    assert lock.energy_lost == pytest.approx(lost, rel=1e-9) and lost >= 0.0


def test_the_hook_lets_go_when_a_point_meets_the_wall():
    robot = default_robot()
    result = simulate(robot, theta0=math.radians(6.0), duration=12.0, sample_rate=100, controller=_lock_only())
    kinds = [e.kind for e in result.events]
    if "wall_hit" in kinds and "hook_lock" in kinds and kinds.index("hook_lock") < kinds.index("wall_hit"):
        assert "hook_release" in kinds[:kinds.index("wall_hit")]
    else:
        pytest.skip("this run locks after its first wall contact")
