"""Symbolic derivation of the planar equations of motion (maintainers only).

Its equations become compiled code in :mod:`siro.model.generated` through
:mod:`siro.model.codegen` (``python -m siro.model.codegen``). Only these two modules
import sympy; simulations never import them.

Two models are derived, both written as ``M(q) q'' = f(q, q')`` in the four
coordinates ``q = (theta, psi, alpha1, alpha2)``:

* ``rigid_body``: the hook particle, the platform and each arm as rigid bodies with
  their own mass and inertia, arms independent. It is derived twice, with Lagrange's
  equations (:func:`rigid_body_lagrange`) and with Kane's method
  (:func:`rigid_body_kane`); the tests require the two to agree.
* ``paper_eq6``: the paper's Lagrangian, eq. (6), exactly as printed (symmetric arms,
  one opening angle). See ``docs/model.md`` for what is wrong with it.
* ``actuated``: the rigid-body model with the actuators of issue 13 (``driven=True``
  in both methods): the hanging point moves along ``x`` (``x_p``, the lifting arm's
  trolley) and the cable's length ``l`` changes (the winch), both as two more
  coordinates ``q = (theta, psi, alpha1, alpha2, x_p, l)``; a hinge drive applies the
  torque ``tau_i`` between the body and arm ``i`` (positive opens it). The cable's
  tension ``tension`` and the trolley's force ``trolley_force`` are loads of the
  scene, so the last two rows say what the winch and the trolley must supply for a
  prescribed ``x_p(t)``, ``l(t)``; held still, the first four rows are ``rigid_body``.

Conventions (fixed, see ``docs/model.md``): x right, y up, gravity along -y, O0 the
cable pivot at the origin. ``theta`` is the cable angle from the downward vertical,
``psi`` the tilt of the body axis from the vertical (at ``psi = 0`` the body hangs
below the hook O1), both counter-clockwise positive. Arm 1 is hinged at ``+b``, arm 2
at ``-b`` in the body frame; ``alpha_i`` is the opening angle from the body axis
pointing up, growing as the arm falls outward. Potential energy is zero at O0.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
import sympy.physics.mechanics as me

from siro.model.parameters import PARAMETER_NAMES

COORDINATE_NAMES: tuple[str, ...] = ("theta", "psi", "alpha1", "alpha2")
#: The actuated model's two driven coordinates: the hanging point's x (m) and the cable's length (m).
DRIVEN_NAMES: tuple[str, ...] = ("x_p", "l")
#: The actuated model's loads: the hinge drives' torques (N m, positive opens the arm),
#: the cable's tension (N) and the trolley's horizontal force on the hanging point (N).
INPUT_NAMES: tuple[str, ...] = ("tau1", "tau2", "tension", "trolley_force")


@dataclass(frozen=True)
class PlanarSystem:
    """Equations of motion ``mass_matrix * q'' = forcing`` in plain symbols.

    Attributes
    ----------
    mass_matrix : sympy.Matrix, shape (4, 4)
    forcing : sympy.Matrix, shape (4, 1)
        Gravity, velocity-dependent terms and viscous joint damping.
    energy : sympy.Expr
        Kinetic plus potential energy (zero potential at O0's height).
    """

    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    energy: sp.Expr


def parameter_symbols() -> dict[str, sp.Symbol]:
    """Positive real symbols named after :data:`PARAMETER_NAMES`."""
    return {name: sp.Symbol(name, positive=True) for name in PARAMETER_NAMES}


def state_symbols(driven: bool = False) -> tuple[list[sp.Symbol], list[sp.Symbol]]:
    """Plain symbols for the coordinates and their rates (used in generated code);
    with ``driven`` the actuated model's six."""
    names = COORDINATE_NAMES + (DRIVEN_NAMES if driven else ())
    q = [sp.Symbol(name) for name in names]
    qd = [sp.Symbol(f"{name}_dot") for name in names]
    return q, qd


def input_symbols() -> dict[str, sp.Symbol]:
    """Plain symbols named after :data:`INPUT_NAMES`."""
    return {name: sp.Symbol(name) for name in INPUT_NAMES}


class _RigidBodyScene:
    """Frames, points, bodies and loads of the rigid-body model, built once.

    With ``driven`` the hanging point P is at ``(x_p, 0)`` and the cable is ``l`` long,
    both coordinates, and the actuators' loads act; without, P is O0 and the cable is
    the parameter ``cable_length``.
    """

    def __init__(self, driven: bool = False) -> None:
        p = parameter_symbols()
        self.p = p
        names = COORDINATE_NAMES + (DRIVEN_NAMES if driven else ())
        self.q = list(me.dynamicsymbols(" ".join(names)))
        self.qd = [coordinate.diff(me.dynamicsymbols._t) for coordinate in self.q]
        theta, psi, alpha1, alpha2 = self.q[:4]

        n = me.ReferenceFrame("N")
        cable = n.orientnew("C", "Axis", [theta, n.z])
        body = n.orientnew("B", "Axis", [psi, n.z])
        # Rotating the body's up axis by -alpha1 turns it toward +lateral (arm 1's side).
        arm1 = body.orientnew("A1", "Axis", [-alpha1, n.z])
        arm2 = body.orientnew("A2", "Axis", [alpha2, n.z])
        self.n = n

        pivot = me.Point("O0")
        pivot.set_vel(n, 0)
        if driven:
            x_p, length = self.q[4:]
            hanging = pivot.locatenew("P", x_p * n.x)
        else:
            hanging, length = pivot, p["cable_length"]
        up, lateral = body.y, body.x
        points = {
            "hook": hanging.locatenew("O1", -length * cable.y),
        }
        hook = points["hook"]
        points["platform"] = hook.locatenew("CMb", -p["cm_depth"] * up)
        hinge_depth, hinge_offset = p["hinge_depth"], p["hinge_offset"]
        half = p["arm_length"] / 2
        points["arm1"] = hook.locatenew(
            "CMa1", -hinge_depth * up + hinge_offset * lateral + half * arm1.y
        )
        points["arm2"] = hook.locatenew(
            "CMa2", -hinge_depth * up - hinge_offset * lateral + half * arm2.y
        )
        for point in (*points.values(), hanging):
            point.set_vel(n, point.pos_from(pivot).dt(n))

        def rigid(name: str, frame: me.ReferenceFrame, mass: sp.Symbol, inertia: sp.Symbol):
            return me.RigidBody(
                name, points[name], frame, mass, (inertia * me.outer(n.z, n.z), points[name])
            )

        self.bodies = [
            me.Particle("hook", hook, p["hook_mass"]),
            rigid("platform", body, p["platform_mass"], p["platform_inertia"]),
            rigid("arm1", arm1, p["arm_mass"], p["arm_inertia"]),
            rigid("arm2", arm2, p["arm_mass"], p["arm_inertia"]),
        ]
        self.masses = {
            "hook": p["hook_mass"],
            "platform": p["platform_mass"],
            "arm1": p["arm_mass"],
            "arm2": p["arm_mass"],
        }
        self.points = points
        self.pivot = pivot

        # Viscous joint damping as equal and opposite torques on the joined frames;
        # the massless cable frame carries the pivot torque and the hook reaction.
        theta_dot, psi_dot, alpha1_dot, alpha2_dot = self.qd[:4]
        hook_torque = -p["hook_damping"] * (psi_dot - theta_dot) * n.z
        arm1_torque = p["arm_damping"] * alpha1_dot * n.z  # arm1 turns at -alpha1_dot
        arm2_torque = -p["arm_damping"] * alpha2_dot * n.z
        if driven:
            u = input_symbols()
            arm1_torque -= u["tau1"] * n.z  # opening arm 1 turns it clockwise
            arm2_torque += u["tau2"] * n.z
        self.loads = [
            (cable, -p["pivot_damping"] * theta_dot * n.z - hook_torque),
            (body, hook_torque - arm1_torque - arm2_torque),
            (arm1, arm1_torque),
            (arm2, arm2_torque),
        ]
        if driven:  # the cable pulls the hook toward P and P toward the hook
            self.loads += [
                (hook, u["tension"] * cable.y),
                (hanging, -u["tension"] * cable.y + u["trolley_force"] * n.x),
            ]

    def height(self, name: str) -> sp.Expr:
        return self.points[name].pos_from(self.pivot).dot(self.n.y)

    def potential_energy(self) -> sp.Expr:
        g = self.p["gravity"]
        return sum(g * mass * self.height(name) for name, mass in self.masses.items())

    def kinetic_energy(self) -> sp.Expr:
        return sum(body.kinetic_energy(self.n) for body in self.bodies)

    def to_plain(self, expr):
        """Replace the time functions by the plain symbols of the generated code."""
        q, qd = state_symbols(driven=len(self.q) > 4)
        return me.msubs(expr, dict(zip(self.qd, qd)), dict(zip(self.q, q)))


def rigid_body_lagrange(driven: bool = False) -> PlanarSystem:
    """Rigid-body model from Lagrange's equations (gravity through a potential);
    with ``driven`` the actuated model (see the module's docstring)."""
    scene = _RigidBodyScene(driven)
    for body in scene.bodies:
        body.potential_energy = scene.p["gravity"] * body.mass * body.masscenter.pos_from(
            scene.pivot
        ).dot(scene.n.y)
    lagrangian = me.Lagrangian(scene.n, *scene.bodies)
    method = me.LagrangesMethod(
        lagrangian, scene.q, forcelist=scene.loads, frame=scene.n
    )
    method.form_lagranges_equations()
    return PlanarSystem(
        mass_matrix=scene.to_plain(method.mass_matrix),
        forcing=scene.to_plain(method.forcing),
        energy=scene.to_plain(scene.kinetic_energy() + scene.potential_energy()),
    )


def rigid_body_kane(driven: bool = False) -> PlanarSystem:
    """Rigid-body model from Kane's method (gravity as applied forces); with
    ``driven`` the actuated model."""
    scene = _RigidBodyScene(driven)
    u = me.dynamicsymbols(f"u1:{len(scene.q) + 1}")
    kinematics = [ui - qdi for ui, qdi in zip(u, scene.qd)]
    method = me.KanesMethod(scene.n, q_ind=scene.q, u_ind=u, kd_eqs=kinematics)
    g = scene.p["gravity"]
    gravity = [
        (scene.points[name], -g * mass * scene.n.y) for name, mass in scene.masses.items()
    ]
    u_to_qd = dict(zip(u, scene.qd))
    bodies = scene.bodies
    loads = [(where, load.subs(dict(zip(scene.qd, u)))) for where, load in scene.loads]
    method.kanes_equations(bodies, gravity + loads)
    return PlanarSystem(
        mass_matrix=scene.to_plain(method.mass_matrix.subs(u_to_qd)),
        forcing=scene.to_plain(method.forcing.subs(u_to_qd)),
        energy=scene.to_plain(scene.kinetic_energy() + scene.potential_energy()),
    )


def euler_lagrange(
    kinetic: sp.Expr,
    potential: sp.Expr,
    q: list[sp.Symbol],
    qd: list[sp.Symbol],
    generalised_forces: list[sp.Expr],
) -> tuple[sp.Matrix, sp.Matrix]:
    """Lagrange's equations of a Lagrangian written in plain symbols.

    With ``L(q, q')`` and no explicit time, ``d/dt dL/dq' = H q'' + (d/dq dL/dq') q'``
    where ``H`` is the Hessian of ``L`` in ``q'``; so ``H q'' = dL/dq - (d/dq dL/dq') q'
    + Q``.
    """
    lagrangian = kinetic - potential
    momenta = sp.Matrix([lagrangian.diff(v) for v in qd])
    mass = momenta.jacobian(qd)
    forcing = (
        sp.Matrix([lagrangian.diff(c) for c in q])
        - momenta.jacobian(q) * sp.Matrix(qd)
        + sp.Matrix(generalised_forces)
    )
    return mass, forcing


def paper_eq6() -> PlanarSystem:
    """The paper's Lagrangian, eq. (6), as printed, embedded in four coordinates.

    Eq. (6) has one opening angle ``alpha`` (symmetric arms). It is embedded so that
    the symmetric reduction ``J^T M J`` with ``J = [e0, e1, e2 + e3]`` gives back
    exactly the three equations of eq. (6), and the fixed-arm reduction its first two:
    ``alpha = (alpha1 + alpha2) / 2`` and the ``alpha`` row and column are split
    equally between ``alpha1`` and ``alpha2``. The symbols follow the paper:
    ``M`` is the body mass, ``rho = m_a / M``, ``l_a`` half the arm length,
    ``I0 = I_b + 2 I_a`` and ``k0, k1, k2`` as printed under eq. (5).
    """
    p = parameter_symbols()
    (theta, psi, alpha1, alpha2), (theta_dot, psi_dot, alpha1_dot, alpha2_dot) = state_symbols()
    alpha, alpha_dot = sp.symbols("alpha alpha_dot")
    g, l, m = p["gravity"], p["cable_length"], p["hook_mass"]
    m_a, m_b, a, b = p["arm_mass"], p["platform_mass"], p["hinge_depth"], p["hinge_offset"]
    big_m = m_b + 2 * m_a
    rho = m_a / big_m
    l_a = p["arm_length"] / 2
    i_0 = p["platform_inertia"] + 2 * p["arm_inertia"]
    k_0 = 2 * m_a * (b**2 + l_a**2)
    k_1 = 4 * m_b * rho**2 * l_a**2 + 8 * m_a * l_a**2 * rho * (rho - 1)
    k_2 = 2 * b * m_a * l_a  # printed; the rigid bodies give 4 b m_a l_a
    kinetic = (
        sp.Rational(1, 2) * (m + big_m) * l**2 * theta_dot**2
        + sp.Rational(1, 2) * big_m * a**2 * psi_dot**2
        + big_m
        * (
            2 * rho**2 * l_a**2 * (alpha_dot**2 * sp.sin(alpha) ** 2 + psi_dot**2 * sp.cos(alpha) ** 2)
            + 2 * l * rho * l_a * theta_dot
            * (alpha_dot * sp.sin(alpha) * sp.sin(psi - theta) - psi_dot * sp.cos(alpha) * sp.cos(psi - theta))
            + a * l * theta_dot * psi_dot * sp.cos(theta - psi)
            - 2 * a * rho * l_a * psi_dot**2 * sp.cos(alpha)
        )
        + sp.Rational(1, 2) * (i_0 + k_0 + k_1 * sp.cos(alpha) ** 2 + k_2 * sp.sin(alpha)) * psi_dot**2
    )
    potential = -(m + big_m) * g * l * sp.cos(theta) + big_m * g * (
        2 * rho * l_a * sp.cos(alpha) * sp.cos(psi) - a * sp.cos(psi)
    )
    hook_torque = -p["hook_damping"] * (psi_dot - theta_dot)
    forces = [-p["pivot_damping"] * theta_dot - hook_torque, hook_torque, -2 * p["arm_damping"] * alpha_dot]
    mass3, forcing3 = euler_lagrange(
        kinetic, potential, [theta, psi, alpha], [theta_dot, psi_dot, alpha_dot], forces
    )
    split = sp.Matrix([[1, 0, 0], [0, 1, 0], [0, 0, sp.Rational(1, 2)], [0, 0, sp.Rational(1, 2)]])
    symmetric = {alpha: (alpha1 + alpha2) / 2, alpha_dot: (alpha1_dot + alpha2_dot) / 2}
    return PlanarSystem(
        mass_matrix=(split * mass3 * split.T).subs(symmetric),
        forcing=(split * forcing3).subs(symmetric),
        energy=(kinetic + potential).subs(symmetric),
    )
