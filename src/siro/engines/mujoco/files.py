"""Files of a MuJoCo run: the planar table (as the planar engine) and ``FILE.3d.nc`` beside it.

``FILE.3d.nc`` (netCDF, every variable with its units) holds the full 3-D state of
:class:`~siro.engines.mujoco.run.Result3D`, the wall-contact episodes along a
``wall_contact`` dimension and, as attributes, what rebuilds the model for
:func:`siro.engines.mujoco.render.render`: the planar robot's TOML, the 3-D sections
and the MuJoCo settings.
"""

from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import tomllib

import numpy as np

from siro._files import atomic_path
from siro.description import robot_from_dict
from siro.description.body3d import body3d_from_dict
from siro.description.silo import silo_from_dict
from siro.engines.mujoco.model import MujocoSettings
from siro.engines.mujoco.run import MujocoRun, Result3D
from siro.engines.mujoco.wall import WallContact, WallContacts

SUFFIX_3D = ".3d.nc"

_SERIES: dict[str, tuple[tuple[str, ...], str]] = {
    "qpos": (("t", "qpos_index"), "MuJoCo generalised positions (m, rad, quaternions)"),
    "body_pos": (("t", "body", "xyz"), "m"),
    "body_quat": (("t", "body", "wxyz"), "1"),
    "arm_angle": (("t", "arm"), "rad"),
    "cable_tension": (("t",), "N"),
    "cable_stretch": (("t",), "m"),
    "crawl_tension": (("t", "crawl_cable"), "N"),
    "theta_out": (("t",), "rad"),
    "psi_out": (("t",), "rad"),
    "yaw": (("t",), "rad"),
    "wall_contacts": (("t",), "1"),
}
#: The fields of each :class:`WallContact`, as variables ``wall_contact_<field>`` along ``wall_contact``.
_EPISODE_UNITS: dict[str, str] = {"geom": "1", "arm": "1", "start": "s", "end": "s", "approach_speed": "m/s",
                                  "peak_force": "N"}


def state3d_path(path: str | os.PathLike) -> pathlib.Path:
    """``FILE.3d.nc`` beside a result file ``FILE.ext``."""
    path = pathlib.Path(path)
    return path.with_name(path.stem + SUFFIX_3D)


def write_run(run: MujocoRun, path: str | os.PathLike) -> tuple[pathlib.Path, pathlib.Path]:
    """Write the planar table and events (:meth:`SimulationResult.write`) and ``FILE.3d.nc``.

    Parameters
    ----------
    run : MujocoRun
    path : str or os.PathLike
        ``FILE.csv``, ``.nc`` or ``.parquet``.

    Returns
    -------
    (pathlib.Path, pathlib.Path)
        The events file and the 3-D file, both written atomically.
    """
    target = state3d_path(path)
    dataset = _dataset(run.state3d)
    events = run.result.write(path)
    with atomic_path(target) as temporary:
        dataset.to_netcdf(temporary, engine="netcdf4")
    return events, target


def _dataset(state: Result3D):
    import xarray as xr

    variables = {name: (dims, getattr(state, name), {"units": units}) for name, (dims, units) in _SERIES.items()}
    variables["wall_clearance"] = (("t",), state.wall.clearance, {"units": "m"})
    for field, units in _EPISODE_UNITS.items():
        values = [getattr(episode, field) for episode in state.wall.episodes]
        if field == "arm":
            values = [0 if arm is None else arm for arm in values]  # 0: not a planar arm
        kind = {"geom": str, "arm": np.int32}.get(field, float)
        variables[f"wall_contact_{field}"] = (("wall_contact",), np.array(values, dtype=kind), {"units": units})
    coords = {"t": ("t", state.time, {"units": "s"}), "body": list(state.body_names), "arm": list(state.arm_names)}
    dataset = xr.Dataset(variables, coords=coords)
    dataset.attrs["robot_toml"] = state.robot_toml
    dataset.attrs["body3d_json"] = json.dumps(state.body3d)
    dataset.attrs["silo_toml"] = state.silo_toml
    dataset.attrs["settings_json"] = json.dumps(dataclasses.asdict(state.settings))
    return dataset


def read_state3d(path: str | os.PathLike) -> Result3D:
    """Read ``FILE.3d.nc`` back.

    Raises
    ------
    ValueError
        If the file is missing or is not a siro 3-D state, naming it.
    """
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="netcdf4") as dataset:
            arrays = {name: dataset[name].values for name in _SERIES}
            wall = _read_wall(dataset)
            time = dataset["t"].values
            bodies = tuple(str(b) for b in dataset["body"].values)
            arms = tuple(str(a) for a in dataset["arm"].values)
            attrs = dict(dataset.attrs)
        body3d = json.loads(attrs["body3d_json"])
        settings = MujocoSettings(**json.loads(attrs["settings_json"]))
        robot_toml = attrs["robot_toml"]
        silo_toml = attrs["silo_toml"]
    except (OSError, ValueError, KeyError) as error:
        raise ValueError(f"result3d = {os.fspath(path)!r}: not a siro 3-D state ({error})") from None
    return Result3D(time=time, body_names=bodies, arm_names=arms, wall=wall, robot_toml=robot_toml, body3d=body3d,
                    silo_toml=silo_toml, settings=settings, **arrays)


def _read_wall(dataset) -> WallContacts:
    columns = [dataset[f"wall_contact_{field}"].values.tolist() for field in _EPISODE_UNITS]
    episodes = []
    for row in zip(*columns, strict=True):
        values = dict(zip(_EPISODE_UNITS, row, strict=True))
        values["arm"] = values["arm"] or None  # 0: not a planar arm
        episodes.append(WallContact(**values))
    return WallContacts(episodes=tuple(episodes), clearance=dataset["wall_clearance"].values)


def rebuild_description(state: Result3D):
    """The ``(Robot, Body3D or None, Silo)`` a 3-D state was computed from."""
    robot = robot_from_dict(tomllib.loads(state.robot_toml), source="result3d")
    body = None if state.body3d is None else body3d_from_dict(state.body3d, robot, source="result3d")
    return robot, body, silo_from_dict(tomllib.loads(state.silo_toml), source="result3d")


__all__ = ["SUFFIX_3D", "read_state3d", "rebuild_description", "state3d_path", "write_run"]
