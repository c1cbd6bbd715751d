"""Outputs: a command replaces only what siro wrote, never an input or the working directory.

Issue 10, "--out DIR replaces whatever folder it is given", "outputs that cannot be
written fail only after the computation" and "``siro paper`` killed leaves a hidden
staging folder". Each docstring says what main did. The rule is
:func:`siro._files.claim_folder` for report folders and :func:`siro._files.claim_file`
for single files, checked by every command before it computes.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import time

import pytest

from siro._files import MARKER, OutputError, claim_file
from siro.description import default_robot

#: The report commands and the options that keep them short (both are refused before computing).
REPORTS = {"plan": ("plan",), "paper": ("paper", "--quick", "--workers", "1"),
           "control": ("control", "--quick", "--workers", "1")}


@pytest.fixture
def in_tmp(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> pathlib.Path:
    """The working directory is ``tmp_path``: relative ``--out`` paths land there."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def notes(in_tmp: pathlib.Path) -> pathlib.Path:
    """``my/``, a folder of the user's: notes and their robot file."""
    folder = in_tmp / "my"
    folder.mkdir()
    (folder / "notes.txt").write_text("three weeks of field notes")
    (folder / "robot.toml").write_text(default_robot().to_toml())
    return folder


@pytest.fixture
def no_computation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every computation a command could start fails the test: a refusal must come first."""

    def computed(*_args: object, **_kwargs: object) -> None:
        pytest.fail("the command computed before refusing its output")

    # the studies bind siro.simulation.simulate when imported: import them before it is replaced
    import siro.studies.control.study
    import siro.studies.operation.plan
    import siro.studies.paper.study  # noqa: F401

    for name in ("siro.simulation.simulate", "siro.studies.paper.study.run_study",
                 "siro.studies.operation.plan.make_plan", "siro.studies.control.study.run_study",
                 "siro.studies.control.study.simulate"):
        monkeypatch.setattr(name, computed)


def _contents(folder: pathlib.Path) -> dict[str, str]:
    return {str(path.relative_to(folder)): path.read_text() for path in sorted(folder.rglob("*")) if path.is_file()}


# ---------------------------------------------------------------- report folders


@pytest.mark.parametrize("command", REPORTS)
def test_a_folder_siro_did_not_write_is_refused(refused, notes, no_computation, command) -> None:
    """main: ``siro plan --out my`` replaced ``my/`` whole and the user's notes were gone."""
    before = _contents(notes)
    line = refused(*REPORTS[command], "--out", "my")
    assert line == (f"error: out = 'my': a folder siro did not write (no {MARKER}); "
                    "choose a new folder or add --force (which replaces it and all it holds)")
    assert _contents(notes) == before


def test_force_replaces_a_folder_siro_did_not_write(siro, notes) -> None:
    """main: had no --force (and replaced the folder without being asked)."""
    result = siro("plan", "--out", "my", "--force")
    assert result.exit_code == 0, result.output
    assert not (notes / "notes.txt").exists() and (notes / "report.html").is_file()


def test_a_folder_siro_wrote_is_replaced_and_marked(siro, in_tmp) -> None:
    """main: wrote no marker, so a report folder could not be told from a user's folder."""
    from siro._files import atomic_folder

    with atomic_folder(in_tmp / "plan", command="siro plan") as earlier:  # an earlier run's report
        (earlier / "stale.txt").write_text("from the last run")
    # running a command again is normal: its own folder is replaced whole
    result = siro("plan", "--out", "plan")
    assert result.exit_code == 0, result.output
    assert not (in_tmp / "plan" / "stale.txt").exists()
    assert json.loads((in_tmp / "plan" / MARKER).read_text())["written_by"] == "siro plan"
    assert not [path.name for path in in_tmp.iterdir() if path.name.startswith(".")]


def test_a_users_file_in_a_folder_siro_wrote_is_kept(siro, in_tmp) -> None:
    """main: ``siro plan --out plan`` again deleted the notes a user had put in ``plan/``.

    The marker lists the files siro wrote; anything else stops the run, and only
    ``--force`` replaces the folder with all it holds.
    """
    first = siro("plan", "--out", "plan")
    assert first.exit_code == 0, first.output
    (in_tmp / "plan" / "notes.txt").write_text("mine")
    (in_tmp / "plan" / "figures" / "sketch.png").write_text("mine too")
    again = siro("plan", "--out", "plan")
    assert again.exit_code == 2
    assert "holds files siro did not write (figures/sketch.png, notes.txt); move them" in again.output
    assert (in_tmp / "plan" / "notes.txt").read_text() == "mine"
    forced = siro("plan", "--out", "plan", "--force")
    assert forced.exit_code == 0 and not (in_tmp / "plan" / "notes.txt").exists()


def test_an_empty_folder_is_filled(siro, in_tmp) -> None:
    """main: took an empty folder too; kept as the other half of the rule (``mkdir out`` first is common)."""
    (in_tmp / "out").mkdir()
    result = siro("plan", "--out", "out")
    assert result.exit_code == 0, result.output
    assert (in_tmp / "out" / "report.html").is_file()


@pytest.mark.parametrize("out", [".", "..", "../here"])
@pytest.mark.parametrize("command", REPORTS)
def test_the_working_directory_and_its_parents_are_refused_even_with_force(
        refused, tmp_path, monkeypatch, no_computation, command, out) -> None:
    """main: ``--out ../here`` from inside ``here`` wiped the working directory; ``--out .`` ran the
    study and then crashed."""
    here = tmp_path / "here"
    here.mkdir()
    (here / "notes.txt").write_text("keep")
    monkeypatch.chdir(here)
    line = refused(*REPORTS[command], "--out", out, "--force")
    assert line == f"error: out = {out!r}: the working directory or a folder that contains it; choose a new folder"
    assert (here / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize("command", REPORTS)
def test_a_folder_holding_the_robot_file_is_refused_even_with_force(refused, notes, no_computation,
                                                                     command) -> None:
    """main: ``siro plan my/robot.toml --out my`` deleted the input files and the user's notes."""
    before = _contents(notes)
    line = refused(REPORTS[command][0], "my/robot.toml", *REPORTS[command][1:], "--out", "my", "--force")
    assert line == "error: out = 'my': holds the input 'my/robot.toml'; choose a new folder"
    assert _contents(notes) == before


def test_a_folder_holding_the_silo_file_is_refused(refused, notes, no_computation) -> None:
    """main: ``siro plan --silo my/silo.toml --out my`` deleted the silo file."""
    from siro.description.silo import default_silo

    (notes / "silo.toml").write_text(default_silo().to_toml())
    line = refused("plan", "--silo", "my/silo.toml", "--out", "my", "--force")
    assert line == "error: out = 'my': holds the input 'my/silo.toml'; choose a new folder"
    assert (notes / "silo.toml").is_file()


@pytest.mark.parametrize("force", [(), ("--force",)])
@pytest.mark.parametrize("command", REPORTS)
def test_a_plain_file_is_never_replaced_by_a_report_folder(refused, in_tmp, no_computation, command,
                                                            force) -> None:
    """main: ``siro plan --out important.txt`` replaced the file by a folder."""
    (in_tmp / "important.txt").write_text("keep")
    line = refused(*REPORTS[command], "--out", "important.txt", *force)
    assert line == "error: out = 'important.txt': a file, not a folder; a report folder never replaces a file"
    assert (in_tmp / "important.txt").read_text() == "keep"


def test_a_folder_made_while_the_command_ran_is_checked_again_when_written(refused, in_tmp, monkeypatch) -> None:
    """main: checked nothing; a folder the user made while the plan ran was replaced whole."""
    import siro.studies.operation.plan as planning

    make_plan = planning.make_plan

    def meanwhile(*args: object, **kwargs: object) -> object:
        (in_tmp / "out").mkdir()
        (in_tmp / "out" / "notes.txt").write_text("written during the run")
        return make_plan(*args, **kwargs)

    monkeypatch.setattr(planning, "make_plan", meanwhile)
    line = refused("plan", "--out", "out")
    assert line.startswith("error: out = 'out': a folder siro did not write")
    assert (in_tmp / "out" / "notes.txt").read_text() == "written during the run"


# ---------------------------------------------------------------- single files


@pytest.mark.parametrize("args", [
    ("simulate", "--theta0", "2", "--psi0", "0", "--out", "taken.csv"),
    ("plot", "missing.nc", "--out", "taken.png"),
    ("animate", "missing.csv", "--out", "taken.gif"),
    ("render", "missing.3d.nc", "--out", "taken.mp4"),
], ids=lambda args: args[0])
def test_a_file_never_replaces_a_folder(refused, in_tmp, no_computation, args) -> None:
    """main: ``siro simulate --out somefolder.csv`` ran the simulation, then failed with a traceback
    (IsADirectoryError); plot, animate and render too, after reading their input and drawing."""
    taken = in_tmp / args[-1]
    taken.mkdir()
    (taken / "notes.txt").write_text("keep")
    line = refused(*args)
    assert line == f"error: out = {args[-1]!r}: a folder; a file never replaces a folder"
    assert (taken / "notes.txt").read_text() == "keep"


def test_an_existing_result_file_is_replaced(siro, in_tmp) -> None:
    """main: replaced it too; kept as the documented half of the rule (running a command again is normal)."""
    (in_tmp / "run.csv").write_text("old")
    result = siro("simulate", "--theta0", "2", "--psi0", "0", "--duration", "0.1", "--out", "run.csv")
    assert result.exit_code == 0, result.output
    assert (in_tmp / "run.csv").read_text().startswith("t,")


def test_an_output_is_never_an_input_even_through_a_link(in_tmp) -> None:
    """main: had no such check; an output and an input are compared by resolved path."""
    (in_tmp / "run.csv").write_text("t\n")
    (in_tmp / "out.gif").symlink_to("run.csv")
    with pytest.raises(OutputError, match=r"^out = 'out.gif': is the input 'run.csv'; choose another file$"):
        claim_file("out.gif", inputs=["run.csv"])
    with pytest.raises(OutputError, match="not a regular file"):
        claim_file("/dev/null")


# ---------------------------------------------------------------- outputs that cannot be written


def _unwritable(tmp_path: pathlib.Path) -> list[tuple[str, str]]:
    (tmp_path / "notes.txt").write_text("keep")
    return [
        ("/proc/x/out", "cannot write in '/proc'"),
        ("notes.txt/out", "'notes.txt' is a file, not a folder"),
        ("a" * 250, "bytes is too long here"),
    ]


@pytest.mark.parametrize("case", range(3), ids=["system-folder", "under-a-file", "name-too-long"])
def test_a_result_that_cannot_be_written_is_refused_before_the_simulation(refused, in_tmp, no_computation,
                                                                          case) -> None:
    """main: ``siro simulate --out /proc/x/out.csv`` (or under a file, or a 254-character name)
    simulated for the whole ``--duration`` and then failed with a traceback, losing the run."""
    out, reason = _unwritable(in_tmp)[case]
    started = time.perf_counter()
    line = refused("simulate", "--theta0", "2", "--psi0", "0", "--duration", "1000", "--out", f"{out}.csv")
    assert line.startswith(f"error: out = '{out}.csv': ") and reason in line, line
    assert time.perf_counter() - started < 5  # 1000 s of motion at 1 kHz takes far longer
    assert (in_tmp / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize("case", range(3), ids=["system-folder", "under-a-file", "name-too-long"])
@pytest.mark.parametrize("command", REPORTS)
def test_a_report_that_cannot_be_written_is_refused_before_the_study(refused, in_tmp, no_computation,
                                                                     command, case) -> None:
    """main: ``siro paper --out notes.txt/out`` ran the whole study and then failed with a traceback."""
    out, reason = _unwritable(in_tmp)[case]
    line = refused(*REPORTS[command], "--out", out)
    assert line.startswith(f"error: out = '{out}': ") and reason in line, line


# ---------------------------------------------------------------- a killed run's staging folder


def _staging_of_a_killed_run(parent: pathlib.Path, name: str) -> pathlib.Path:
    """Build a report folder for ``parent/name`` in a process that is killed halfway; its staging folder."""
    script = ("import os, signal, sys\nfrom siro._files import atomic_folder\n"
              "with atomic_folder(sys.argv[1], command='siro paper') as staging:\n"
              "    (staging / 'animation.gif').write_bytes(b'GIF89a')\n"
              "    os.kill(os.getpid(), signal.SIGKILL)\n")
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    killed = subprocess.run([sys.executable, "-c", script, str(parent / name)], env=environment, check=False)
    assert killed.returncode == -9
    (staging,) = [path for path in parent.iterdir() if path.name.startswith(f".{name}.")]
    return staging


def test_a_killed_runs_staging_folder_is_cleaned_by_the_next_run(siro, in_tmp) -> None:
    """main: ``siro paper`` killed left a hidden ``.out.XXXXXXXX`` folder that no run removed."""
    staging = _staging_of_a_killed_run(in_tmp, "out")
    assert json.loads((staging / MARKER).read_text())["written_by"] == "siro paper"
    users = in_tmp / ".out.mine"  # the same pattern, but no marker: not siro's to remove
    users.mkdir()
    result = siro("plan", "--out", "out")
    assert result.exit_code == 0, result.output
    assert not staging.exists() and users.is_dir()
    assert sorted(path.name for path in in_tmp.iterdir()) == [".out.mine", "out"]


def test_a_live_runs_staging_folder_is_left_alone(in_tmp) -> None:
    """main: had no cleaning; the cleaning must not take the folder of a run still writing it."""
    from siro._files import atomic_folder

    running = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        live = in_tmp / ".out.live0001"
        live.mkdir()
        (live / MARKER).write_text(json.dumps({"written_by": "siro paper", "host": os.uname().nodename,
                                               "pid": running.pid}))
        with atomic_folder(in_tmp / "out") as folder:
            (folder / "report.md").write_text("new")
        assert live.is_dir() and (in_tmp / "out" / "report.md").is_file()
    finally:
        running.kill()
        running.wait()


def test_a_disk_that_fills_up_while_writing_is_one_line_and_leaves_nothing(tmp_path, monkeypatch):
    """main: a full disk at write time (after the computation) printed a traceback."""
    import errno

    from typer.testing import CliRunner

    from siro.cli.app import app
    from siro.simulation import io

    def full(*_: object, **__: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "run.csv"))

    monkeypatch.setattr(io, "write_result", full)
    done = CliRunner().invoke(app, ["simulate", "--theta0", "1", "--psi0", "0", "--duration", "0.2",
                                    "--out", str(tmp_path / "run.csv")])
    assert done.exit_code == 1
    assert done.output.strip() == f"error: {tmp_path / 'run.csv'}: cannot write or read: No space left on device"
    assert list(tmp_path.iterdir()) == []
