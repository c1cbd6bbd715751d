"""The result of a simulation: states, events, the robot and the settings behind them.

Files: :meth:`SimulationResult.write` writes CSV, netCDF (self-contained) or Parquet,
chosen by extension, and :func:`read_result` reads any of them back; the formats are
:mod:`siro.simulation.io`'s.
"""

from __future__ import annotations

import dataclasses
import math
import os
import pathlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.description import Robot, robot_from_dict
from siro.description.silo import Silo, silo_from_dict
from siro.model.contact_points import POINT_NAMES
from siro.model.equations import LEAF, total_energy
from siro.simulation import io

# The table layout (result_layout.py) and the file names (io.py); they are imported from here too.
from siro.simulation.io import (
    COLUMNS,
    EVENT_KINDS,
    STATE_NAMES,
    STOP_NAMES,
    SUFFIXES,
    UNITS,
    events_file,
)
from siro.simulation.settings import SolverSettings

if TYPE_CHECKING:
    import pandas
    import xarray

__all__ = ["COLUMNS", "EVENT_KINDS", "STATE_NAMES", "STOP_NAMES", "SUFFIXES", "UNITS", "Event",
           "InitialConditions", "SimulationResult", "energies", "events_file", "read_result"]

@numba.njit(cache=True)
def energies(model: int, states: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Total energy of each row of ``states`` (shape (n, 8)), J."""
    out = np.empty(states.shape[0])
    _energies_into(model, states, p, out)
    return out


@numba.njit(**LEAF)
def _energies_into(model: int, states: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """:func:`energies` into ``out``, compiled without reference counting: each row's two
    views would otherwise cost four atomic updates (measured: 134 against 95 us for
    2,001 rows)."""
    for i in range(states.shape[0]):
        out[i] = total_energy(model, states[i, :4], states[i, 4:], p)


@dataclass(frozen=True, init=False)
class InitialConditions:
    """The full initial state of a run, rad and rad/s.

    Attributes
    ----------
    theta, psi : float
        Cable angle and body tilt, rad.
    alpha1, alpha2 : float
        Opening angle of each arm, rad.
    theta_rate, psi_rate, alpha1_rate, alpha2_rate : float
        Their rates, rad/s.

    Notes
    -----
    The constructor also takes ``alpha``, one angle for both arms at rest: the form of
    a run started from ``alpha0`` and of the files written before both arms were kept.
    """

    theta: float
    psi: float
    alpha1: float
    alpha2: float
    theta_rate: float
    psi_rate: float
    alpha1_rate: float
    alpha2_rate: float

    def __init__(self, *, theta: float, psi: float, theta_rate: float = 0.0, psi_rate: float = 0.0,
                 alpha1: float | None = None, alpha2: float | None = None, alpha1_rate: float = 0.0,
                 alpha2_rate: float = 0.0, alpha: float | None = None) -> None:
        if (alpha is None) == (alpha1 is None):
            raise ValueError(f"initial conditions: give alpha1 (and alpha2) or alpha, not both or neither "
                             f"(alpha1 = {alpha1!r}, alpha = {alpha!r})")
        first = float(alpha if alpha1 is None else alpha1)
        values = {"theta": theta, "psi": psi, "alpha1": first, "alpha2": first if alpha2 is None else alpha2,
                  "theta_rate": theta_rate, "psi_rate": psi_rate, "alpha1_rate": alpha1_rate,
                  "alpha2_rate": alpha2_rate}
        for name, value in values.items():
            object.__setattr__(self, name, float(value))  # frozen: the only way in

    @classmethod
    def from_state(cls, state: np.ndarray) -> InitialConditions:
        """From a state vector ``(theta, psi, alpha1, alpha2, rates)``, rad and rad/s."""
        theta, psi, alpha1, alpha2, theta_rate, psi_rate, alpha1_rate, alpha2_rate = map(float, state)
        return cls(theta=theta, psi=psi, alpha1=alpha1, alpha2=alpha2, theta_rate=theta_rate, psi_rate=psi_rate,
                   alpha1_rate=alpha1_rate, alpha2_rate=alpha2_rate)

    def state(self) -> np.ndarray:
        """The state vector, shape (8,), in the order of :data:`STATE_NAMES`."""
        return np.array([self.theta, self.psi, self.alpha1, self.alpha2, self.theta_rate, self.psi_rate,
                         self.alpha1_rate, self.alpha2_rate])


#: How the engine's arm numbers beyond the two arms read in an event.
_ARM_NAMES: dict[int, str] = {2: "both", 3: "body"}


@dataclass(frozen=True)
class Event:
    """One discrete event of the hybrid motion.

    Attributes
    ----------
    time : float
        s.
    kind : {"stop_hit", "lock", "unlock", "wall_hit", "wall_leave", "wall_stick", "wall_slip"}
    arm : int or str
        1, 2, ``"both"`` (symmetric arms, or two arms hitting at once) or ``"body"``
        (a wall event of the hook or a hinge).
    stop : {"shoulder", "body", "right_wall", "left_wall"}
        What the event is at.
    state_before, state_after : dict
        The eight states (rad, rad/s) just before and just after; for a compliant
        ``stop_hit`` or ``wall_hit`` "after" is the end of its rebound.
    energy_lost : float
        J; the impact's loss for ``stop_hit`` and ``wall_hit``, zero otherwise.
    point : str or None
        Wall events: the point on the wall (``"hook"``, ``"hinge1"``, ``"hinge2"``,
        ``"tip1"`` or ``"tip2"``).
    normal_speed : float or None
        ``wall_hit``: the point's speed into the wall, m/s.
    impulse : float or None
        Rigid ``wall_hit``: the wall's normal impulse, N s.
    peak_force : float or None
        ``wall_hit``: the largest normal force while the point stayed on the wall, N
        (rigid: the resting contact after the impact, 0 for a bounce; compliant: the
        whole episode).
    """

    time: float
    kind: str
    arm: int | str
    stop: str
    state_before: dict[str, float]
    state_after: dict[str, float]
    energy_lost: float
    point: str | None = None
    normal_speed: float | None = None
    impulse: float | None = None
    peak_force: float | None = None

    @staticmethod
    def from_records(records: tuple, count: int) -> tuple[Event, ...]:
        """Events from the compiled engine's record arrays."""
        times, kinds, arms, stops, befores, afters, losses, points, speeds, impulses, peaks = records

        def number(value: float) -> float | None:
            return None if math.isnan(value) else float(value)

        return tuple(
            Event(
                time=float(times[i]),
                kind=EVENT_KINDS[kinds[i]],
                arm=_ARM_NAMES.get(int(arms[i]), int(arms[i]) + 1),
                stop=STOP_NAMES[stops[i]],
                state_before=dict(zip(STATE_NAMES, map(float, befores[i]))),
                state_after=dict(zip(STATE_NAMES, map(float, afters[i]))),
                energy_lost=float(losses[i]),
                point=POINT_NAMES[points[i]] if points[i] >= 0 else None,
                normal_speed=number(speeds[i]),
                impulse=number(impulses[i]),
                peak_force=number(peaks[i]),
            )
            for i in range(count)
        )

    def involves(self, arm: int) -> bool:
        """Whether the event concerns arm 1 or 2."""
        return self.arm == arm or self.arm == "both"


@dataclass(frozen=True)
class SimulationResult:
    """Time histories, events and everything that produced them.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times, s.
    states : ndarray, shape (n, 8)
        ``theta, psi, alpha1, alpha2`` (rad) and their rates (rad/s) per sample.
    energy : ndarray, shape (n,)
        Total energy, J (zero potential at the cable pivot's height).
    events : tuple of Event
    robot : Robot
    initial : InitialConditions
    arms, model : str
        Arm kinematics and model variant.
    solver : SolverSettings
    statistics : dict
        Accepted and rejected steps, right-hand-side evaluations.
    sample_rate, duration : float
        Hz and s.
    silo : Silo or None
        The silo whose wall the robot met; ``None``: free space.
    actuation : Actuation or None
        What a controlled run's actuators applied, tick by tick
        (:class:`siro.simulation.sampled_law.Actuation`); ``None``: a passive run.
    """

    time: np.ndarray
    states: np.ndarray
    energy: np.ndarray
    events: tuple[Event, ...]
    robot: Robot
    initial: InitialConditions
    arms: str
    model: str
    solver: Any
    statistics: dict[str, int] = field(default_factory=dict)
    sample_rate: float = 1000.0
    duration: float = 0.0
    silo: Silo | None = None
    actuation: Any = None

    def __getitem__(self, name: str) -> np.ndarray:
        """A column by name (see :data:`COLUMNS`)."""
        if name == "t":
            return self.time
        if name == "energy":
            return self.energy
        if name in STATE_NAMES:
            return self.states[:, STATE_NAMES.index(name)]
        raise KeyError(f"{name!r}: not a column; columns are {', '.join(COLUMNS)}")

    def table(self) -> np.ndarray:
        """All columns side by side, shape (n, 10), in the order of :data:`COLUMNS`."""
        return np.column_stack([self.time, self.states, self.energy])

    def opening_times(self) -> dict[int, float | None]:
        """Time of each arm's first shoulder hit, s (None if it never opens)."""
        times: dict[int, float | None] = {1: None, 2: None}
        for event in self.events:
            if event.kind == "stop_hit" and event.stop == "shoulder":
                for arm in (1, 2):
                    if event.involves(arm) and times[arm] is None:
                        times[arm] = event.time
        return times

    def opened_at(self) -> float:
        """When the robot is open: the later arm's first shoulder hit, s.

        The start of the run with fixed arms; NaN if an arm never reaches its shoulder.
        """
        if self.arms == "fixed":
            return float(self.time[0]) if self.time.size else 0.0
        openings = self.opening_times().values()
        return math.nan if None in openings else float(max(openings))

    def summary(self) -> dict[str, Any]:
        """The swing metrics, the stop hits and the energy at both ends, for a report.

        The metrics are those of :mod:`siro.simulation.metric_layout`, under its names
        (a metric that does not exist for the run, e.g. before the arms open, is None);
        ``stop_hits`` lists each impact (time, arm, stop, psi_dot before and after, J
        lost); ``wall_hits`` each contact with the silo wall (time, the point touching,
        its speed into the wall in m/s, the peak force in N); ``energy_initial`` and
        ``energy_final`` are in J.
        """
        # metric_layout imports nothing of siro, so this costs nothing and makes no cycle;
        # local to the method while the rest of this module moves (issue 9)
        from siro.simulation.metric_layout import metric_values

        metrics = {name: None if isinstance(value, float) and math.isnan(value) else value
                   for name, value in metric_values(self).items()}
        stop_hits = [
            {"time": e.time, "arm": e.arm, "stop": e.stop,
             "psi_dot_before": e.state_before["psi_dot"], "psi_dot_after": e.state_after["psi_dot"],
             "energy_lost": e.energy_lost}
            for e in self.events if e.kind == "stop_hit"
        ]
        wall_hits = [
            {"time": e.time, "touching": f"{e.point}{'' if e.arm == 'body' else f' (arm {e.arm})'} on the "
                                         f"{e.stop.replace('_', ' ')}",
             "normal_speed": e.normal_speed, "peak_force": e.peak_force, "energy_lost": e.energy_lost}
            for e in self.events if e.kind == "wall_hit"
        ]
        return {
            **metrics,
            "stop_hits": stop_hits,
            "wall_hits": wall_hits,
            "energy_initial": float(self.energy[0]),
            "energy_final": float(self.energy[-1]),
        }

    def metadata(self) -> dict[str, Any]:
        """Everything but the time histories and the events, as JSON-ready data."""
        return {
            "robot": self.robot.to_dict(),
            "initial": dataclasses.asdict(self.initial),
            "arms": self.arms,
            "model": self.model,
            "solver": self.solver if isinstance(self.solver, dict) else dataclasses.asdict(self.solver),
            "statistics": self.statistics,
            "sample_rate": self.sample_rate,
            "duration": self.duration,
            "silo": None if self.silo is None else self.silo.to_dict(),
        }

    def document(self) -> dict[str, Any]:
        """Everything but the time histories, the events included, as JSON-ready data.

        What the files keep besides the table (:mod:`siro.simulation.io`), and what
        :meth:`from_document` reads.
        """
        return {"events": [dataclasses.asdict(event) for event in self.events], **self.metadata()}

    @classmethod
    def from_document(cls, table: np.ndarray, document: dict[str, Any], *, source: str) -> SimulationResult:
        """A result from its table (the columns of :data:`COLUMNS`) and :meth:`document`.

        ``source`` names where the document came from in error messages.
        """
        solver = document["solver"]
        # the planar engine's settings come back as SolverSettings; another engine's stay a mapping
        if set(solver) == {f.name for f in dataclasses.fields(SolverSettings)}:
            solver = SolverSettings(**solver)
        return cls(
            time=table[:, 0], states=table[:, 1:9], energy=table[:, 9],
            events=tuple(Event(**entry) for entry in document["events"]),
            robot=robot_from_dict(document["robot"], source=source),
            initial=InitialConditions(**document["initial"]), arms=document["arms"], model=document["model"],
            solver=solver, statistics=document["statistics"],
            sample_rate=document["sample_rate"], duration=document["duration"],
            silo=None if document.get("silo") is None else silo_from_dict(document["silo"], source=source),
        )

    def to_dataframe(self) -> pandas.DataFrame:
        """The state table as a :class:`pandas.DataFrame` with the columns of :data:`COLUMNS`."""
        import pandas as pd

        return pd.DataFrame(self.table(), columns=list(COLUMNS))

    def to_dataset(self) -> xarray.Dataset:
        """The result as an :class:`xarray.Dataset` indexed by time, with units and its document.

        See :func:`siro.simulation.io.to_dataset`.
        """
        return io.to_dataset(self)

    def to_netcdf(self, path: str | os.PathLike) -> None:
        """Write the result to one self-contained netCDF file, atomically.

        :func:`read_result` reads it back whole, events and settings included.
        """
        io.write_netcdf(self, path)

    def write(self, path: str | os.PathLike) -> pathlib.Path:
        """Write the result by extension: .csv, .nc or .parquet (see :mod:`siro.simulation.io`).

        netCDF is self-contained; CSV and Parquet get ``FILE.events.json`` beside them.
        Every file is written atomically.

        Returns
        -------
        pathlib.Path
            The file that holds the events: the side file, or ``path`` for netCDF.
        """
        return io.write_result(self, path)

    def plot(self, path: str | os.PathLike | None = None, *, ax=None):
        """Plot theta, psi, psi_dot and the arms against time with the impacts.

        Parameters
        ----------
        path : path-like, optional
            Write the figure there as PNG.
        ax : matplotlib Axes or sequence of three, optional
            Draw into these instead of a new figure.

        Returns
        -------
        matplotlib.figure.Figure

        See Also
        --------
        siro.presentation.timeplot.plot_result
        """
        # A convenience facade in the style of python-control's ``TimeResponseData.plot``:
        # imported lazily so the simulation path never loads matplotlib.
        from siro.presentation.timeplot import plot_result

        return plot_result(self, path, ax=ax)


def read_result(path: str | os.PathLike) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.write` (or ``to_netcdf``) back.

    Raises
    ------
    ValueError
        One line naming the file at fault, if the file or its events file is missing,
        damaged, cut short, of a later format or not a siro result
        (:func:`siro.simulation.io.read_stored`), or if what it describes breaks a
        rule (the robot, the solver settings: ``x.events.json: arms.mass = -1.0: ...``).
    """
    stored = io.read_stored(path)
    try:
        return SimulationResult.from_document(stored.table, stored.document, source=stored.source)
    except (KeyError, TypeError, ValueError) as error:
        # the robot's errors name the file already; the settings' and the initial state's do not
        message = str(error)
        if not message.startswith(stored.source):
            message = f"{stored.source}: {message}"
        raise ValueError(message) from None
