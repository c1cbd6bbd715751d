"""The batch engine: the same motion and metrics as simulate() + swing_metrics, run by run."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from siro.analysis.metrics import SwingMetrics, swing_metrics
from siro.description import default_robot
from siro.simulation import SolverSettings, simulate
from siro.simulation.batch import METRIC_NAMES, batch_case, run_batch

DEG = math.pi / 180
ROBOT = default_robot()
COMPLIANT = ROBOT.replace(**{"contact.model": "compliant"})
BOUNCY = ROBOT.replace(**{"contact.restitution": 0.5})

# (robot, simulate() keyword arguments): every arm mode, both contact laws, both models
CASES = [
    (ROBOT, {"theta0": 2.5 * DEG}),
    (ROBOT, {"psi0": 3.0 * DEG, "theta_rate0": 1.0 * DEG, "arms": "symmetric"}),
    (ROBOT, {"theta0": 1.0 * DEG, "arms": "fixed", "alpha0": ROBOT.arms.stop_angle}),
    (ROBOT, {"theta0": 0.4 * DEG, "arms": "symmetric", "model": "paper"}),
    (COMPLIANT, {"theta0": 2.5 * DEG, "psi_rate0": -2.0 * DEG}),
    (BOUNCY, {"theta0": 4.0 * DEG, "alpha0": 10.0 * DEG}),
]
COMMON = {"duration": 4.0, "sample_rate": 200.0, "solver": SolverSettings(rtol=1e-9, atol=1e-11)}


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@pytest.fixture(scope="module")
def batch():
    return run_batch([batch_case(robot, **arguments, **COMMON) for robot, arguments in CASES], keep_samples=True)


def test_metric_names_are_those_of_swing_metrics():
    assert METRIC_NAMES == tuple(field.name for field in dataclasses.fields(SwingMetrics))


@pytest.mark.parametrize("number", range(len(CASES)))
def test_each_run_is_bit_for_bit_the_run_of_simulate(batch, number):
    robot, arguments = CASES[number]
    result = simulate(robot, **arguments, **COMMON)
    expected = swing_metrics(result).as_dict()
    got = dict(zip(METRIC_NAMES, batch.metrics[number]))
    assert all(_same(expected[name], got[name]) for name in METRIC_NAMES), (expected, got)
    assert np.array_equal(batch.trajectories[number], result.states)
    hits = [event for event in result.events if event.kind == "stop_hit"]
    shown = min(len(hits), batch.impact_times.shape[1])
    assert np.array_equal(batch.impact_times[number, :shown], [event.time for event in hits[:shown]])
    assert np.array_equal(batch.psi_dot_jumps[number, :shown],
                          [event.state_after["psi_dot"] - event.state_before["psi_dot"] for event in hits[:shown]])
    assert np.all(np.isnan(batch.impact_times[number, shown:]))
    assert batch.statistics[number].tolist() == [result.statistics[key] for key in
                                                 ("accepted_steps", "rejected_steps", "rhs_evaluations")]
    assert batch.errors[number] == ""


def test_the_cases_really_differ(batch):
    # the parity above means something only if the cases exercise different physics
    assert np.isnan(batch.metrics[2, METRIC_NAMES.index("opening_time_arm1")])
    assert batch.metrics[2, METRIC_NAMES.index("opening_time")] == 0.0
    assert batch.metrics[5, METRIC_NAMES.index("impacts")] > batch.metrics[0, METRIC_NAMES.index("impacts")]
    assert batch.metrics[0, METRIC_NAMES.index("energy_lost")] > 1.0


def test_a_failing_run_gets_its_reason_and_leaves_the_others_alone(batch):
    starved = SolverSettings(rtol=1e-9, atol=1e-11, max_steps=50)
    cases = [batch_case(ROBOT, **CASES[0][1], **COMMON),
             batch_case(ROBOT, **CASES[0][1], **{**COMMON, "solver": starved}),
             batch_case(ROBOT, **CASES[1][1], **COMMON)]
    out = run_batch(cases)
    assert out.errors[0] == "" and out.errors[2] == ""
    assert out.errors[1].startswith("SimulationError: integration stopped at t = ")
    assert out.errors[1].endswith("step limit reached")
    assert np.all(np.isnan(out.metrics[1]))
    # a run's numbers do not depend on its neighbours
    assert np.array_equal(out.metrics[[0, 2]], batch.metrics[[0, 1]], equal_nan=True)


def test_invalid_runs_are_rejected_with_simulates_message():
    with pytest.raises(ValueError, match=r"alpha0 = .*: must lie in \[fold_angle, stop_angle\]"):
        batch_case(ROBOT, alpha0=3.0, duration=1.0)
    with pytest.raises(ValueError, match="the paper's model has symmetric arms"):
        batch_case(ROBOT, model="paper", duration=1.0)


def test_an_empty_batch_and_samples_of_unequal_grids():
    assert run_batch([]).metrics.shape == (0, len(METRIC_NAMES))
    cases = [batch_case(ROBOT, duration=1.0), batch_case(ROBOT, duration=2.0)]
    with pytest.raises(ValueError, match="same sample times"):
        run_batch(cases, keep_samples=True)


def test_a_second_process_loads_the_compiled_engine_from_the_disk_cache():
    run_batch([batch_case(ROBOT, duration=0.5)])  # compiled or loaded here, so the cache is current
    code = ("from siro.description import default_robot\n"
            "from siro.simulation import batch\n"
            "batch.run_batch([batch.batch_case(default_robot(), duration=0.5)])\n"
            "stats = batch._run_cases.stats\n"
            "print(stats.cache_hits and sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))\n")
    hits, misses = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                  check=True).stdout.split()
    assert int(hits) >= 1 and int(misses) == 0
