"""The engine's records and the one declaration of the metrics: who reads them, and the rule on arguments."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from siro.analysis.metrics import SwingMetrics, swing_metrics
from siro.description import default_robot
from siro.simulation import SolverSettings, batch, hybrid, metric_layout, simulate
from siro.simulation.engine.records import (
    OK,
    STOP_HIT,
    ContactLaw,
    EngineSettings,
    EventLog,
    System,
)
from siro.simulation.simulate import engine_inputs

DEG = math.pi / 180
#: The rule of issue 9: no function over this many positional parameters (generated code aside).


@pytest.fixture(scope="module")
def swing():
    return simulate(default_robot(), theta0=2.5 * DEG, duration=4.0, sample_rate=200.0)


def test_every_reader_takes_the_metrics_from_the_layout():
    names = metric_layout.METRIC_NAMES
    assert tuple(field.name for field in dataclasses.fields(SwingMetrics)) == names
    assert batch.METRIC_NAMES is names
    assert tuple(metric_layout.METRIC_UNITS) == names
    assert metric_layout.N_METRICS == len(names) == len(set(names))
    for index, name in enumerate(names):
        assert getattr(metric_layout, name.upper()) == index
    assert all(metric.name in SwingMetrics.__doc__ for metric in metric_layout.METRICS)


def test_summary_reports_the_metrics_under_their_names(swing):
    summary = swing.summary()
    metrics = swing_metrics(swing).as_dict()
    for name in metric_layout.METRIC_NAMES:
        value = metrics[name]
        assert summary[name] == (None if isinstance(value, float) and math.isnan(value) else value), name
    hits = [event for event in swing.events if event.kind == "stop_hit"]
    assert [hit["time"] for hit in summary["stop_hits"]] == [event.time for event in hits]
    assert summary["energy_initial"] - summary["energy_final"] == summary["energy_lost"]
    assert not any(key.startswith("max_abs_") for key in summary)


def test_a_run_that_never_opens_summarises_its_missing_metrics_as_none():
    result = simulate(default_robot(), theta0=2.5 * DEG, duration=0.05, sample_rate=200.0)
    summary = result.summary()
    assert summary["opening_time"] is None and summary["peak_psi_after_opening"] is None


def test_engine_records_carry_integers_as_integers_and_flags_as_booleans():
    robot = default_robot().replace(**{"contact.model": "compliant"})
    inputs = engine_inputs(robot, arms="symmetric", model="rigid-body", solver=SolverSettings(max_steps=123))
    system, settings = inputs
    assert isinstance(system, System) and isinstance(system.contact, ContactLaw)
    assert system.contact.compliant is True
    assert system.contact.stiffness == robot.contact.stiffness
    assert isinstance(settings, EngineSettings)
    assert settings.max_steps == 123 and isinstance(settings.max_steps, int)
    assert isinstance(settings.event_capacity, int)
    assert system.basis.shape == (4, 3)


def test_the_engine_returns_named_event_records():
    robot = default_robot()
    inputs = engine_inputs(robot, arms="independent", model="rigid-body", solver=SolverSettings())
    alpha = robot.arms.release_angle
    y0 = np.array([2.5 * DEG, 0.0, alpha, alpha, 0.0, 0.0, 0.0, 0.0])
    _, _, events, n_events, status, _ = hybrid.integrate(y0, np.linspace(0.0, 2.0, 11), 2.0, *inputs)
    assert status == OK and n_events > 0
    assert isinstance(events, EventLog)
    assert events.kind[0] == STOP_HIT and events.before.shape[1] == 8
