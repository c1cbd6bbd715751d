"""Physics of the hybrid simulation: conservation, impacts, stops, symmetry, convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from siro.description import default_robot
from siro.model.equations import (
    INDEPENDENT,
    RIGID_BODY,
    constrained_accelerations,
    mass_and_forcing,
    structural_basis,
)
from siro.model.parameters import parameter_vector
from siro.simulation import SolverSettings, simulate
from siro.simulation.result import STATE_NAMES

DEG = math.pi / 180


def state_vector(state: dict[str, float]) -> np.ndarray:
    return np.array([state[name] for name in STATE_NAMES])


@pytest.fixture(scope="module")
def swing_run():
    """The paper's Fig. 5 case: theta0 = 2.5 deg, rigid plastic stops."""
    return simulate(default_robot(), theta0=2.5 * DEG, duration=6.0)


def test_energy_is_conserved_between_events(swing_run):
    times = [0.0] + [e.time for e in swing_run.events] + [swing_run.duration]
    scale = abs(swing_run.energy[0])
    checked = 0
    for start, end in zip(times[:-1], times[1:]):
        inside = (swing_run.time > start) & (swing_run.time < end)
        if inside.sum() > 10:
            assert np.ptp(swing_run.energy[inside]) < 1e-10 * scale
            checked += 1
    assert checked >= 3


def test_plastic_impacts_lose_energy_and_report_it(swing_run):
    hits = [e for e in swing_run.events if e.kind == "stop_hit"]
    assert len(hits) >= 3
    p = parameter_vector(swing_run.robot)
    from siro.model.equations import total_energy

    for event in hits:
        before, after = state_vector(event.state_before), state_vector(event.state_after)
        lost = total_energy(RIGID_BODY, before[:4], before[4:], p) - total_energy(RIGID_BODY, after[:4], after[4:], p)
        assert event.energy_lost == pytest.approx(lost, rel=1e-9, abs=1e-9)
        assert event.energy_lost > 0


def test_arms_never_pass_through_either_stop(swing_run):
    arms = swing_run.robot.arms
    for name in ("alpha1", "alpha2"):
        assert swing_run[name].max() <= arms.stop_angle + 1e-12
        assert swing_run[name].min() >= arms.fold_angle - 1e-12


def test_the_swing_tips_an_arm_back_onto_the_body(swing_run):
    body_hits = [e for e in swing_run.events if e.kind == "stop_hit" and e.stop == "body"]
    assert body_hits, "theta0 = 2.5 deg should tip one arm back against the body"


def _locked_intervals(result, arm):
    intervals, start = [], None
    for event in result.events:
        if not event.involves(arm):
            continue
        if event.kind == "lock":
            start = (event.time, event.stop)
        elif event.kind == "unlock" and start is not None:
            intervals.append((*start, event.time))
            start = None
    if start is not None:
        intervals.append((*start, result.time[-1]))
    return intervals


def test_stop_force_keeps_its_sign_while_locked(swing_run):
    p = parameter_vector(swing_run.robot)
    basis = structural_basis(INDEPENDENT)
    checked = 0
    for arm in (1, 2):
        for start, stop, end in _locked_intervals(swing_run, arm):
            rows = np.nonzero((swing_run.time > start) & (swing_run.time < end))[0]
            for row in rows[:: max(1, rows.size // 200)]:
                y = swing_run.states[row]
                locked = [other for other in (1, 2) if any(s < swing_run.time[row] < e
                                                             for s, _, e in _locked_intervals(swing_run, other))]
                active = np.array([True, True, 1 not in locked, 2 not in locked])
                mass, forcing = mass_and_forcing(RIGID_BODY, y[:4], y[4:], p)
                _, residual = constrained_accelerations(mass, forcing, basis, active, np.zeros(4))
                force = residual[1 + arm]
                assert (force <= 1e-9) if stop == "shoulder" else (force >= -1e-9)
                checked += 1
    assert checked > 100


def test_opening_time_equals_the_quadrature_of_the_arm_equation():
    """With theta = psi = 0 the body stays still and each arm is a physical pendulum.

    I_hinge alpha'' = m g (L/2) sin(alpha), so the time from release to the shoulder is
    the integral of d alpha / sqrt(2 m g (L/2) (cos alpha0 - cos alpha) / I_hinge).
    """
    robot = default_robot()
    arms = robot.arms
    i_hinge = arms.inertia + arms.mass * (arms.length / 2) ** 2
    k = 2 * arms.mass * robot.gravity * (arms.length / 2) / i_hinge
    alpha0 = arms.release_angle
    # alpha = alpha0 + u^2 removes the inverse-square-root singularity at the release
    integrand = lambda u: 2 * u / math.sqrt(k * (math.cos(alpha0) - math.cos(alpha0 + u * u)))
    expected, _ = quad(integrand, 0.0, math.sqrt(arms.stop_angle - alpha0), epsabs=0, epsrel=1e-11, limit=200)
    result = simulate(robot, duration=expected + 0.1, solver=SolverSettings(rtol=1e-12, atol=1e-14))
    openings = result.opening_times()
    assert openings[1] == pytest.approx(expected, rel=1e-9)
    assert openings[2] == pytest.approx(expected, rel=1e-9)
    assert np.abs(result["theta"]).max() < 1e-9 and np.abs(result["psi"]).max() < 1e-9


def _independent_velocity_components(event, robot):
    """Generalised momenta M q' before and after an impact of one arm."""
    p = parameter_vector(robot)
    before, after = state_vector(event.state_before), state_vector(event.state_after)
    mass_before, _ = mass_and_forcing(RIGID_BODY, before[:4], before[4:], p)
    mass_after, _ = mass_and_forcing(RIGID_BODY, after[:4], after[4:], p)
    return mass_before @ before[4:], mass_after @ after[4:], before, after


@pytest.mark.parametrize("restitution", [0.0, 0.5, 1.0])
def test_impact_conserves_momentum_in_the_unconstrained_directions(restitution):
    robot = default_robot().replace(**{"contact.restitution": restitution})
    result = simulate(robot, theta0=2.5 * DEG, duration=0.5)
    first = next(e for e in result.events if e.kind == "stop_hit")
    assert first.arm == 2 and first.stop == "body"  # arm 1 is free then
    momentum_before, momentum_after, before, after = _independent_velocity_components(first, robot)
    free = [0, 1, 2]  # theta, psi, alpha1: the impulse acts along alpha2 only
    np.testing.assert_allclose(momentum_after[free], momentum_before[free], rtol=1e-10, atol=1e-12)
    assert after[7] == pytest.approx(-restitution * before[7], rel=1e-10, abs=1e-14)
    if restitution == 1.0:
        assert abs(first.energy_lost) < 1e-10 * abs(result.energy[0])
    else:
        assert first.energy_lost > 0


def test_elastic_stops_conserve_energy_over_many_bounces():
    robot = default_robot().replace(**{"contact.restitution": 1.0})
    result = simulate(robot, theta0=1.0 * DEG, duration=3.0)
    hits = [e for e in result.events if e.kind == "stop_hit"]
    assert len(hits) >= 4
    assert np.ptp(result.energy) < 1e-9 * abs(result.energy[0])


def test_bouncing_arms_come_to_rest_on_the_shoulder_in_finitely_many_events():
    robot = default_robot().replace(**{"contact.restitution": 0.6})
    result = simulate(robot, duration=4.0)
    assert len(result.events) < 200
    for arm in (1, 2):
        last = [e for e in result.events if e.involves(arm)][-1]
        assert last.kind == "lock" and last.stop == "shoulder"
    assert result["alpha1"][-1] == robot.arms.stop_angle


def test_mirror_symmetry_swaps_the_arms():
    robot = default_robot()
    right = simulate(robot, theta0=2.0 * DEG, psi0=1.0 * DEG, duration=4.0)
    left = simulate(robot, theta0=-2.0 * DEG, psi0=-1.0 * DEG, duration=4.0)
    mirror = np.array([-1, -1, 1, 1, -1, -1, 1, 1]) * right.states[:, [0, 1, 3, 2, 4, 5, 7, 6]]
    np.testing.assert_allclose(left.states, mirror, atol=1e-7)
    assert [(e.kind, e.arm) for e in left.events] == [(e.kind, {1: 2, 2: 1}.get(e.arm, e.arm)) for e in right.events]


def test_results_converge_as_rtol_shrinks():
    robot = default_robot()

    def final_state(rtol):
        return simulate(robot, theta0=2.5 * DEG, duration=3.0,
                        solver=SolverSettings(rtol=rtol, atol=rtol * 1e-2, max_step=1.0)).states[-1]

    reference = final_state(1e-13)
    errors = [np.abs(final_state(rtol) - reference).max() for rtol in (1e-6, 1e-8, 1e-10)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-6


def test_symmetric_arms_stay_equal_and_match_independent_arms_without_swing():
    robot = default_robot()
    symmetric = simulate(robot, theta0=2.5 * DEG, arms="symmetric", duration=3.0)
    assert np.array_equal(symmetric["alpha1"], symmetric["alpha2"])
    calm_symmetric = simulate(robot, arms="symmetric", duration=2.0)
    calm_independent = simulate(robot, arms="independent", duration=2.0)
    np.testing.assert_allclose(calm_symmetric.states, calm_independent.states, atol=1e-9)


def test_fixed_arms_stay_at_alpha0_and_conserve_energy():
    robot = default_robot()
    result = simulate(robot, theta0=2.5 * DEG, arms="fixed", alpha0=100 * DEG, duration=5.0, wall=False)
    assert np.all(result["alpha1"] == 100 * DEG) and np.all(result["alpha2"] == 100 * DEG)
    assert not result.events
    assert np.ptp(result.energy) < 1e-10 * abs(result.energy[0])


def test_damping_only_removes_energy():
    robot = default_robot().replace(**{"damping.pivot": 2.0, "damping.hook": 5.0, "damping.arms": 1.0})
    result = simulate(robot, theta0=2.5 * DEG, duration=5.0)
    assert np.all(np.diff(result.energy) <= 1e-9)
    assert result.energy[-1] < result.energy[0] - 1.0


def test_compliant_stops_without_damping_are_elastic():
    robot = default_robot().replace(**{"contact.model": "compliant", "contact.damping": 0.0})
    result = simulate(robot, duration=2.0)
    hits = [e for e in result.events if e.kind == "stop_hit"]
    assert hits
    assert abs(hits[0].energy_lost) < 1e-6
    before, after = state_vector(hits[0].state_before), state_vector(hits[0].state_after)
    assert after[6] == pytest.approx(-before[6], rel=1e-6)


def test_compliant_stops_approach_the_rigid_plastic_opening():
    robot = default_robot()
    rigid = simulate(robot, duration=2.0)
    compliant = simulate(robot.replace(**{"contact.model": "compliant"}), duration=2.0)
    assert compliant.opening_times()[1] == pytest.approx(rigid.opening_times()[1], abs=1e-4)
    penetration = compliant["alpha1"].max() - robot.arms.stop_angle
    assert 0 < penetration < 1.0 * DEG
    hit = next(e for e in compliant.events if e.kind == "stop_hit")
    assert hit.energy_lost > 0.5 * rigid.events[0].energy_lost


def test_paper_model_opens_faster_than_the_rigid_bodies():
    """Eq (6) gives the arms no inertia of their own near alpha = 0 (docs/model.md)."""
    robot = default_robot()
    paper = simulate(robot, arms="symmetric", model="paper", duration=2.0)
    rigid = simulate(robot, arms="symmetric", duration=2.0)
    assert paper.opening_times()[1] < 0.8 * rigid.opening_times()[1]


@pytest.mark.parametrize(
    "options, message",
    [
        ({"arms": "loose"}, "arms = 'loose'"),
        ({"model": "paper"}, "symmetric"),
        ({"duration": -1.0}, "duration = -1.0"),
        ({"alpha0": 120 * DEG}, "alpha0"),
        ({"theta0": float("nan")}, "theta0"),
        ({"sample_rate": 0.0}, "sample_rate"),
    ],
)
def test_bad_options_are_named(options, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        simulate(default_robot(), **options)


def test_sample_times_are_exact_multiples():
    result = simulate(default_robot(), duration=0.5, sample_rate=200.0)
    assert result.time.size == 101
    assert np.array_equal(result.time, np.arange(101) / 200.0)


def test_a_run_continued_from_its_own_state_follows_the_same_path():
    """Restarting from a mid-run state (arms locked on the shoulders) reproduces the rest."""
    robot = default_robot()
    whole = simulate(robot, theta0=2.5 * DEG, duration=4.0)
    row = 2500  # t = 2.5 s, after both arms locked
    continued = simulate(robot, state0=whole.states[row], duration=1.5)
    np.testing.assert_allclose(continued.states, whole.states[row:], atol=1e-8)
    assert not continued.events  # both arms start and stay locked


def test_bad_full_state_is_named():
    with pytest.raises(ValueError, match="state0"):
        simulate(default_robot(), state0=np.zeros(7))
    with pytest.raises(ValueError, match="state0 alpha1"):
        simulate(default_robot(), state0=np.array([0, 0, 3.0, 0.1, 0, 0, 0, 0]))


def test_arms_on_opposite_stops_do_not_release_each_other_forever():
    """A violent swing pins one arm on the body and the other on its shoulder; it must settle."""
    result = simulate(default_robot(), theta0=90 * DEG, psi0=170 * DEG, duration=5.0, wall=False)
    assert len(result.events) < 200
    arms = result.robot.arms
    for name in ("alpha1", "alpha2"):
        assert arms.fold_angle - 1e-12 <= result[name].min() and result[name].max() <= arms.stop_angle + 1e-12


@pytest.fixture(scope="module")
def burst_runs():
    """Issue 11: the restitution map's pixel theta0 = 1.8 deg, e = 0.5625 and its neighbour 1.8001 deg.

    Both arms end a burst of alternating small bounces on their shoulders near t = 2.23 s;
    at 1.8 deg arm 1's last return to its stop fell inside the first scan interval of a
    27.8 ms step, before arm 2's rebound that was located there, and arm 1 went through
    the stop (to 233 deg): 27.3 deg peak tilt and 72 impacts against 17.5 deg and 36.
    """
    robot = default_robot().replace(**{"contact.restitution": 0.5625})
    return [simulate(robot, theta0=theta0 * DEG, duration=20.0, sample_rate=200.0) for theta0 in (1.8, 1.8001)]


def test_an_arm_returning_to_its_stop_between_scan_points_still_hits_it(burst_runs):
    for result in burst_runs:
        arms = result.robot.arms
        for name in ("alpha1", "alpha2"):
            assert arms.fold_angle - 1e-12 <= result[name].min() and result[name].max() <= arms.stop_angle + 1e-12
        for arm in (1, 2):
            last = [e for e in result.events if e.involves(arm)][-1]
            assert last.kind == "lock" and last.stop == "shoulder"


def test_the_restitution_map_is_continuous_across_a_burst_of_bounces(burst_runs):
    # the map's slope there is about -15 deg of tilt per deg of theta0, so 1e-4 deg apart
    # the peaks agree to about 2e-3 deg; the last bounces of the two arms may come in a
    # different order, but not dozens more of them
    near, neighbour = (result.summary() for result in burst_runs)
    assert near["peak_psi_after_opening"] == pytest.approx(neighbour["peak_psi_after_opening"], abs=0.1 * DEG)
    assert abs(near["impacts"] - neighbour["impacts"]) <= 5


def test_the_bounces_of_a_burst_only_lose_energy(burst_runs):
    for result in burst_runs:
        hits = [e for e in result.events if e.kind == "stop_hit"]
        assert all(e.energy_lost > 0.0 for e in hits)
        # between samples the energy moves only by the integration error (~1e-12 of it)
        assert np.diff(result.energy).max() < 1e-10 * abs(result.energy[0])
