"""The result of a simulation: states, events, the robot and the settings behind them.

Files: the state table goes to CSV (exactly the columns of :data:`COLUMNS`), netCDF
(``.nc``, with units and the robot description as attributes) or Parquet, chosen by
extension; the events and the run's settings go beside it to ``FILE.events.json``.
:func:`read_result` reads both back.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import pathlib
from dataclasses import dataclass, field
from typing import Any

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
import numba
import numpy as np

from siro._files import atomic_path, write_text_atomic
from siro.description import Robot, robot_from_dict
from siro.model.equations import total_energy

STATE_NAMES: tuple[str, ...] = (
    "theta", "psi", "alpha1", "alpha2", "theta_dot", "psi_dot", "alpha1_dot", "alpha2_dot",
)
COLUMNS: tuple[str, ...] = ("t", *STATE_NAMES, "energy")
UNITS: dict[str, str] = {
    "t": "s", "theta": "rad", "psi": "rad", "alpha1": "rad", "alpha2": "rad",
    "theta_dot": "rad/s", "psi_dot": "rad/s", "alpha1_dot": "rad/s", "alpha2_dot": "rad/s",
    "energy": "J",
}
EVENT_KINDS = ("stop_hit", "lock", "unlock")
STOP_NAMES = ("shoulder", "body")
SUFFIXES = (".csv", ".nc", ".parquet")


@numba.njit(cache=True)
def energies(model: int, states: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Total energy of each row of ``states`` (shape (n, 8)), J."""
    out = np.empty(states.shape[0])
    for i in range(states.shape[0]):
        out[i] = total_energy(model, states[i, :4], states[i, 4:], p)
    return out


@dataclass(frozen=True)
class InitialConditions:
    """Initial state, rad and rad/s (the arms start at rest at ``alpha``)."""

    theta: float
    psi: float
    theta_rate: float
    psi_rate: float
    alpha: float


@dataclass(frozen=True)
class Event:
    """One discrete event of the hybrid motion.

    Attributes
    ----------
    time : float
        s.
    kind : {"stop_hit", "lock", "unlock"}
    arm : int or str
        1, 2, or ``"both"`` (symmetric arms, or two arms hitting at once).
    stop : {"shoulder", "body"}
    state_before, state_after : dict
        The eight states (rad, rad/s) just before and just after; for a compliant
        ``stop_hit`` "after" is the end of its rebound.
    energy_lost : float
        J; the impact's loss for ``stop_hit``, zero otherwise.
    """

    time: float
    kind: str
    arm: int | str
    stop: str
    state_before: dict[str, float]
    state_after: dict[str, float]
    energy_lost: float

    @staticmethod
    def from_records(records: tuple, count: int) -> tuple[Event, ...]:
        """Events from the compiled engine's record arrays."""
        times, kinds, arms, stops, befores, afters, losses = records
        return tuple(
            Event(
                time=float(times[i]),
                kind=EVENT_KINDS[kinds[i]],
                arm="both" if arms[i] == 2 else int(arms[i]) + 1,
                stop=STOP_NAMES[stops[i]],
                state_before=dict(zip(STATE_NAMES, map(float, befores[i]))),
                state_after=dict(zip(STATE_NAMES, map(float, afters[i]))),
                energy_lost=float(losses[i]),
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
        lost); ``energy_initial`` and ``energy_final`` are in J.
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
        return {
            **metrics,
            "stop_hits": stop_hits,
            "energy_initial": float(self.energy[0]),
            "energy_final": float(self.energy[-1]),
        }

    def metadata(self) -> dict[str, Any]:
        """Everything but the time histories, as JSON-ready data."""
        return {
            "robot": self.robot.to_dict(),
            "initial": dataclasses.asdict(self.initial),
            "arms": self.arms,
            "model": self.model,
            "solver": self.solver if isinstance(self.solver, dict) else dataclasses.asdict(self.solver),
            "statistics": self.statistics,
            "sample_rate": self.sample_rate,
            "duration": self.duration,
        }

    def to_dataframe(self):
        """The state table as a :class:`pandas.DataFrame` with the columns of :data:`COLUMNS`."""
        import pandas as pd

        return pd.DataFrame(self.table(), columns=list(COLUMNS))

    def to_dataset(self):
        """The result as an :class:`xarray.Dataset` indexed by time, with units and metadata."""
        import xarray as xr

        variables = {
            name: ("t", self[name], {"units": UNITS[name]}) for name in COLUMNS if name != "t"
        }
        dataset = xr.Dataset(variables, coords={"t": ("t", self.time, {"units": "s"})})
        dataset.attrs["robot_toml"] = self.robot.to_toml()
        dataset.attrs["metadata_json"] = json.dumps(self.metadata())
        dataset.attrs["events_json"] = json.dumps([dataclasses.asdict(e) for e in self.events])
        return dataset

    def to_netcdf(self, path: str | os.PathLike) -> None:
        """Write the dataset to netCDF atomically."""
        with atomic_path(path) as temporary:
            self.to_dataset().to_netcdf(temporary, engine="netcdf4")

    def write(self, path: str | os.PathLike) -> pathlib.Path:
        """Write the table (by extension: .csv, .nc, .parquet) and ``FILE.events.json``.

        Both files are written atomically. Returns the events file's path.
        """
        path = pathlib.Path(path)
        suffix = path.suffix.lower()
        if suffix not in SUFFIXES:
            raise ValueError(f"out = {str(path)!r}: the extension must be one of {', '.join(SUFFIXES)}")
        if suffix == ".csv":
            with atomic_path(path) as temporary:
                np.savetxt(temporary, self.table(), delimiter=",", header=",".join(COLUMNS),
                           comments="", fmt="%.12g")
        elif suffix == ".nc":
            self.to_netcdf(path)
        else:
            with atomic_path(path) as temporary:
                self.to_dataframe().to_parquet(temporary, index=False)
        events_path = events_file(path)
        document = {"events": [dataclasses.asdict(e) for e in self.events], **self.metadata(),
                    "summary": self.summary()}
        write_text_atomic(events_path, json.dumps(document, indent=1))
        return events_path

    def plot(self, path: str | os.PathLike | None = None):
        """Plot theta, psi and psi_dot against time with the impacts (see ``siro.presentation``)."""
        # A convenience facade in the style of python-control's ``TimeResponseData.plot``:
        # imported lazily so the simulation path never loads matplotlib.
        from siro.presentation.timeplot import plot_result

        return plot_result(self, path)


def events_file(path: str | os.PathLike) -> pathlib.Path:
    """``FILE.events.json`` beside a result file ``FILE.ext``."""
    path = pathlib.Path(path)
    return path.with_name(path.stem + ".events.json")


def read_result(path: str | os.PathLike) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.write` back.

    Raises
    ------
    ValueError
        If the file or its events file is missing or malformed, naming it.
    """
    from siro.simulation.simulate import SolverSettings

    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"result = {str(path)!r}: the extension must be one of {', '.join(SUFFIXES)}")
    meta_path = events_file(path)
    try:
        if suffix == ".csv":
            with open(path) as handle:
                header = handle.readline().strip().split(",")
            table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        elif suffix == ".parquet":
            import pandas as pd

            frame = pd.read_parquet(path)
            header, table = list(frame.columns), frame.to_numpy()
        else:
            import xarray as xr

            with xr.open_dataset(path, engine="netcdf4") as dataset:
                header = list(COLUMNS)
                table = np.column_stack([dataset["t"].values] + [dataset[c].values for c in COLUMNS[1:]])
        document = json.loads(meta_path.read_text())
    except (OSError, ValueError, KeyError) as error:
        raise ValueError(f"result = {str(path)!r}: cannot be read ({error})") from None
    if list(header) != list(COLUMNS):
        raise ValueError(f"result = {str(path)!r}: columns {header} are not {list(COLUMNS)}")
    events = tuple(Event(**entry) for entry in document["events"])
    solver = document["solver"]
    # the planar engine's settings come back as SolverSettings; another engine's stay a mapping
    if set(solver) == {f.name for f in dataclasses.fields(SolverSettings)}:
        solver = SolverSettings(**solver)
    return SimulationResult(
        time=table[:, 0], states=table[:, 1:9], energy=table[:, 9], events=events,
        robot=robot_from_dict(document["robot"], source=str(meta_path)),
        initial=InitialConditions(**document["initial"]), arms=document["arms"], model=document["model"],
        solver=solver, statistics=document["statistics"],
        sample_rate=document["sample_rate"], duration=document["duration"],
    )

