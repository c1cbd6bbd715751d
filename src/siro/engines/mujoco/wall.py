"""The robot against the silo wall in a MuJoCo run: contact episodes, clearance, the wall metrics.

Every robot geom carries a MuJoCo contact sensor (:func:`~siro.engines.mujoco.model.build_spec`);
robot geoms touch nothing but the wall, so whatever a sensor finds is a wall contact.
MuJoCo computes the sensors inside each step, and its rollout returns them for the
state each step starts from, so :class:`ContactTracker` sees every timestep, not only
the samples. An *episode* is one stretch of contact between a geom and the wall: it
begins at the first step in contact and ends at the first step out of it (the 64
boxes of the wall count as one wall, so sliding across a seam is one episode).

* ``approach_speed`` is the normal speed of the geom toward the wall at the contact
  point in the first step of the episode, m/s (MuJoCo's relative contact velocity:
  the wall is at rest). The contact force of that step has not acted yet, so it is the
  speed of the impact.
* ``peak_force`` is the largest normal force of the episode, N (``mj_contactForce``,
  summed over the geom's contacts in a step).

The wall metrics (:data:`WALL_METRICS`) carry the same names as the planar engine's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from siro.engines.mujoco.model import WALL_SEGMENTS, WALL_SENSOR_SLOTS, Names
from siro.simulation.metric_layout import METRICS, WALL_METRIC_NAMES, Metric

#: The wall metrics of a run: the planar engine's, declared once in the metric layout
#: (here the clearance is that of the arms' surfaces over the samples, and a contact is
#: an episode between a geom and the wall).
WALL_METRICS: tuple[Metric, ...] = tuple(metric for metric in METRICS if metric.name in WALL_METRIC_NAMES)

# One sensor slot in MuJoCo's field order (model.WALL_SENSOR_FIELDS): found (1 value),
# force in the contact frame (3, normal first), relative velocity in that frame (3, normal first).
_FOUND, _NORMAL_FORCE, _NORMAL_VELOCITY, _SLOT = 0, 1, 4, 7


@dataclass(frozen=True)
class WallContact:
    """One contact episode between a robot geom and the silo wall.

    Attributes
    ----------
    geom : str
        The robot geom, named as its body: ``top_arm1``, ``bottom``, ``tool``, ...
    arm : int or None
        1 or 2 when the geom is the planar engine's arm 1 or arm 2 (the top platform's
        arms nearest the swing plane on the +x and -x sides, the arms of ``alpha1``
        and ``alpha2``); None for any other geom.
    start, end : float
        First step in contact and first step out of it again (the run's end if it
        never let go), s.
    approach_speed : float
        Normal speed toward the wall at the start, m/s.
    peak_force : float
        Largest normal contact force of the episode, N.
    """

    geom: str
    arm: int | None
    start: float
    end: float
    approach_speed: float
    peak_force: float


@dataclass(frozen=True)
class WallContacts:
    """The wall contacts of a run and the arms' clearance from the wall.

    Attributes
    ----------
    episodes : tuple of WallContact
        In order of their start.
    clearance : ndarray, shape (n,)
        At each sample, the smallest distance from any arm's surface to the wall, m
        (negative: pressed into it); NaN in the planar-equivalent model, which has no
        wall. The arms only: once out they reach farthest from the axis (the
        episodes cover every geom).
    """

    episodes: tuple[WallContact, ...]
    clearance: np.ndarray


def first_wall_contact(wall: WallContacts, arm: int | None = None) -> float:
    """Time of the first wall contact of planar arm ``arm``, or of any robot geom.

    Parameters
    ----------
    wall : WallContacts
        ``run.state3d.wall`` of a :class:`~siro.engines.mujoco.MujocoRun`.
    arm : {1, 2} or None
        1: the top platform's arm nearest the swing plane on the +x side (the planar
        engine's arm 1), 2: on the -x side; None: any robot geom.

    Returns
    -------
    float
        s; NaN if it never touches the wall.
    """
    if arm not in (1, 2, None):
        raise ValueError(f"arm = {arm!r}: must be 1, 2 or None (any geom)")
    starts = [episode.start for episode in wall.episodes if arm is None or episode.arm == arm]
    return min(starts, default=math.nan)


def wall_metrics(wall: WallContacts) -> dict[str, float]:
    """The metrics of :data:`WALL_METRICS` (``wall_contacts`` an int), NaN where one does not exist."""
    return {
        "min_wall_clearance": float(wall.clearance.min()),  # NaN without a wall
        "first_wall_contact": first_wall_contact(wall),
        "peak_wall_impact_speed": max((e.approach_speed for e in wall.episodes), default=0.0),
        "peak_wall_force": max((e.peak_force for e in wall.episodes), default=0.0),
        "wall_contacts": len(wall.episodes),
    }


def wall_summary(wall: WallContacts) -> dict[str, Any]:
    """The wall metrics (None where NaN, as in :meth:`SimulationResult.summary`) and ``wall_hits``, one per episode."""
    metrics = {name: None if isinstance(value, float) and math.isnan(value) else value
               for name, value in wall_metrics(wall).items()}
    hits = [{"time": e.start, "touching": e.geom if e.arm is None else f"arm {e.arm} ({e.geom})", "end": e.end,
             "normal_speed": e.approach_speed, "peak_force": e.peak_force} for e in wall.episodes]
    return {**metrics, "wall_hits": hits}


def arm_clearance(hinge: np.ndarray, orientation: np.ndarray, *, length: float, thickness: float,
                  radius: float, offset: float = 0.0) -> np.ndarray:
    """Smallest distance from any arm's surface to the wall at each sample, m.

    Parameters
    ----------
    hinge, orientation : ndarray, shapes (n, n_arms, 3) and (n, n_arms, 4)
        Each arm body's origin (its hinge) and quaternion (w, x, y, z); the arm is a
        capsule from the hinge along the body's z axis.
    length, thickness : float
        The arm's length and the capsule's radius, m.
    radius : float
        The silo's radius, m: the wall's flat inner faces lie this far from the axis.
    offset : float
        Where the cable pivot is from the silo axis along ``x``
        (``lifting_arm.pivot_offset``), m.

    Returns
    -------
    ndarray, shape (n,)
        Negative where an arm is pressed into the wall.
    """
    w, x, y, z = np.moveaxis(orientation, -1, 0)
    axis = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    ends = np.concatenate([hinge, hinge + length * axis], axis=1)
    ends[..., 0] += offset  # from the silo's axis
    # a point's distance from a face is radius - its projection on the face's normal, largest for the
    # face whose normal azimuth (a multiple of the facet angle) is nearest its own; a segment comes
    # nearest at one of its ends
    facet = 2 * math.pi / WALL_SEGMENTS
    azimuth = np.arctan2(ends[..., 1], ends[..., 0])
    outward = np.hypot(ends[..., 0], ends[..., 1]) * np.cos(azimuth - facet * np.round(azimuth / facet))
    return radius - thickness - outward.max(axis=1)


class ContactTracker:
    """Finds the wall-contact episodes of every sensed robot geom, step by step.

    Parameters
    ----------
    model : mujoco.MjModel
        Built by :func:`~siro.engines.mujoco.model.build_spec`.
    names : Names
    planar_arms : (int, int)
        Indices among the top platform's arms of the planar arms 1 and 2.
    timestep : float
        s.
    """

    def __init__(self, model: mujoco.MjModel, names: Names, planar_arms: tuple[int, int], timestep: float) -> None:
        self.timestep = timestep
        self.sensors = [(geom, int(model.sensor(geom).adr[0])) for geom in names.wall_sensors]
        self.arms = {names.arms[0][index]: column + 1 for column, index in enumerate(planar_arms)}
        # geom -> (start, approach speed, peak force) of its episode still in contact
        self.open: dict[str, tuple[float, float, float]] = {}
        self.closed: list[WallContact] = []

    def scan(self, first_step: int, sensordata: np.ndarray) -> None:
        """Follow the contacts over steps ``first_step ..`` (``sensordata`` row k: the state of step first_step + k)."""
        steps = len(sensordata)
        for geom, address in self.sensors:
            slots = sensordata[:, address:address + _SLOT * WALL_SENSOR_SLOTS].reshape(steps, WALL_SENSOR_SLOTS, _SLOT)
            touching = slots[:, 0, _FOUND] > 0
            was = geom in self.open
            if not (was or touching.any()):
                continue
            # a stretch in contact runs from an onset (or row 0, continuing) to the first row out of contact
            edges = np.diff(np.concatenate([[was], touching, [False]]).astype(np.int8))
            begins = np.nonzero(edges > 0)[0]
            if was:
                begins = np.r_[0, begins]
            # slots past the contacts found are zero, so the sum is over the geom's contacts
            force = slots[:, :, _NORMAL_FORCE].sum(axis=1)
            for begin, stop in zip(begins, np.nonzero(edges < 0)[0], strict=True):
                self._follow(geom, first_step, slots, force, begin, stop)

    def _follow(self, geom: str, first_step: int, slots: np.ndarray, force: np.ndarray, begin: int, stop: int) -> None:
        """Open or continue the episode in contact over rows ``begin .. stop - 1``; close it if ``stop`` is in the chunk."""
        peak = float(force[begin:stop].max(initial=0.0))
        if geom in self.open:
            start, speed, earlier = self.open.pop(geom)
            peak = max(peak, earlier)
        else:
            start = float((first_step + begin) * self.timestep)
            found = min(int(slots[begin, 0, _FOUND]), WALL_SENSOR_SLOTS)
            # MuJoCo's velocity is the wall's relative to the geom along the normal from the geom: negative on approach
            speed = float(-slots[begin, :found, _NORMAL_VELOCITY].min())
        if stop < len(slots):
            self.closed.append(WallContact(geom=geom, arm=self.arms.get(geom), start=start,
                                           end=float((first_step + stop) * self.timestep), approach_speed=speed,
                                           peak_force=peak))
        else:
            self.open[geom] = (start, speed, peak)

    def finish(self, end: float) -> tuple[WallContact, ...]:
        """Every episode, in order of its start; those still in contact end at ``end`` (s)."""
        still = [WallContact(geom=geom, arm=self.arms.get(geom), start=start, end=end, approach_speed=speed,
                             peak_force=peak) for geom, (start, speed, peak) in self.open.items()]
        return tuple(sorted(self.closed + still, key=lambda episode: episode.start))
