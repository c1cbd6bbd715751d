"""The sweep specification (SPEC.toml): what ``siro sweep`` runs, validated.

A SPEC names the robot, the silo (``silo = "FILE.toml"``, default the built-in silo;
``wall = false`` for free space), the settings every run shares, the swept *axes*, the
metrics and the output. An axis is an initial condition or any robot key, given as

* ``grid = [start, stop, n]``: ``n`` evenly spaced values, both ends included;
* ``values = [...]``: a list (strings for ``contact.model``);
* ``uniform = [low, high]``, ``normal = [mean, std]`` or
  ``latin_hypercube = [low, high]``: seeded random draws.

Grid and list axes form a product, one dimension each. The random axes share one
dimension, ``sample``, of ``[random] samples`` draws from ``[random] seed``: uniform and
normal axes are drawn independently, the Latin hypercube axes jointly (each axis's
range cut into ``samples`` equal strata, one draw in each, the strata paired at random
across axes). Every grid point runs every sample.

Units: the SPEC is at the user's boundary, so initial angles are in **degrees**
(``theta0``, ``psi0``, ``alpha0``) and their rates in deg/s (``theta_rate0``,
``psi_rate0``); robot keys are in the robot file's units (degrees for angles);
everything else is SI. :class:`SweepSpec` holds initial conditions in rad and rad/s.

Every rule lives here, its text and its one-line error format shared with the
descriptions (:mod:`siro.description.rules`); a broken one raises :class:`SpecError`
with a single line ``key = value: rule``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pathlib
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any, TypeVar

import numpy as np

from siro.description import DescriptionError, Robot, load_robot
from siro.description.errors import line
from siro.description.rules import FINITE, POSITIVE, Rule, unknown_key
from siro.description.silo import load_silo
from siro.model.equations import ARM_MODES, INDEPENDENT, MODEL_IDS, PAPER_EQ6
from siro.simulation import SolverSettings
from siro.simulation.batch import METRIC_NAMES
from siro.sweeps.grid import (
    INITIAL_CONDITIONS,
    LyapunovSettings,
    RunOutputs,
    RunSpec,
)

__all__ = ["AXIS_KINDS", "MAX_RUNS", "MAX_TABLE_BYTES", "METRIC_CHOICES", "Axis", "SpecError", "SweepSpec", "load_spec",
           "spec_from_text"]

#: How an axis's values are given.
AXIS_KINDS = ("grid", "values", "uniform", "normal", "latin_hypercube")
RANDOM_KINDS = ("uniform", "normal", "latin_hypercube")

#: Metrics a SPEC may select: the swing metrics, the psi_dot jump at each impact (with
#: its time), the right-hand-side evaluations of each run and a Lyapunov estimate.
METRIC_CHOICES: tuple[str, ...] = (*METRIC_NAMES, "psi_dot_jumps", "rhs_evaluations", "lyapunov")
DEFAULT_METRICS: tuple[str, ...] = (*METRIC_NAMES, "psi_dot_jumps", "rhs_evaluations")

#: Initial conditions given in degrees (deg/s for the rates) in a SPEC.
_DEGREE_UNITS = {"theta0": "deg", "psi0": "deg", "alpha0": "deg", "theta_rate0": "deg/s", "psi_rate0": "deg/s"}

#: The most runs one sweep may have, and the most memory its table of results may take
#: (the metrics, impacts, errors and flags of every run are held in memory while it runs).
MAX_RUNS = 10_000_000
MAX_TABLE_BYTES = 4 * 2**30

_TOP_KEYS = ("robot", "silo", "wall", "arms", "model", "duration", "sample_rate", "solver", "axes", "random",
             "metrics", "output")


class SpecError(ValueError):
    """A SPEC that cannot be read or breaks a rule; the message is one line.

    Attributes
    ----------
    key : str or None
        The dotted SPEC key at fault.
    """

    def __init__(self, message: str, key: str | None = None) -> None:
        super().__init__(" ".join(message.splitlines()))
        self.key = key


@dataclass(frozen=True)
class Axis:
    """One swept quantity.

    Attributes
    ----------
    name : str
        ``theta0``, ``psi0``, ``theta_rate0``, ``psi_rate0``, ``alpha0`` or a dotted robot key.
    kind : str
        One of :data:`AXIS_KINDS`.
    values : ndarray
        The values the runs take: rad or rad/s for initial conditions, robot file
        units for robot keys (an object array of strings for ``contact.model``). For a
        random axis, one per sample.
    unit : str
        The unit of ``values``.
    """

    name: str
    kind: str
    values: np.ndarray
    unit: str

    @property
    def random(self) -> bool:
        return self.kind in RANDOM_KINDS


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep; build it with :func:`load_spec` or :func:`spec_from_text`.

    Attributes
    ----------
    text : str
        The SPEC as written.
    source : str
        Where it came from.
    robot : Robot
        The robot every run starts from.
    template : RunSpec
        What every run shares (arms, model, duration, sample rate, solver, and the silo:
        the SPEC's, the built-in one, or None with ``wall = false``).
    axes : tuple of Axis
        Grid and list axes in SPEC order, then the random ones.
    samples : int
        Draws of the random axes (0 without any).
    seed : int
    metrics : tuple of str
        Selected names from :data:`METRIC_CHOICES`.
    outputs : RunOutputs
        What each run computes besides the swing metrics.
    checkpoint_interval : float
        Seconds between partial writes of the result.
    chunk_size : int
        Runs per unit of work (0: chosen from the number of runs and workers).
    """

    text: str
    source: str
    robot: Robot
    template: RunSpec
    axes: tuple[Axis, ...]
    samples: int
    seed: int
    metrics: tuple[str, ...]
    outputs: RunOutputs
    checkpoint_interval: float = 10.0
    chunk_size: int = 0

    @property
    def grid_axes(self) -> tuple[Axis, ...]:
        return tuple(axis for axis in self.axes if not axis.random)

    @property
    def random_axes(self) -> tuple[Axis, ...]:
        return tuple(axis for axis in self.axes if axis.random)

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimensions of the result: one per grid or list axis, then ``sample``."""
        return tuple(axis.name for axis in self.grid_axes) + (("sample",) if self.random_axes else ())

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(axis.values.size for axis in self.grid_axes) + ((self.samples,) if self.random_axes else ())

    @property
    def n_runs(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def run_spec(self, index: int) -> RunSpec:
        """The run at flat position ``index`` (C order over :attr:`dims`)."""
        position = np.unravel_index(index, self.shape) if self.shape else ()
        names, values = [], []
        for dim, axis in enumerate(self.grid_axes):
            names.append(axis.name)
            values.append(axis.values[position[dim]])
        for axis in self.random_axes:
            names.append(axis.name)
            values.append(axis.values[position[-1]])
        return self.template.with_point(names, values)

    @property
    def digest(self) -> str:
        """SHA-256 of everything that decides the results (not the checkpointing).

        The template carries the wall flag and the silo, every key of it: an edited silo
        file gives another digest.
        """
        content = {
            "robot": self.robot.to_toml(),
            "template": asdict(self.template),
            "axes": [[axis.name, axis.kind, [v if isinstance(v, str) else float(v).hex() for v in axis.values]]
                     for axis in self.axes],
            "samples": self.samples, "seed": self.seed, "metrics": list(self.metrics),
            "outputs": asdict(self.outputs),
        }
        return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


# --------------------------------------------------------------------------- rules


def _fail(key: str, value: Any, rule: str) -> SpecError:
    return SpecError(line(key, _show(value), rule), key=key)


def _show(value: Any) -> str:
    """A SPEC value as TOML writes it, a table or list with its contents (to show a whole axis)."""
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_show(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number(table: Mapping[str, Any], key: str, prefix: str, default: float, *, rule: Rule = POSITIVE) -> float:
    value = table.get(key, default)
    if not (_is_number(value) and rule.test(value)):
        raise _fail(prefix + key, value, rule.text)
    return float(value)


def _integer(table: Mapping[str, Any], key: str, prefix: str, default: int, *, minimum: int) -> int:
    value = table.get(key, default)
    if not (isinstance(value, int) and not isinstance(value, bool) and value >= minimum):
        raise _fail(prefix + key, value, f"must be an integer >= {minimum}")
    return int(value)


def _table(data: Mapping[str, Any], key: str, prefix: str, known: tuple[str, ...] | None) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise _fail(prefix + key, value, "must be a table")
    if known is not None:
        for name in value:
            if name not in known:
                raise _fail(f"{prefix}{key}.{name}", value[name], unknown_key(known))
    return value


_Description = TypeVar("_Description")


def _description(data: Mapping[str, Any], key: str, base_dir: pathlib.Path | None,
                 load: Callable[[pathlib.Path | None], _Description]) -> _Description:
    """The description (robot, silo) of the file the SPEC names at ``key``, relative to ``base_dir``.

    Without ``key``, ``load(None)``: the built-in description.
    """
    if key not in data:
        return load(None)
    value = data[key]
    if not isinstance(value, str):
        raise _fail(key, value, f"must be the path of a {key} file (TOML)")
    path = pathlib.Path(value)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    try:
        return load(path)
    except DescriptionError as error:
        raise SpecError(f"{key} = {_show(value)}: {error}", key=key) from None


def _solver(table: Mapping[str, Any]) -> SolverSettings:
    # the keys and which of them count are SolverSettings' own declaration
    integers = {f.name: f.type == "int" for f in dataclasses.fields(SolverSettings)}
    for name, value in table.items():
        if name not in integers:
            raise _fail(f"solver.{name}", value, unknown_key(integers))
        integer = integers[name]
        if isinstance(value, bool) or not (isinstance(value, int) if integer else _is_number(value)):
            raise _fail(f"solver.{name}", value, "must be an integer" if integer else "must be a number")
    settings = {name: value if integers[name] else float(value) for name, value in table.items()}
    try:
        if "atol" not in settings and "rtol" in settings:  # atol follows rtol unless given
            return dataclasses.replace(SolverSettings.for_rtol(settings.pop("rtol")), **settings)
        return SolverSettings(**settings)
    except ValueError as error:
        raise SpecError(str(error), key="solver") from None


def _robot_key_value(robot: Robot, name: str) -> Any:
    data: Any = robot.to_dict()
    for part in name.split("."):
        if not isinstance(data, dict) or part not in data:
            return None
        data = data[part]
    return data


def _axis(name: str, table: Any, robot: Robot, samples: int) -> Axis:
    """The axis ``name`` from its table; a random axis holds its two parameters until drawn."""
    # a dotted robot key is one TOML key: quote it in messages as the file must
    key = f"axes.{json.dumps(name)}" if "." in name else f"axes.{name}"
    if name not in INITIAL_CONDITIONS:
        current = _robot_key_value(robot, name)
        if current is None or isinstance(current, dict):
            raise _fail(f"axes.{json.dumps(name)}", table, f"not an initial condition ({', '.join(INITIAL_CONDITIONS)}) "
                        "nor a robot key; quote robot keys, e.g. [axes.\"cable.length\"]")
        textual = isinstance(current, str)
        unit = "robot file units"
    else:
        textual = False
        unit = _DEGREE_UNITS[name]
    if not isinstance(table, dict) or len(table) != 1 or next(iter(table)) not in AXIS_KINDS:
        raise _fail(key, table, f"must have exactly one of {', '.join(AXIS_KINDS)}")
    kind, given = next(iter(table.items()))
    where = f"{key}.{kind}"
    if textual and kind != "values":
        raise _fail(where, given, f"{name} takes text: give it as values = [...]")
    if kind == "values":
        if not isinstance(given, list) or not given:
            raise _fail(where, given, "must be a non-empty list")
        for value in given:
            ok = isinstance(value, str) if textual else _is_number(value) and FINITE.test(value)
            if not ok:
                raise _fail(where, given, "must hold text" if textual else "must hold finite numbers")
        if len(set(given)) != len(given):
            raise _fail(where, given, "values must be distinct")
        values = np.array(given, dtype=object if textual else np.float64)
    elif kind == "grid":
        if not (isinstance(given, list) and len(given) == 3 and all(_is_number(v) for v in given)
                and all(FINITE.test(v) for v in given[:2])):
            raise _fail(where, given, "must be [start, stop, number of points]")
        start, stop, count = given
        if not (isinstance(count, int) and count >= 1):
            raise _fail(where, given, "the number of points must be an integer >= 1")
        if count > MAX_RUNS:
            raise _fail(where, given, f"the number of points must be at most {MAX_RUNS:,} (the most runs of a sweep)")
        if count > 1 and start == stop:
            raise _fail(where, given, "start and stop must differ when there is more than one point")
        values = np.linspace(float(start), float(stop), count)
    else:
        if not (isinstance(given, list) and len(given) == 2 and all(_is_number(v) and FINITE.test(v)
                                                                    for v in given)):
            meaning = "[mean, standard deviation]" if kind == "normal" else "[low, high]"
            raise _fail(where, given, f"must be {meaning}")
        if kind == "normal" and not given[1] > 0:
            raise _fail(where, given, "the standard deviation must be positive")
        if kind != "normal" and not given[0] < given[1]:
            raise _fail(where, given, "low must be below high")
        if samples < 1:
            raise _fail("random.samples", samples, f"must be an integer >= 1 for the random axis {name}")
        values = np.array(given, dtype=np.float64)  # parameters; replaced by the draws
    return Axis(name=name, kind=kind, values=values, unit=unit)


def _draw(axes: list[Axis], samples: int, seed: int) -> list[Axis]:
    """Replace each random axis's parameters by its ``samples`` draws (SPEC order, one generator)."""
    generator = np.random.default_rng(seed)
    drawn = []
    for axis in axes:
        a, b = axis.values
        if axis.kind == "uniform":
            values = generator.uniform(a, b, samples)
        elif axis.kind == "normal":
            values = generator.normal(a, b, samples)
        else:
            # Latin hypercube: one draw in each of `samples` equal strata, strata shuffled per axis
            strata = (generator.permutation(samples) + generator.random(samples)) / samples
            values = a + (b - a) * strata
        drawn.append(Axis(name=axis.name, kind=axis.kind, values=values, unit=axis.unit))
    return drawn


def _to_si(axis: Axis) -> Axis:
    """Initial conditions from degrees (deg/s) to rad (rad/s)."""
    if axis.name not in INITIAL_CONDITIONS:
        return axis
    return Axis(name=axis.name, kind=axis.kind, values=np.radians(axis.values), unit=INITIAL_CONDITIONS[axis.name])


def _metrics(table: Mapping[str, Any]) -> tuple[tuple[str, ...], RunOutputs]:
    names = table.get("names", list(DEFAULT_METRICS))
    if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)):
        raise _fail("metrics.names", names, "must be a non-empty list of metric names")
    for name in names:
        if name not in METRIC_CHOICES:
            raise _fail("metrics.names", names, f"{name!r} is not a metric; choose from {', '.join(METRIC_CHOICES)}")
    final_window = _number(table, "final_window", "metrics.", 2.0)
    impacts = _integer(table, "impacts", "metrics.", 4, minimum=1)
    lyapunov_table = _table(table, "lyapunov", "metrics.", ("duration", "interval", "perturbation"))
    lyapunov = None
    if "lyapunov" in names:
        lyapunov = LyapunovSettings(
            duration=_number(lyapunov_table, "duration", "metrics.lyapunov.", 60.0),
            interval=_number(lyapunov_table, "interval", "metrics.lyapunov.", 0.5),
            perturbation=_number(lyapunov_table, "perturbation", "metrics.lyapunov.", 1e-8))
        if lyapunov.interval > lyapunov.duration:
            raise _fail("metrics.lyapunov.interval", lyapunov.interval, "must be at most the duration")
    elif lyapunov_table:
        raise _fail("metrics.lyapunov", lyapunov_table, "needs \"lyapunov\" in metrics.names")
    return tuple(dict.fromkeys(names)), RunOutputs(final_window=final_window, impacts=impacts, lyapunov=lyapunov)


def _check_size(grid_axes: list[Axis], samples: int, outputs: RunOutputs) -> None:
    """Refuse a sweep beyond :data:`MAX_RUNS` runs or :data:`MAX_TABLE_BYTES` of results, before any allocation."""
    runs = math.prod([axis.values.size for axis in grid_axes] + ([samples] if samples else []))
    sizes = " x ".join([f"{axis.values.size} {axis.name}" for axis in grid_axes]
                       + ([f"{samples} samples"] if samples else []))
    if runs > MAX_RUNS:
        raise _fail("axes", sizes, f"{runs:.3g} runs: a sweep may have at most {MAX_RUNS:,}; split it into SPECs")
    # per run: the metrics, two numbers per impact, the Lyapunov pair, the evaluations and flags
    per_run = 8 * (len(METRIC_NAMES) + 2 * outputs.impacts + 2 + 1) + 8 + 1
    if runs * per_run > MAX_TABLE_BYTES:
        raise _fail("metrics.impacts", outputs.impacts, f"{runs:,} runs of {per_run} bytes need "
                    f"{runs * per_run / 2**30:.1f} GiB of results in memory; at most "
                    f"{MAX_TABLE_BYTES / 2**30:.0f} GiB: fewer impacts or fewer runs")


def spec_from_text(text: str, *, source: str = "<text>", base_dir: pathlib.Path | None = None) -> SweepSpec:
    """Parse and validate a SPEC.

    Parameters
    ----------
    text : str
        The TOML document.
    source : str
        Where it came from (for messages).
    base_dir : path, optional
        Folder that relative ``robot`` and ``silo`` paths are taken from.

    Raises
    ------
    SpecError
        On the first broken rule, naming the key, the value and the rule.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SpecError(f"{source}: not valid TOML ({error})") from None
    for key in data:
        if key not in _TOP_KEYS:
            raise _fail(key, data[key], unknown_key(_TOP_KEYS))
    robot = _description(data, "robot", base_dir, load_robot)
    wall = data.get("wall", True)
    if not isinstance(wall, bool):
        raise _fail("wall", wall, "must be true (the silo's wall) or false (free space)")
    if not wall and "silo" in data:
        raise _fail("silo", data["silo"], "wall = false runs in free space, without a silo: drop one of the two")
    silo = _description(data, "silo", base_dir, load_silo) if wall else None
    arms, model = data.get("arms", "independent"), data.get("model", "rigid-body")
    if arms not in ARM_MODES:
        raise _fail("arms", arms, f"must be one of {', '.join(ARM_MODES)}")
    if model not in MODEL_IDS:
        raise _fail("model", model, f"must be one of {', '.join(MODEL_IDS)}")
    if MODEL_IDS[model] == PAPER_EQ6 and ARM_MODES[arms] == INDEPENDENT:
        raise _fail("arms", arms, "the paper's model has symmetric arms: use \"symmetric\" or \"fixed\"")
    template = RunSpec(arms=arms, model=model, duration=_number(data, "duration", "", 20.0),
                       sample_rate=_number(data, "sample_rate", "", 200.0),
                       solver=_solver(_table(data, "solver", "", None)), silo=silo, wall=wall)

    random = _table(data, "random", "", ("samples", "seed"))
    samples = _integer(random, "samples", "random.", 0, minimum=1) if "samples" in random else 0
    if samples > MAX_RUNS:
        raise _fail("random.samples", samples, f"must be at most {MAX_RUNS:,} (the most runs of a sweep)")
    seed = _integer(random, "seed", "random.", 0, minimum=0)
    axes_table = _table(data, "axes", "", None)
    if not axes_table:
        raise _fail("axes", axes_table, "name at least one axis, e.g. [axes.theta0] grid = [0.0, 6.0, 13]")
    axes = [_axis(name, table, robot, samples) for name, table in axes_table.items()]
    fixed = [axis for axis in axes if not axis.random]
    drawn = _draw([axis for axis in axes if axis.random], samples, seed)
    if samples and not drawn:
        raise _fail("random.samples", samples, "there is no random axis to draw")

    names, outputs = _metrics(_table(data, "metrics", "", ("names", "final_window", "impacts", "lyapunov")))
    output = _table(data, "output", "", ("trajectories", "checkpoint_interval", "chunk_size"))
    trajectories = output.get("trajectories", False)
    if not isinstance(trajectories, bool):
        raise _fail("output.trajectories", trajectories, "must be true or false")
    outputs = RunOutputs(final_window=outputs.final_window, impacts=outputs.impacts, lyapunov=outputs.lyapunov,
                         trajectories=trajectories)
    _check_size(fixed, samples, outputs)
    return SweepSpec(
        text=text, source=source, robot=robot, template=template,
        axes=tuple(_to_si(axis) for axis in fixed + drawn), samples=samples, seed=seed, metrics=names,
        outputs=outputs, checkpoint_interval=_number(output, "checkpoint_interval", "output.", 10.0),
        chunk_size=_integer(output, "chunk_size", "output.", 0, minimum=0))


def load_spec(path: str | pathlib.Path) -> SweepSpec:
    """Read and validate a SPEC file (relative ``robot`` and ``silo`` paths are taken from its folder).

    Raises
    ------
    SpecError
        If the file cannot be read or breaks a rule.
    """
    path = pathlib.Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise SpecError(f"spec = {str(path)!r}: cannot be read ({error.strerror or error})") from None
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is not part of the TOML
    except UnicodeDecodeError as error:
        raise SpecError(f"spec = {str(path)!r}: is not UTF-8 text (byte 0x{data[error.start]:02x} at offset "
                        f"{error.start}); save it as UTF-8") from None
    return spec_from_text(text, source=str(path), base_dir=path.parent)
