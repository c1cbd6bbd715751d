"""Shapes the house keeps: short parameter lists, modules that fit on a few screens."""

from __future__ import annotations

import ast
import pathlib

import siro

PACKAGE = pathlib.Path(siro.__file__).parent
#: Written by the derivation (python -m siro.model.derivation), not by hand.
GENERATED = PACKAGE / "model" / "generated"
MAX_POSITIONAL = 8
MAX_LINES = 450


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


def test_no_hand_written_module_runs_past_a_few_screens():
    assert [f"{p.relative_to(PACKAGE)} ({n})" for p in _hand_written()
            if (n := len(p.read_text().splitlines())) > MAX_LINES] == []
