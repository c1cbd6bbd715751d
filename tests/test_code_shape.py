"""Shapes the house keeps: short parameter lists, modules that fit on a few screens."""

from __future__ import annotations

import ast
import pathlib

import siro

PACKAGE = pathlib.Path(siro.__file__).parent
#: Written by the derivation (python -m siro.model.codegen), not by hand.
GENERATED = PACKAGE / "model" / "generated"
MAX_POSITIONAL = 8
#: A module longer than this must do one thing, named here; none may pass HARD_LIMIT.
MAX_LINES = 400
HARD_LIMIT = 600
ONE_THING = {
    "control/shaping.py": "input shapers: the impulse sequence, its residual vibration, the ZV, ZVD and EI designs",
    "analysis/modes.py": "linear modes of the fixed-arm pendulum: linearisation, eigenproblem, grids of them",
    "presentation/animation.py": "the robot in its silo drawn over time: one scene, its frames and stills",
    "studies/operation/gait.py": "the crawling gait as a timed state machine with its invariants",
    "description/body3d.py": "the 3-D sections of a robot file: platforms, arms, tool, attachment",
    "description/robot.py": "the planar robot description: its sections, their keys, loading and writing",
    "engines/mujoco/run.py": "a MuJoCo run and its mapping back to the planar angles and events",
    "sweeps/spec.py": "reading a sweep SPEC: axes, seeded draws, outputs, solver, one-line errors",
    "description/silo.py": "the silo description: its sections, their keys, the wall lines, loading and writing",
    "simulation/engine/records.py": "the compiled engine's vocabulary: its flags, records and the event log's writers",
    "simulation/result.py": "a run's result: its states, events, summary and the files behind them",
    "simulation/engine/wall_events.py": "the wall's transitions: impacts, resting contact, stick and slip, episodes",
    "simulation/engine/events.py": "the event functions and where a step's interpolant crosses them",
}


def _hand_written() -> list[pathlib.Path]:
    return [path for path in sorted(PACKAGE.rglob("*.py")) if GENERATED not in path.parents]


def test_no_function_takes_more_than_eight_positional_parameters():
    long = []
    for path in _hand_written():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                positional = [a for a in (*node.args.posonlyargs, *node.args.args) if a.arg not in ("self", "cls")]
                if len(positional) > MAX_POSITIONAL:
                    long.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name}({len(positional)})")
    assert long == []


def test_a_long_module_does_one_thing_and_none_runs_past_a_few_screens():
    lengths = {str(p.relative_to(PACKAGE)): len(p.read_text().splitlines()) for p in _hand_written()}
    assert {name: n for name, n in lengths.items() if n > MAX_LINES and name not in ONE_THING} == {}
    assert {name: n for name, n in lengths.items() if n > HARD_LIMIT} == {}
    assert set(ONE_THING) <= {name for name, n in lengths.items() if n > MAX_LINES}, "a stale entry"
