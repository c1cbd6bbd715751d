"""What every command shares: one registration, Ctrl-C as one line and exit 130, ``fail`` typed NoReturn."""

from __future__ import annotations

import typing

import pytest

from siro.cli import app as app_module
from siro.cli import common
from siro.description.silo import DEFAULT_SILO_PATH


def _interrupt(*args: object, **kwargs: object) -> typing.NoReturn:
    raise KeyboardInterrupt


SWEEP_SPEC = "duration = 0.5\nsample_rate = 100.0\n[axes.theta0]\nvalues = [1.0]\n"

# (command line, the lower-layer function Ctrl-C lands in, what the line adds to "interrupted")
LONG_COMMANDS = [
    (["simulate", "--theta0", "1", "--psi0", "0", "--out", "{tmp}/r.csv"], "siro.simulation.simulate", None),
    (["simulate", "--engine", "mujoco", "--silo", str(DEFAULT_SILO_PATH), "--theta0", "1", "--psi0", "0",
      "--out", "{tmp}/r.csv"], "siro.engines.mujoco.simulate_mujoco", None),
    (["paper", "--quick", "--out", "{tmp}/paper"], "siro.studies.paper.study.run_study", None),
    (["plan", "--out", "{tmp}/plan"], "siro.studies.operation.plan.make_plan", None),
    (["control", "--quick", "--out", "{tmp}/control"], "siro.studies.control.study.run_study", None),
    (["sweep", "{tmp}/s.toml", "--out", "{tmp}/s.nc"], "siro.sweeps.runner.run_sweep",
     # interrupted before any run finished: nothing was written, and the line says so
     "no run had finished: {tmp}/s.nc not written"),
    (["animate", "{result}", "--out", "{tmp}/a.gif"], "siro.presentation.animation.animate", None),
    (["render", "{state}", "--out", "{tmp}/a.png"], "siro.engines.mujoco.render.render", None),
]


@pytest.mark.parametrize("args, target, note", LONG_COMMANDS, ids=lambda item: item[0] if isinstance(item, list)
                         else None)
def test_ctrl_c_is_one_line_and_exit_130(run, tmp_path, monkeypatch, short_run, mujoco_state, args, target, note):
    monkeypatch.setattr(target, _interrupt)
    (tmp_path / "s.toml").write_text(SWEEP_SPEC)
    result = run(*(arg.format(tmp=tmp_path, result=short_run, state=mujoco_state) for arg in args))
    assert result.exit_code == common.INTERRUPTED == 130
    # sweep says on stdout what it starts; stderr holds the one line
    line = "error: interrupted" + ("" if note is None else ": " + note.format(tmp=tmp_path))
    assert result.stderr.splitlines() == [line]
    assert "Traceback" not in result.output


def test_the_note_of_one_command_does_not_reach_the_next(run, tmp_path, monkeypatch, error_line):
    common.on_interrupt("left over from an earlier command")
    monkeypatch.setattr("siro.studies.operation.plan.make_plan", _interrupt)
    assert error_line(run("plan", "--out", tmp_path / "plan")) == "error: interrupted"


def test_every_command_is_a_module_registered_the_same_way():
    names = [info.name for info in app_module.app.registered_commands]
    assert names == ["params", "simulate", "plot", "paper", "animate", "render", "sweep", "plan", "control"]
    for info in app_module.app.registered_commands:
        module = getattr(app_module, info.name)
        assert info.callback.__wrapped__ is module.command  # wrapped by interruptible, nothing else


def test_fail_never_returns():
    assert typing.get_type_hints(common.fail)["return"] is typing.NoReturn
    assert not hasattr(app_module, "main")


def test_a_command_collects_less_often_and_leaves_the_collector_as_it_was():
    """While a command runs, the youngest generation waits for GC_YOUNG objects; in-process, nothing stays changed."""
    import gc

    seen: list[tuple[int, int, int]] = []
    wrapped = common.interruptible(lambda: seen.append(gc.get_threshold()))
    before = gc.get_threshold()
    wrapped()
    assert seen[0][0] >= common.GC_YOUNG and seen[0][1:] == before[1:]
    assert gc.get_threshold() == before
