"""Run the MuJoCo model and map its state back to the planar angles.

:func:`simulate_mujoco` is the ``--engine mujoco`` counterpart of
:func:`siro.simulation.simulate`: the same options, a
:class:`~siro.simulation.result.SimulationResult` with the same columns, and beside it
a :class:`Result3D` with the full 3-D state.

The planar angles (docs/3d.md): theta is the cable's angle from the downward vertical
and psi the tilt of the top platform's axis, both projected on the plane of the
initial swing (x-z) and counter-clockwise about ``-y`` as in the planar model;
alpha1 and alpha2 are the top platform's arms nearest that plane on the +x and -x
sides. Out of the plane, ``theta_out`` and ``psi_out`` are the same angles projected
on the y-z plane (positive when the hook or the body's lower end moves toward +y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from siro.description import Robot
from siro.description.body3d import Body3D, check_fits
from siro.description.errors import require
from siro.description.silo import Silo, default_silo
from siro.engines.mujoco.model import MujocoSettings, Names, build_spec
from siro.engines.mujoco.wall import (
    ContactTracker,
    WallContacts,
    arm_clearance,
    wall_summary,
)
from siro.simulation.result import (
    STATE_NAMES,
    Event,
    InitialConditions,
    SimulationResult,
)
from siro.simulation.settings import check_between_stops, check_initial
from siro.simulation.simulate import check_sizes

#: An arm must leave its stop by this much (rad) before a return counts as a new hit.
REARM_ANGLE = 1e-3
#: Steps per call of MuJoCo's rollout: long enough to amortise the call, short enough to keep memory small.
CHUNK_STEPS = 10_000


@dataclass(frozen=True)
class Result3D:
    """The full 3-D state of a MuJoCo run, sampled with the planar result.

    Attributes
    ----------
    time : ndarray, shape (n,)
        s.
    qpos : ndarray, shape (n, nq)
        MuJoCo's generalised positions (what the renderer replays).
    body_names : tuple of str
        The bodies of ``body_pos`` and ``body_quat``.
    body_pos, body_quat : ndarray, shapes (n, nbody, 3) and (n, nbody, 4)
        Each body's frame origin (m) and orientation (unit quaternion w, x, y, z).
    arm_names : tuple of str
        The arms of ``arm_angle``: ``top_arm1 .. top_arm3`` then ``bottom_arm*``.
    arm_angle : ndarray, shape (n, n_arms)
        Opening angles, rad.
    cable_tension : ndarray, shape (n,)
        Suspension cable, N.
    cable_stretch : ndarray, shape (n,)
        Extension of the cable beyond its length, m (positive: stretched).
    crawl_tension : ndarray, shape (n, n_crawl)
        Crawling cables, N (empty for the planar-equivalent model).
    theta_out, psi_out : ndarray, shape (n,)
        Out-of-plane cable and top-platform angles, rad.
    yaw : ndarray, shape (n,)
        Top platform's turn about its own axis, rad.
    wall_contacts : ndarray of int, shape (n,)
        Contact points between the robot and the silo wall at each sample (the only
        contacts the model has); the episodes and their metrics are in ``wall``.
    wall : WallContacts
        Every contact episode with the wall and the arms' clearance from it.
    robot_toml : str
        The planar description.
    body3d : dict or None
        The 3-D sections (TOML units), ``None`` for the planar-equivalent model.
    silo_toml : str
        The silo description (its wall is in the full model).
    settings : MujocoSettings
    """

    time: np.ndarray
    qpos: np.ndarray
    body_names: tuple[str, ...]
    body_pos: np.ndarray
    body_quat: np.ndarray
    arm_names: tuple[str, ...]
    arm_angle: np.ndarray
    cable_tension: np.ndarray
    cable_stretch: np.ndarray
    crawl_tension: np.ndarray
    theta_out: np.ndarray
    psi_out: np.ndarray
    yaw: np.ndarray
    wall_contacts: np.ndarray
    wall: WallContacts
    robot_toml: str
    body3d: dict | None
    silo_toml: str
    settings: MujocoSettings


@dataclass(frozen=True)
class MujocoRun:
    """A MuJoCo run: the planar-compatible result and the 3-D state."""

    result: SimulationResult
    state3d: Result3D

    def summary(self) -> dict[str, Any]:
        """:meth:`SimulationResult.summary` with the wall metrics and ``wall_hits`` (:func:`~.wall.wall_summary`)."""
        return {**self.result.summary(), **wall_summary(self.state3d.wall)}


class ModelReader:
    """Derived quantities of a compiled model at a given state (the planar angles among them)."""

    def __init__(self, model: mujoco.MjModel, names: Names) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.names = names
        self.arm_joints = [model.joint(arm).id for arms in names.arms for arm in arms]
        self.arm_qpos = np.array([model.jnt_qposadr[j] for j in self.arm_joints])
        self.arm_qvel = np.array([model.jnt_dofadr[j] for j in self.arm_joints])
        self.planar_arms = self._nearest_arms(names.azimuths)
        self.hook_site = model.site("hook").id
        self.top = model.body("top").id
        cable = model.joint("cable")
        self.cable_qpos = model.jnt_qposadr[cable.id]
        self.cable_qvel = model.jnt_dofadr[cable.id]
        self.crawl = [model.tendon(name).id for name in names.crawl_cables]
        self.bodies = tuple(model.body(i).name for i in range(1, model.nbody))
        self.velocity = np.zeros(6)

    @staticmethod
    def _nearest_arms(azimuths: tuple[float, ...]) -> tuple[int, int]:
        """Indices of the top arms nearest the swing plane on the +x side (alpha1) and -x side (alpha2)."""
        def gap(azimuth: float, target: float) -> float:
            return abs(math.remainder(azimuth - target, 2 * math.pi))

        first = min(range(len(azimuths)), key=lambda k: gap(azimuths[k], 0.0))
        second = min((k for k in range(len(azimuths)) if k != first), key=lambda k: gap(azimuths[k], math.pi))
        return first, second

    def load(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        mujoco.mj_forward(self.model, self.data)

    def planar_state(self) -> np.ndarray:
        """``(theta, psi, alpha1, alpha2, rates)`` of the loaded state, rad and rad/s."""
        data = self.data
        x, _, z = data.site_xpos[self.hook_site]
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_SITE, self.hook_site, self.velocity, 0)
        vx, _, vz = self.velocity[3:]
        up = data.xmat[self.top].reshape(3, 3)[:, 2]
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_BODY, self.top, self.velocity, 0)
        up_rate = np.cross(self.velocity[:3], up)
        state = np.empty(8)
        # theta = atan2(x, -z) and psi = atan2(-u_x, u_z), differentiated
        state[0] = math.atan2(x, -z)
        state[4] = (-z * vx + x * vz) / (x * x + z * z)
        state[1] = math.atan2(-up[0], up[2])
        state[5] = (-up_rate[0] * up[2] + up[0] * up_rate[2]) / (up[0] ** 2 + up[2] ** 2)
        for column, arm in enumerate(self.planar_arms):
            state[2 + column] = data.qpos[self.arm_qpos[arm]]
            state[6 + column] = data.qvel[self.arm_qvel[arm]]
        return state

    def energy(self) -> float:
        return float(self.data.energy[0] + self.data.energy[1])

    def cable_tension(self, settings: MujocoSettings) -> float:
        stretch = self.data.qpos[self.cable_qpos]
        if settings.cable == "inextensible":
            return float(self.data.sensor("cable_tension").data[0])
        rate = self.data.qvel[self.cable_qvel]
        return float(settings.cable_stiffness * stretch + settings.cable_damping * rate)

    def crawl_tensions(self) -> np.ndarray:
        """Each crawling cable's limit force, N (from the active constraint rows)."""
        data = self.data
        tension = np.zeros(len(self.crawl))
        for row in range(data.nefc):
            if data.efc_type[row] == mujoco.mjtConstraint.mjCNSTR_LIMIT_TENDON:
                tension[self.crawl.index(data.efc_id[row])] += data.efc_force[row]
        return tension

    def out_of_plane(self) -> tuple[float, float, float]:
        """``(theta_out, psi_out, yaw)`` of the loaded state, rad."""
        _, y, z = self.data.site_xpos[self.hook_site]
        frame = self.data.xmat[self.top].reshape(3, 3)
        up = frame[:, 2]
        forward = frame[:, 0]
        return math.atan2(y, -z), math.atan2(-up[1], up[2]), math.atan2(forward[1], forward[0])


def pose(reader: ModelReader, robot: Robot, body: Body3D | None, y0: np.ndarray) -> None:
    """Pose the model at the planar state ``y0`` (theta, psi, alpha, rates); loads it into the reader."""
    model, data, planar = reader.model, reader.data, reader.names.planar
    theta, psi, alpha = y0[0], y0[1], y0[2]
    theta_rate, psi_rate = y0[4], y0[5]
    mujoco.mj_resetData(model, data)
    pivot, hook = model.joint("pivot"), model.joint("hook_joint")
    if planar:
        data.qpos[pivot.qposadr[0]] = theta
        data.qpos[hook.qposadr[0]] = psi - theta
        data.qvel[pivot.dofadr[0]] = theta_rate
        data.qvel[hook.dofadr[0]] = psi_rate - theta_rate
    else:
        # a ball joint's angular velocity is in its child frame, which the rotation about y leaves alone
        for joint, angle, rate in ((pivot, theta, theta_rate), (hook, psi - theta, psi_rate - theta_rate)):
            data.qpos[joint.qposadr[0]:joint.qposadr[0] + 4] = (math.cos(angle / 2), 0, -math.sin(angle / 2), 0)
            data.qvel[joint.dofadr[0]:joint.dofadr[0] + 3] = (0, -rate, 0)
    for address in reader.arm_qpos:
        data.qpos[address] = alpha
    if not planar:
        # the bottom platform hangs rigidly below the top one, cables just taut, moving with it
        mujoco.mj_forward(model, data)
        top = reader.top
        frame = data.xmat[top].reshape(3, 3)
        position = data.xpos[top] + frame @ np.array([0.0, 0.0, -body.step])
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, top, velocity, 0)
        free = model.joint("bottom")
        data.qpos[free.qposadr[0]:free.qposadr[0] + 3] = position
        data.qpos[free.qposadr[0] + 3:free.qposadr[0] + 7] = data.xquat[top]
        data.qvel[free.dofadr[0]:free.dofadr[0] + 3] = velocity[3:] + np.cross(velocity[:3], position - data.xpos[top])
        data.qvel[free.dofadr[0] + 3:free.dofadr[0] + 6] = frame.T @ velocity[:3]
    mujoco.mj_forward(model, data)


def simulate_mujoco(
    robot: Robot,
    body: Body3D | None = None,
    *,
    theta0: float = 0.0,
    psi0: float = 0.0,
    theta_rate0: float = 0.0,
    psi_rate0: float = 0.0,
    alpha0: float | None = None,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    settings: MujocoSettings = MujocoSettings(),
    silo: Silo | None = None,
) -> MujocoRun:
    """Simulate the unfolding with MuJoCo.

    Parameters
    ----------
    robot : Robot
        The planar description (cable, hook, damping; the platform and arms of the
        planar-equivalent model).
    body : Body3D, optional
        The full robot (two platforms, six arms, tool, silo wall); ``None`` runs the
        planar-equivalent model (one platform, two arms, motion in the x-z plane).
    theta0, psi0, theta_rate0, psi_rate0 : float
        Initial cable angle and top-platform tilt in the x-z plane (rad) and rates
        (rad/s), as in :func:`siro.simulation.simulate`; the arms start at rest.
    alpha0 : float, optional
        Initial opening angle of every arm, rad; defaults to the release angle.
    duration : float
        s.
    sample_rate : float
        Hz; ``1 / sample_rate`` must be a whole number of timesteps.
    settings : MujocoSettings

    Returns
    -------
    MujocoRun
        ``result`` (columns of :data:`siro.simulation.result.COLUMNS`, ``model =
        "mujoco"``, the shoulder and body hits as events) and ``state3d``.

    Raises
    ------
    ValueError
        On an invalid option, naming it with its value and the rule, or a contact
        law other than the plastic rigid stop (``contact.model = "rigid"``,
        ``restitution = 0``), the one law the joint-limit stops reproduce.
    """
    arms = robot.arms if body is None else body.arms
    # the stops are MuJoCo joint limits tuned to be plastic (docs/3d.md): no other contact law is offered
    require(robot.contact.model == "rigid", "contact.model", robot.contact.model,
            'the mujoco engine has plastic stops: use "rigid"')
    require(robot.contact.restitution == 0.0, "contact.restitution", robot.contact.restitution,
            "the mujoco engine has plastic stops: use 0")
    check_initial(theta0=theta0, psi0=psi0, theta_rate0=theta_rate0, psi_rate0=psi_rate0,
                  duration=duration, sample_rate=sample_rate)
    check_sizes(duration, sample_rate)
    steps_per_sample = round(1.0 / (sample_rate * settings.timestep))
    require(steps_per_sample >= 1 and abs(steps_per_sample * settings.timestep * sample_rate - 1) < 1e-9,
            "sample_rate", sample_rate, f"1/sample_rate must be a whole number of timesteps ({settings.timestep} s)")
    alpha = arms.release_angle if alpha0 is None else float(alpha0)
    check_between_stops("alpha0", alpha, arms.fold_angle, arms.stop_angle)

    silo = silo if silo is not None else default_silo()
    if body is not None:
        check_fits(body, robot, silo)
    spec, names = build_spec(robot, body, settings, silo)
    model = spec.compile()
    reader = ModelReader(model, names)
    y0 = np.array([theta0, psi0, alpha, alpha, theta_rate0, psi_rate0, 0.0, 0.0])
    pose(reader, robot, body, y0)
    samples = int(math.floor(duration * sample_rate * (1 + 1e-12))) + 1
    total_steps = (samples - 1) * steps_per_sample
    recorder = _Recorder(reader, settings, samples, arms.stop_angle, arms.fold_angle)
    recorder.record(reader.data.qpos.copy(), reader.data.qvel.copy())
    tracker = ContactTracker(model, names, reader.planar_arms, settings.timestep)

    spec_bits = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec_bits))
    mujoco.mj_getState(model, reader.data, state, spec_bits)
    work = mujoco.MjData(model)
    nq, nv = model.nq, model.nv
    chunk = CHUNK_STEPS - CHUNK_STEPS % steps_per_sample or steps_per_sample
    done = 0
    while done < total_steps:
        count = min(chunk, total_steps - done)
        states, sensors = rollout.rollout(model, work, state, nstep=count)
        states = states[0]
        qpos, qvel = states[:, 1:1 + nq], states[:, 1 + nq:1 + nq + nv]
        recorder.scan(done, qpos, qvel)
        tracker.scan(done, sensors[0])
        for index in range(steps_per_sample - 1, count, steps_per_sample):
            recorder.record(qpos[index], qvel[index])
        state = states[-1]
        done += count
    # the rollout senses the state each step starts from: the final one is sensed here
    reader.load(state[1:1 + nq], state[1 + nq:1 + nq + nv])
    tracker.scan(total_steps, reader.data.sensordata[None])

    time = np.arange(samples) / sample_rate
    result = SimulationResult(
        time=time, states=np.array(recorder.planar), energy=np.array(recorder.energy),
        events=tuple(recorder.events), robot=robot,
        initial=InitialConditions(theta=theta0, psi=psi0, theta_rate=theta_rate0, psi_rate=psi_rate0, alpha=alpha),
        arms="independent", model="mujoco", solver=settings,
        statistics={"steps": int(total_steps), "timestep": settings.timestep},
        sample_rate=sample_rate, duration=duration,
        silo=None if body is None else silo,  # the planar-equivalent model has no wall
    )
    body_pos, body_quat = np.array(recorder.body_pos), np.array(recorder.body_quat)
    arm_names = tuple(arm for group in names.arms for arm in group)
    arm_bodies = [reader.bodies.index(arm) for arm in arm_names]
    clearance = np.full(samples, np.nan) if body is None else arm_clearance(
        body_pos[:, arm_bodies], body_quat[:, arm_bodies], length=arms.length, thickness=arms.thickness,
        radius=silo.cylinder.diameter / 2, offset=silo.lifting_arm.pivot_offset)
    state3d = Result3D(
        time=time, qpos=np.array(recorder.qpos), body_names=reader.bodies, body_pos=body_pos, body_quat=body_quat,
        arm_names=arm_names, arm_angle=np.array(recorder.arm_angle),
        cable_tension=np.array(recorder.tension), cable_stretch=np.array(recorder.stretch),
        crawl_tension=np.array(recorder.crawl).reshape(samples, len(names.crawl_cables)),
        theta_out=np.array(recorder.out[0::3]), psi_out=np.array(recorder.out[1::3]),
        yaw=np.array(recorder.out[2::3]), wall_contacts=np.array(recorder.contacts),
        wall=WallContacts(episodes=tracker.finish(duration), clearance=clearance), robot_toml=robot.to_toml(),
        body3d=None if body is None else body.to_dict(), silo_toml=silo.to_toml(), settings=settings,
    )
    return MujocoRun(result=result, state3d=state3d)


class _Recorder:
    """Collects the samples and finds the stop hits of the two planar arms step by step."""

    def __init__(self, reader: ModelReader, settings: MujocoSettings, samples: int, stop: float, fold: float) -> None:
        self.reader, self.settings = reader, settings
        self.stops = (stop, fold)
        self.planar: list[np.ndarray] = []
        self.energy: list[float] = []
        self.qpos: list[np.ndarray] = []
        self.body_pos: list[np.ndarray] = []
        self.body_quat: list[np.ndarray] = []
        self.arm_angle: list[np.ndarray] = []
        self.tension: list[float] = []
        self.stretch: list[float] = []
        self.crawl: list[float] = []
        self.out: list[float] = []
        self.contacts: list[int] = []
        self.events: list[Event] = []
        self.armed = np.ones((2, 2), dtype=bool)  # [arm, stop side]
        self.previous: tuple[np.ndarray, np.ndarray] | None = None
        self.pending: list[tuple[int, int, float, np.ndarray, float]] = []

    def record(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        reader = self.reader
        reader.load(qpos, qvel)
        data = reader.data
        self.planar.append(reader.planar_state())
        self.energy.append(reader.energy())
        self.qpos.append(qpos.copy())
        self.body_pos.append(data.xpos[1:].copy())
        self.body_quat.append(data.xquat[1:].copy())
        self.arm_angle.append(qpos[reader.arm_qpos].copy())
        self.tension.append(reader.cable_tension(self.settings))
        self.stretch.append(float(qpos[reader.cable_qpos]))
        self.crawl.extend(reader.crawl_tensions())
        self.out.extend(reader.out_of_plane())
        self.contacts.append(int(data.ncon))

    def _planar_at(self, qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, float]:
        self.reader.load(qpos, qvel)
        return self.reader.planar_state(), self.reader.energy()

    def scan(self, first_step: int, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Find the stop hits of the planar arms in steps ``first_step + 1 ..`` (states ``qpos``, ``qvel``)."""
        reader, dt = self.reader, self.settings.timestep
        for column, arm in enumerate(reader.planar_arms):
            angle = qpos[:, reader.arm_qpos[arm]]
            rate = qvel[:, reader.arm_qvel[arm]]
            self._close_pending(column, rate, qpos, qvel)
            previous_angle = angle[0] if self.previous is None else self.previous[0][reader.arm_qpos[arm]]
            before = np.concatenate([[previous_angle], angle[:-1]])
            for side, sign in ((0, 1.0), (1, -1.0)):
                depth = sign * (angle - self.stops[side])
                depth_before = sign * (before - self.stops[side])
                away = depth < -REARM_ANGLE
                checked = 0
                for step in np.nonzero((depth >= 0) & (depth_before < 0))[0]:
                    armed = self.armed[column, side] or bool(away[checked:step].any())
                    checked = step
                    self.armed[column, side] = False
                    if not armed:
                        continue
                    fraction = -depth_before[step] / (depth[step] - depth_before[step])
                    time = (first_step + step + fraction) * dt
                    if step > 0:
                        state_before, energy = self._planar_at(qpos[step - 1], qvel[step - 1])
                    else:
                        state_before, energy = self._planar_at(*self.previous)
                    self.pending.append((column, side, time, state_before, energy))
                    self._close_pending(column, rate, qpos, qvel, start=step)
                self.armed[column, side] |= bool(away[checked:].any())
        self.previous = (qpos[-1].copy(), qvel[-1].copy())

    def _close_pending(self, column: int, rate: np.ndarray, qpos: np.ndarray, qvel: np.ndarray,
                       start: int = 0) -> None:
        """End an open hit where its compression ends (the arm's rate reverses or stops)."""
        still_open = []
        for entry in self.pending:
            arm, side, time, state_before, energy = entry
            sign = 1.0 if side == 0 else -1.0
            ended = np.nonzero(sign * rate[start:] <= 0)[0] if arm == column else np.array([], int)
            if arm != column or ended.size == 0:
                still_open.append(entry)
                continue
            step = start + ended[0]
            state_after, energy_after = self._planar_at(qpos[step], qvel[step])
            self.events.append(Event(
                time=time, kind="stop_hit", arm=arm + 1, stop="shoulder" if side == 0 else "body",
                state_before=dict(zip(STATE_NAMES, map(float, state_before))),
                state_after=dict(zip(STATE_NAMES, map(float, state_after))),
                energy_lost=energy - energy_after))
        self.pending = still_open
        self.events.sort(key=lambda event: event.time)
