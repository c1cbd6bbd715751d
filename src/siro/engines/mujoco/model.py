"""The MuJoCo model of SIRO, built in code with ``MjSpec`` from the robot description.

Frames: MuJoCo's z is up; the planar model's plane (x right, y up) is the x-z plane,
so a counter-clockwise planar rotation is a rotation about ``-y``. The cable pivot
O0 is the origin, at the centre of the silo's roof; the silo wall runs from z = 0
down to ``-silo.height``.

Bodies and joints (names in :data:`NAMES`):

* ``cable``: a massless frame turning about the pivot (ball joint; a hinge about
  ``-y`` in the planar-equivalent model, whose angle is theta). The cable's axis is
  its ``-z``. Damping ``damping.pivot`` acts on this joint, as at the planar pivot.
* ``hook``: the hook mass on a slide along the cable axis. The slide's upper limit at
  zero extension makes the cable inextensible (a one-sided constraint: it can go
  slack but not stretch beyond ``solref``'s compliance); the elastic option replaces
  the limit by a spring of ``cable_stiffness``.
* ``top``: the top platform on the hook (ball joint; a hinge about ``-y`` in the
  planar-equivalent model, at angle psi - theta), damping ``damping.hook``.
* ``arm{p}_{k}``: arm k of platform p on a hinge on the platform, its angle the
  opening angle alpha (0 pointing up), limited to [fold_angle, stop_angle]: the
  body and shoulder stops are the joint's limits (see :class:`MujocoSettings`).
* ``bottom``: the bottom platform, free, hung from the top platform's bottom face
  by three crawling cables (spatial tendons with a length limit) between the arms;
  the tool is a point mass welded on its axis.
* the silo wall: a ring of boxes around the axis that the arms and bodies touch; each
  robot geom (named as its body) carries a contact sensor on it (:data:`WALL_SENSOR_FIELDS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from siro.description import Robot
from siro.description.body3d import ARM_COUNT, ARM_SPACING, Body3D
from siro.description.keys import setting, validate_settings
from siro.description.rules import NON_NEGATIVE, POSITIVE, one_of
from siro.description.silo import Silo, default_silo

#: Integrators offered, by MuJoCo's names.
INTEGRATORS: dict[str, mujoco.mjtIntegrator] = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
CABLE_MODELS: tuple[str, ...] = ("inextensible", "elastic")

#: Small rotational inertia given to bodies that are points in the planar model, kg m^2.
POINT_INERTIA = 1e-6
#: Wall segments around the silo axis; a polygon this fine is within 0.2 % of the circle.
WALL_SEGMENTS = 64
#: Robot geoms collide with the wall only (contype/conaffinity bits), never with each other,
#: as in the planar model, where the only contacts are the stops.
ROBOT_BITS, WALL_BITS = (1, 0), (0, 1)
#: Geom groups of the wall: the half toward the renderer's camera (-y) is in a group it does not draw.
WALL_GROUP, HIDDEN_GROUP = 2, 4
#: What a robot geom's wall-contact sensor reports of each contact, in MuJoCo's slot order: how many
#: contacts match, the force in the contact frame (normal first) and the relative velocity at the
#: contact point in that frame (``mj_contactForce`` and ``cvel``, computed inside MuJoCo's step).
WALL_SENSOR_FIELDS: tuple[mujoco.mjtConDataField, ...] = (
    mujoco.mjtConDataField.mjCONDATA_FOUND, mujoco.mjtConDataField.mjCONDATA_FORCE,
    mujoco.mjtConDataField.mjCONDATA_LINVEL)
#: Contacts a sensor reports, largest force first: a capsule meets a box in at most two points
#: and, at a seam, two boxes at once.
WALL_SENSOR_SLOTS = 4
#: MuJoCo's contact-sensor reduction that keeps the contacts of largest force.
_REDUCE_MAXFORCE = 2


@dataclass(frozen=True)
class MujocoSettings:
    """How the description becomes a MuJoCo model and how it is stepped.

    Attributes
    ----------
    timestep : float
        s.
    integrator : {"euler", "implicitfast", "rk4"}
    stop_timeconst, stop_dampratio : float
        ``solref`` of the arms' joint limits (s, dimensionless). MuJoCo's limit is a
        spring-damper on the penetration; a damping ratio well above 1 makes the
        stop plastic (the planar default, restitution 0), see ``docs/3d.md``.
    refsafe : bool
        MuJoCo's clamp of every time constant to at least twice the timestep. Off
        lets ``stop_timeconst`` be the stiffness it says.
    cable : {"inextensible", "elastic"}
        A one-sided limit on the hook's slide (with ``cable_timeconst``), or a spring.
    cable_timeconst : float
        ``solref`` time constant of the inextensible cable's limit (damping ratio 1), s.
    cable_stiffness, cable_damping : float
        The elastic cable: N/m and N s/m along the cable.
    """

    timestep: float = setting(1e-4, POSITIVE, unit="s")
    integrator: str = setting("implicitfast", one_of(tuple(INTEGRATORS)))
    stop_timeconst: float = setting(2e-4, POSITIVE, unit="s")
    stop_dampratio: float = setting(10.0, POSITIVE)
    refsafe: bool = True
    cable: str = setting("inextensible", one_of(CABLE_MODELS))
    cable_timeconst: float = setting(2e-4, POSITIVE, unit="s")
    cable_stiffness: float = setting(1e7, POSITIVE, unit="N/m")
    cable_damping: float = setting(1e4, NON_NEGATIVE, unit="N s/m")

    def __post_init__(self) -> None:
        validate_settings(self, "mujoco.")


@dataclass(frozen=True)
class Names:
    """Element names of a built model, for reading its state back.

    Attributes
    ----------
    planar : bool
        The planar-equivalent model (one platform, two arms, joints in the x-z plane).
    platforms : tuple of str
        ``("top",)`` or ``("top", "bottom")``.
    arms : tuple of tuple of str
        The arm bodies (and hinge joints, same names) of each platform.
    azimuths : tuple of float
        Azimuth of each arm of a platform from the swing plane, rad.
    crawl_cables : tuple of str
        The crawling-cable tendons.
    wall_sensors : tuple of str
        The robot geoms that can touch the silo wall, each with a contact sensor of the
        same name (empty in the planar-equivalent model, which has no wall).
    """

    planar: bool
    platforms: tuple[str, ...]
    arms: tuple[tuple[str, ...], ...]
    azimuths: tuple[float, ...]
    crawl_cables: tuple[str, ...]
    wall_sensors: tuple[str, ...]


@dataclass(frozen=True)
class _Platform:
    """What the builder needs of one platform (planar or 3-D)."""

    mass: float
    inertia: float
    yaw_inertia: float
    cm_depth: float
    height: float
    radius: float


@dataclass(frozen=True)
class _Arm:
    mass: float
    length: float
    inertia: float
    fold: float
    stop: float
    thickness: float
    hinge_depth: float
    hinge_radius: float


def _planar_parts(robot: Robot) -> tuple[_Platform, _Arm, tuple[float, ...]]:
    """The planar robot as one platform with two arms at azimuths 0 and 180 deg."""
    p, a = robot.platform, robot.arms
    radius = max(p.hinge_offset, 0.05)
    platform = _Platform(p.mass, p.inertia, 0.5 * p.mass * radius**2, p.cm_depth, 2 * p.hinge_depth, radius)
    arm = _Arm(a.mass, a.length, a.inertia, a.fold_angle, a.stop_angle, 0.04, p.hinge_depth, p.hinge_offset)
    return platform, arm, (0.0, math.pi)


def _body_parts(body: Body3D) -> tuple[_Platform, _Platform, _Arm, tuple[float, ...]]:
    a = body.arms
    top, bottom = (_Platform(p.mass, p.inertia, p.yaw_inertia, p.cm_depth, body.height, body.radius)
                   for p in (body.top, body.bottom))
    arm = _Arm(a.mass, a.length, a.inertia, a.fold_angle, a.stop_angle, a.thickness, a.hinge_depth,
               a.hinge_radius)
    return top, bottom, arm, a.azimuths()


def _inertial(body: mujoco.MjsBody, mass: float, position, diagonal) -> None:
    body.explicitinertial = True
    body.mass = mass
    body.ipos = np.asarray(position, dtype=float)
    body.inertia = np.asarray(diagonal, dtype=float)


def _robot_geom(body: mujoco.MjsBody, rgba, **kwargs) -> None:
    """The body's one geom, named as the body (a wall contact names what touched)."""
    geom = body.add_geom(name=body.name, contype=ROBOT_BITS[0], conaffinity=ROBOT_BITS[1], rgba=rgba, **kwargs)
    geom.mass = 0.0


def _add_platform(parent: mujoco.MjsBody, name: str, part: _Platform, arm: _Arm,
                  azimuths: tuple[float, ...], settings: MujocoSettings, damping: float,
                  planar: bool) -> tuple[mujoco.MjsBody, tuple[str, ...]]:
    """A platform body with its arms; its frame origin is the centre of its top face."""
    body = parent.add_body(name=name)
    _inertial(body, part.mass, (0, 0, -part.cm_depth), (part.inertia, part.inertia, part.yaw_inertia))
    _robot_geom(body, (0.55, 0.6, 0.7, 1), type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                size=(part.radius, part.height / 2, 0), pos=(0, 0, -part.height / 2))
    names = []
    for k, azimuth in enumerate(azimuths):
        outward = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
        arm_body = body.add_body(name=f"{name}_arm{k + 1}",
                                 pos=arm.hinge_radius * outward + np.array([0, 0, -arm.hinge_depth]))
        _inertial(arm_body, arm.mass, (0, 0, arm.length / 2), (arm.inertia, arm.inertia, POINT_INERTIA))
        # rotating the up axis toward `outward` is a rotation about z x outward
        axis = np.cross([0.0, 0.0, 1.0], outward)
        joint = arm_body.add_joint(name=f"{name}_arm{k + 1}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                                   range=(arm.fold, arm.stop), damping=damping)
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.solref_limit = (settings.stop_timeconst, settings.stop_dampratio)
        _robot_geom(arm_body, (0.85, 0.45, 0.2, 1), type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                    size=(arm.thickness, 0, 0), fromto=(0, 0, 0, 0, 0, arm.length))
        names.append(arm_body.name)
    return body, tuple(names)


def _rotation_joint(body: mujoco.MjsBody, name: str, planar: bool, damping: float, pos=(0.0, 0.0, 0.0)) -> None:
    """A hinge about -y (planar, counter-clockwise in the x-z plane) or a ball joint."""
    kind = mujoco.mjtJoint.mjJNT_HINGE if planar else mujoco.mjtJoint.mjJNT_BALL
    body.add_joint(name=name, type=kind, axis=(0, -1, 0), damping=damping, pos=pos)


def _add_wall(spec: mujoco.MjSpec, radius: float, height: float, offset: float) -> None:
    """The cylinder's 64 boxes around the silo axis, ``offset`` left of the cable pivot (``lifting_arm.pivot_offset``)."""
    thickness = 0.1
    half_width = (radius + thickness) * math.tan(math.pi / WALL_SEGMENTS)
    for k in range(WALL_SEGMENTS):
        angle = 2 * math.pi * k / WALL_SEGMENTS
        centre = (radius + thickness / 2) * np.array([math.cos(angle), math.sin(angle), 0.0])
        centre[0] -= offset
        centre[2] = -height / 2
        spec.worldbody.add_geom(
            name=f"wall{k}", type=mujoco.mjtGeom.mjGEOM_BOX, size=(thickness / 2, half_width, height / 2),
            pos=centre, quat=(math.cos(angle / 2), 0, 0, math.sin(angle / 2)),
            contype=WALL_BITS[0], conaffinity=WALL_BITS[1], rgba=(0.7, 0.7, 0.65, 1),
            group=HIDDEN_GROUP if math.sin(angle) < 0 else WALL_GROUP)


def _add_wall_sensors(spec: mujoco.MjSpec) -> tuple[str, ...]:
    """A contact sensor on every robot geom; robot geoms touch nothing but the wall, so any contact is one."""
    geoms = tuple(geom.name for geom in spec.geoms if (geom.contype, geom.conaffinity) == ROBOT_BITS)
    fields = sum(1 << int(field) for field in WALL_SENSOR_FIELDS)
    for geom in geoms:
        sensor = spec.add_sensor(name=geom, type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_GEOM,
                                 objname=geom)
        sensor.intprm = (fields, _REDUCE_MAXFORCE, WALL_SENSOR_SLOTS)
    return geoms


def build_spec(robot: Robot, body: Body3D | None, settings: MujocoSettings,
               silo: Silo | None = None) -> tuple[mujoco.MjSpec, Names]:
    """Build the model as an ``MjSpec`` (compile it with ``spec.compile()``).

    Parameters
    ----------
    robot : Robot
        The planar description: gravity, cable, hook, damping; with ``body = None``
        also the platform and the two arms of the planar-equivalent model.
    body : Body3D or None
        The full robot's 3-D description, or ``None`` for the planar-equivalent
        model (one platform, two arms at azimuths 0 and 180 deg, every joint a hinge
        about ``-y`` so that the motion stays in the x-z plane).
    settings : MujocoSettings
    silo : Silo, optional
        The silo whose wall the full robot can touch (default: the built-in default
        silo, :func:`siro.description.silo.default_silo`).

    Returns
    -------
    (MjSpec, Names)
    """
    planar = body is None
    spec = mujoco.MjSpec()
    spec.modelname = "siro_planar_equivalent" if planar else "siro"
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.degree = False  # joint ranges in radians
    spec.option.timestep = settings.timestep
    spec.option.integrator = INTEGRATORS[settings.integrator]
    spec.option.gravity = (0.0, 0.0, -robot.gravity)
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    if not settings.refsafe:
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_REFSAFE
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960

    spec.worldbody.add_light(name="lamp", pos=(0, -4, 1), dir=(0, 0.6, -0.8), diffuse=(0.8, 0.8, 0.8))
    cable = spec.worldbody.add_body(name="cable")
    _inertial(cable, 1e-9, (0, 0, 0), (POINT_INERTIA,) * 3)
    _rotation_joint(cable, "pivot", planar, robot.damping.pivot)
    hook = cable.add_body(name="hook", pos=(0, 0, -robot.cable.length))
    _inertial(hook, robot.cable.hook_mass, (0, 0, 0), (POINT_INERTIA,) * 3)
    # positive slide = stretch along the cable (-z of the cable frame)
    slide = hook.add_joint(name="cable", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=(0, 0, -1))
    if settings.cable == "inextensible":
        slide.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        slide.range = (-robot.cable.length, 0.0)
        slide.solref_limit = (settings.cable_timeconst, 1.0)
    else:
        slide.stiffness = settings.cable_stiffness
        slide.damping = settings.cable_damping
    spec.worldbody.add_site(name="pivot")
    hook.add_site(name="hook")
    _robot_geom(hook, (0.2, 0.2, 0.2, 1), type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(0.05, 0, 0))
    rope = spec.add_tendon(name="rope", width=0.01, rgba=(0.1, 0.1, 0.1, 1))
    rope.wrap_site("pivot")
    rope.wrap_site("hook")

    if planar:
        top_part, arm, azimuths = _planar_parts(robot)
        attach = (0.0, 0.0)
    else:
        top_part, bottom_part, arm, azimuths = _body_parts(body)
        attach = (body.attachment.x, body.attachment.y)
    top, top_arms = _add_platform(hook, "top", top_part, arm, azimuths, settings, robot.damping.arms, planar)
    # the hook joint sits at the attachment point of the top face
    top.pos = (-attach[0], -attach[1], 0.0)
    _rotation_joint(top, "hook_joint", planar, robot.damping.hook, pos=(attach[0], attach[1], 0.0))
    arms = [top_arms]
    platforms = ["top"]
    crawl: list[str] = []
    if not planar:
        bottom, bottom_arms = _add_platform(spec.worldbody, "bottom", bottom_part, arm, azimuths, settings,
                                            robot.damping.arms, planar)
        bottom.pos = (-attach[0], -attach[1], -robot.cable.length - body.step)
        bottom.add_freejoint(name="bottom")
        if body.tool.mass > 0:
            tool = bottom.add_body(name="tool", pos=(0, 0, -body.tool.depth))
            _inertial(tool, body.tool.mass, (0, 0, 0), (POINT_INERTIA,) * 3)
            _robot_geom(tool, (0.3, 0.3, 0.3, 1), type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(0.08, 0, 0))
        for k in range(ARM_COUNT):
            # between the arms, on the rim
            azimuth = body.arms.azimuth + (k + 0.5) * ARM_SPACING
            rim = body.radius * np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
            top.add_site(name=f"crawl_top{k}", pos=rim + np.array([0, 0, -body.height]))
            bottom.add_site(name=f"crawl_bottom{k}", pos=rim)
            tendon = spec.add_tendon(name=f"crawl{k}", width=0.008, rgba=(0.1, 0.1, 0.1, 1))
            tendon.wrap_site(f"crawl_top{k}")
            tendon.wrap_site(f"crawl_bottom{k}")
            tendon.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            tendon.range = (0.0, body.crawl_cable_length())
            tendon.solref_limit = (settings.cable_timeconst, 1.0)
            crawl.append(tendon.name)
        arms.append(bottom_arms)
        platforms.append("bottom")
        silo = silo if silo is not None else default_silo()
        _add_wall(spec, silo.radius, silo.cylinder.height, silo.lifting_arm.pivot_offset)
    if settings.cable == "inextensible":
        spec.add_sensor(name="cable_tension", type=mujoco.mjtSensor.mjSENS_JOINTLIMITFRC, objname="cable",
                        objtype=mujoco.mjtObj.mjOBJ_JOINT)
    wall_sensors = () if planar else _add_wall_sensors(spec)
    names = Names(planar=planar, platforms=tuple(platforms), arms=tuple(arms), azimuths=tuple(azimuths),
                  crawl_cables=tuple(crawl), wall_sensors=wall_sensors)
    return spec, names
