"""``siro simulate [ROBOT.toml] --theta0 DEG --psi0 DEG --out FILE``: one run on the planar or the MuJoCo engine.

Options are in degrees (the user's boundary); the engines take radians. The engines
check the options themselves: their ``ValueError`` becomes the one-line error.
"""

from __future__ import annotations

import math
import pathlib
from enum import Enum
from typing import TYPE_CHECKING, Annotated, Any

import typer

from siro.cli.common import (
    RobotArgument,
    SiloOption,
    check_suffix,
    claim_files,
    fail,
    load_robot,
    load_robot3d,
    load_silo,
    out_option,
)

# the settings module, not the engine: `siro simulate --help` and the option checks load no numba
from siro.simulation.settings import WALL_TIME

if TYPE_CHECKING:
    from siro.engines.mujoco import MujocoRun
    from siro.simulation import SimulationResult


class ArmMode(str, Enum):
    independent = "independent"
    symmetric = "symmetric"
    fixed = "fixed"


class ModelChoice(str, Enum):
    rigid_body = "rigid-body"
    paper = "paper"


class Engine(str, Enum):
    planar = "planar"
    mujoco = "mujoco"
    mujoco_planar = "mujoco-planar"


def command(
    robot: RobotArgument = None,
    *,
    theta0: Annotated[float, typer.Option("--theta0", help="Initial cable angle, deg.")] = ...,
    psi0: Annotated[float, typer.Option("--psi0", help="Initial body tilt, deg.")] = ...,
    out: Annotated[pathlib.Path, out_option("Output file: .csv, .nc or .parquet.")] = ...,
    theta_rate0: Annotated[float, typer.Option("--theta-rate0", help="Initial cable rate, deg/s.")] = 0.0,
    psi_rate0: Annotated[float, typer.Option("--psi-rate0", help="Initial body rate, deg/s.")] = 0.0,
    alpha0: Annotated[float | None, typer.Option(
        "--alpha0", help="Initial opening angle, deg [default: the release angle].", show_default=False)] = None,
    arms: Annotated[ArmMode, typer.Option(help="Arm kinematics.")] = ArmMode.independent,
    model: Annotated[ModelChoice, typer.Option(help="Rigid-body model or the paper's eq (6).")] = (
        ModelChoice.rigid_body),
    duration: Annotated[float, typer.Option(help="Simulated time, s.")] = 10.0,
    sample_rate: Annotated[float, typer.Option(help="Output rate, Hz.")] = 1000.0,
    rtol: Annotated[float, typer.Option(help="Relative tolerance of the integrator.")] = 1e-10,
    wall_time: Annotated[float, typer.Option(
        help="Wall-clock seconds the planar integration may take; 0: no limit.")] = WALL_TIME,
    engine: Annotated[Engine, typer.Option(
        help="planar: siro's hybrid engine; mujoco: the 3-D robot in MuJoCo (also writes FILE.3d.nc); "
             "mujoco-planar: MuJoCo's planar-equivalent model.")] = Engine.planar,
    silo: SiloOption = None,
    no_wall: Annotated[bool, typer.Option(
        "--no-wall", help="Planar engine: free space, no silo wall (the swing of an unbounded silo).")] = False,
    controller: Annotated[pathlib.Path | None, typer.Option(
        "--controller", help="Planar engine: a controller file (siro control writes them) driving the hinges "
                             "and the hanging point.", show_default=False)] = None,
) -> None:
    """Simulate the unfolding in the silo and write the state table (.csv, .nc or .parquet).

    The robot meets the silo's wall (--silo, default the built-in 4 m silo) unless
    --no-wall. A .nc holds the events too; beside a .csv or .parquet they go to
    FILE.events.json.
    """
    from siro.simulation.io import SUFFIXES, write_result

    # before the run, which may take minutes; the writer checks it again after
    check_suffix(out, SUFFIXES)
    if silo is not None and (no_wall or engine is Engine.mujoco_planar):
        why = "--no-wall runs in free space" if no_wall else "the planar-equivalent MuJoCo model has no wall"
        fail(f"silo = {str(silo)!r}: {why}: give one or the other")
    if no_wall and engine is not Engine.planar:
        fail(f"no_wall: only the planar engine runs in free space (engine = {engine.value!r})")
    if controller is not None and engine is not Engine.planar:
        fail(f"controller = {str(controller)!r}: only the planar engine runs a controller (engine = {engine.value!r})")
    initial = {"theta0": theta0, "psi0": psi0, "theta_rate0": theta_rate0, "psi_rate0": psi_rate0,
               "alpha0": alpha0}
    radians = {name: None if value is None else math.radians(value) for name, value in initial.items()}
    if engine is not Engine.planar:
        if arms is not ArmMode.independent or model is not ModelChoice.rigid_body:
            fail(f"engine = {engine.value!r}: MuJoCo runs independent arms with the rigid-body model only")
        mujoco_run = simulate_mujoco_files(robot, out, radians, duration=duration, sample_rate=sample_rate,
                                           planar_equivalent=engine is Engine.mujoco_planar, silo_path=silo)
        summary = mujoco_run.summary()
        _print_summary(summary)
        if engine is Engine.mujoco:  # the planar-equivalent model has no wall
            _print_wall(summary)
        return
    claim_files(*_result_files(out), inputs=[robot, silo, controller])
    result = _simulate_planar(robot, radians, arms=arms.value, model=model.value, duration=duration,
                              sample_rate=sample_rate, rtol=rtol, wall_time=wall_time or None,
                              silo_path=None if no_wall else silo, wall=not no_wall, controller_path=controller)
    summary = result.summary()
    events_path = write_result(result, out, summary=summary)  # the side file's summary is this one
    _print_summary(summary)
    if not no_wall:
        _print_wall(summary)
    if result.actuation is not None:
        _print_actuation(result)
    # a netCDF result holds its events; a CSV or Parquet table has them beside it
    rows, events = f"{len(result.time)} rows", f"{len(result.events)} events"
    typer.echo(f"wrote {out} ({rows}, {events} inside)" if events_path == out
               else f"wrote {out} ({rows}) and {events_path} ({events})")


def _simulate_planar(robot_path: pathlib.Path | None, initial: dict[str, float | None], *, arms: str, model: str,
                     duration: float, sample_rate: float, rtol: float, wall_time: float | None,
                     silo_path: pathlib.Path | None, wall: bool,
                     controller_path: pathlib.Path | None = None) -> SimulationResult:
    """Run siro's planar engine; :func:`fail` with the engine's own message on a bad option."""
    from siro.simulation import SimulationError, SolverSettings
    from siro.simulation import simulate as run
    from siro.simulation.sampled_law import load_law

    description = load_robot(robot_path)
    silo = load_silo(silo_path) if wall else None
    try:
        law = None if controller_path is None else load_law(controller_path)
        solver = SolverSettings.for_rtol(rtol)
        return run(description, **initial, arms=arms, model=model, duration=duration, sample_rate=sample_rate,
                   solver=solver, wall_time=wall_time, silo=silo, wall=wall, controller=law)
    except SimulationError as error:
        fail(str(error), code=1)
    except ValueError as error:
        fail(str(error))


def simulate_mujoco_files(robot_path: pathlib.Path | None, out: pathlib.Path, initial: dict[str, float | None], *,
                          duration: float = 10.0, sample_rate: float = 1000.0, planar_equivalent: bool = False,
                          silo_path: pathlib.Path | None = None) -> MujocoRun:
    """Load a robot with its 3-D sections, run MuJoCo, write ``out``, ``FILE.events.json`` and ``FILE.3d.nc``.

    Parameters
    ----------
    robot_path : pathlib.Path or None
        Robot file (planar sections plus optional 3-D ones); ``None``: the default robot.
    out : pathlib.Path
        ``.csv``, ``.nc`` or ``.parquet``, the planar engine's columns.
    initial : dict
        ``theta0``, ``psi0``, ``theta_rate0``, ``psi_rate0`` (rad, rad/s) and ``alpha0``
        (rad, ``None``: the release angle).
    duration, sample_rate : float
        s and Hz.
    planar_equivalent : bool
        Run the planar-equivalent model (one platform, two arms, in the plane)
        instead of the full robot.
    silo_path : pathlib.Path or None
        Silo description (TOML) whose wall the full robot may touch; ``None``: the
        built-in default silo.

    Returns
    -------
    siro.engines.mujoco.MujocoRun
        What was written. Raises :class:`typer.Exit` (code 2) on bad input.
    """
    from siro.engines.mujoco import simulate_mujoco, write_run
    from siro.engines.mujoco.files import state3d_path
    from siro.simulation.io import SUFFIXES

    check_suffix(out, SUFFIXES)
    claim_files(*_result_files(out), state3d_path(out), inputs=[robot_path, silo_path])
    robot, body = load_robot3d(robot_path)
    silo = load_silo(silo_path)
    try:
        run = simulate_mujoco(robot, None if planar_equivalent else body, **initial, duration=duration,
                              sample_rate=sample_rate, silo=silo)
    except ValueError as error:
        fail(str(error))
    events_path, state_path = write_run(run, out)
    typer.echo(f"wrote {out} ({len(run.result.time)} rows), {events_path} ({len(run.result.events)} events) "
               f"and {state_path}")
    return run


def _result_files(out: pathlib.Path) -> list[pathlib.Path]:
    """The files a result written to ``out`` takes: a netCDF file holds its events, a table has them beside it."""
    from siro.simulation.io import events_file

    return [out] if out.suffix.lower() == ".nc" else [out, events_file(out)]


def _print_summary(summary: dict[str, Any]) -> None:
    for arm in (1, 2):
        time = summary[f"opening_time_arm{arm}"]
        typer.echo(f"arm{arm} opening time: " + ("did not reach the shoulder" if time is None else f"{time:.4f} s"))
    for impact in summary["stop_hits"]:
        typer.echo(
            f"impact t = {impact['time']:.4f} s, arm {impact['arm']} on the {impact['stop']}: psi_dot "
            f"{math.degrees(impact['psi_dot_before']):.3f} -> {math.degrees(impact['psi_dot_after']):.3f} deg/s, "
            f"energy lost {impact['energy_lost']:.4g} J"
        )
    for name in ("theta", "psi"):
        value = summary[f"peak_{name}_after_opening"]
        text = "n/a (the arms did not open)" if value is None else f"{math.degrees(value):.3f} deg"
        typer.echo(f"max |{name}| after opening: {text}")


def _print_actuation(result: SimulationResult) -> None:
    """What the controller's actuators applied at most, against the robot's limits."""
    log, limits = result.actuation, result.robot.actuators
    torque = limits.brake_torque if log.law.hinges == "brake" else limits.hinge_torque
    typer.echo(f"controller {log.law.name!r}: {log.time.size} ticks of {log.law.period:g} s; peak hinge torque "
               f"{abs(log.inputs[:, :2]).max():.4g} of {torque:g} N m, hanging point up to "
               f"{abs(log['x_p']).max():.3g} of {limits.trolley_stroke:g} m, {abs(log['x_p_dot']).max():.3g} of "
               f"{limits.trolley_speed:g} m/s, {abs(log['x_p_ddot']).max():.3g} of {limits.trolley_acceleration:g} m/s^2")


def _print_wall(summary: dict[str, Any]) -> None:
    """Each contact with the silo wall, the closest approach, and one line that says whether the robot touched.

    Both engines' summaries list ``wall_hits`` with the time, what touched, its speed
    into the wall and the peak force (MuJoCo's also the end of the contact).
    """
    hits = summary["wall_hits"]
    for hit in hits:
        until = f", until {hit['end']:.4f} s" if "end" in hit else ""
        typer.echo(f"wall contact t = {hit['time']:.4f} s, {hit['touching']}: approach {hit['normal_speed']:.3g} m/s, "
                   f"peak force {hit['peak_force']:.0f} N{until}")
    typer.echo(f"min wall clearance: {summary['min_wall_clearance']:.4g} m")
    if not hits:
        typer.echo("wall: no contact")
        return
    first = " and ".join(hit["touching"] for hit in hits if hit["time"] == summary["first_wall_contact"])
    typer.echo(f"wall: first contact at {summary['first_wall_contact']:.4f} s by {first}, "
               f"{summary['wall_contacts']} contact{'s' if summary['wall_contacts'] > 1 else ''}, "
               f"largest impact {summary['peak_wall_impact_speed']:.3g} m/s, "
               f"peak force {summary['peak_wall_force']:.0f} N")
