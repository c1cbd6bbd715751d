"""The silo wall in the continuous part of the engine: gaps, forces and event functions.

In the swing plane the wall is the two lines ``x = right`` and ``x = -left``
(:class:`~siro.simulation.engine.records.WallLaw`); the five contact points are those
of :mod:`siro.model.contact_points`. A point's *gap* to a wall is its distance from it,
positive inside the silo; the wall pushes along the inward normal ``n = (-1, 0)``
(right) or ``(1, 0)`` (left) and rubs along ``t = (0, 1)``.

* Compliant contact: a penetration ``d = -gap > 0`` gives the Hunt-Crossley normal
  force ``k d^n + c d^n d'`` (never pulling) and the regularised Coulomb friction
  ``-mu N v / sqrt(v^2 + v0^2)``, applied as the generalised force ``J^T F``.
* Rigid contact: a point resting on the wall adds the constraint that its normal
  acceleration vanishes (with Baumgarte's feedback on the gap and its rate, so the
  point does not drift into the wall); sticking adds the same for the tangential
  acceleration, sliding adds the friction ``-mu N sign(v)`` along the wall. The
  multipliers are the contact forces: the events watch them turn tensile (the point
  leaves) or leave the friction cone (it slips).
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.contact_points import (
    N_POINTS,
    contact_kinematics,
    contact_positions,
    reach,
)
from siro.model.equations import LEAF, constrained_accelerations
from siro.simulation.engine.drive import driven_mass_and_forcing
from siro.simulation.engine.records import (
    HANGING_POINT,
    AWAY,
    COMPRESSION,
    LEAVE_GAP,
    LEAVING,
    LEFT_WALL,
    N_FORCES,
    RESTITUTION,
    RIGHT_WALL,
    SLIDE,
    SLIDING,
    STICKING,
    WALL_FORCES,
    WALL_PHASE,
    WALL_SIDE,
    WALL_SLOTS,
    Mode,
    System,
)

#: How far a point that has just bounced off the wall (or left it) must get from it
#: before a new contact may begin, m; it sits within rounding of the wall, on either
#: side, and an onset at zero gap would see it at once, forever. Until then (LEAVING) a
#: return this much deeper than where it came off is a new contact. At the slowest
#: rebound (``rest_speed``) the point clears it in a microsecond.
CONTACT_DEPTH = 1e-9

#: Baumgarte's rate for a point held on the wall, 1/s: a drift off the wall decays
#: over about 1/BAUMGARTE seconds, far slower than the integrator's error control acts.
BAUMGARTE = 20.0


@numba.njit(**LEAF)
def inward(wall: int) -> float:
    """The ``x`` component of the wall's inward normal."""
    return -1.0 if wall == RIGHT_WALL else 1.0


@numba.njit(**LEAF)
def right_wall(system: System) -> float:
    """The right wall's ``x`` from the hanging point (which a trolley may have moved), m."""
    return system.wall.right - system.drive[HANGING_POINT]


@numba.njit(**LEAF)
def left_wall(system: System) -> float:
    """The left wall's distance from the hanging point, m (the wall is at ``x = -left_wall``)."""
    return system.wall.left + system.drive[HANGING_POINT]


@numba.njit(**LEAF)
def gap(x: float, wall: int, system: System) -> float:
    """Distance of a point at ``x`` from ``wall``, positive inside the silo, m."""
    return right_wall(system) - x if wall == RIGHT_WALL else x + left_wall(system)


@numba.njit(cache=True)
def clear_of_walls(q: np.ndarray, system: System) -> float:
    """A lower bound of every point's gap to either wall, m, from the hook alone.

    No point is further from the hook than :func:`~siro.model.contact_points.reach`,
    so while this is positive no point can touch, and the engine spares itself the
    points' kinematics.
    """
    x_hook = system.p[1] * np.sin(q[0])
    return min(right_wall(system) - x_hook, left_wall(system) + x_hook) - reach(system.p)


@numba.njit(**LEAF)
def on_wall(phase: int) -> bool:
    """Whether a point in ``phase`` is on the wall (sticking or sliding, compressing or restoring)."""
    return phase == STICKING or phase == SLIDING


@numba.njit(**LEAF)
def in_contact(mode: Mode) -> bool:
    """Whether any point is on the wall (any law)."""
    for point in range(N_POINTS):
        if on_wall(mode.ints[WALL_PHASE, point]):
            return True
    return False


@numba.njit(cache=True)
def compliant_force(penetration: float, rate: float, system: System) -> float:
    """Hunt-Crossley normal force on a penetration (m) growing at ``rate`` (m/s), N; never pulling."""
    if penetration <= 0.0:
        return 0.0
    law = system.wall
    power = penetration ** law.exponent
    return max(law.stiffness * power + law.damping * power * rate, 0.0)


@numba.njit(cache=True)
def add_compliant_forces(q: np.ndarray, qd: np.ndarray, system: System, forcing: np.ndarray) -> None:
    """Add the generalised force of every point pressed into the wall to ``forcing``."""
    if clear_of_walls(q, system) > 0.0:
        return
    positions, jacobians, _ = contact_kinematics(q, qd, system.p)
    law = system.wall
    for point in range(N_POINTS):
        for wall in (RIGHT_WALL, LEFT_WALL):
            depth = -gap(positions[point, 0], wall, system)
            if depth <= 0.0:
                continue
            n_x = inward(wall)
            velocity = jacobians[point] @ qd
            normal = compliant_force(depth, -n_x * velocity[0], system)
            slip = velocity[1]
            friction = -law.friction * normal * slip / np.sqrt(slip * slip + law.slip_speed * law.slip_speed)
            forcing += normal * n_x * jacobians[point, 0] + friction * jacobians[point, 1]


@numba.njit(cache=True)
def normal_force(y: np.ndarray, point: int, wall: int, system: System) -> float:
    """Compliant: the normal force of ``wall`` on ``point`` at the state ``y``, N."""
    positions, jacobians, _ = contact_kinematics(y[:4], y[4:], system.p)
    x = positions[point, 0]
    n_x = inward(wall)
    rate = -n_x * (jacobians[point, 0] @ y[4:])
    return compliant_force(-gap(x, wall, system), rate, system)


@numba.njit(cache=True)
def constraint_rows(q: np.ndarray, qd: np.ndarray, system: System, mode: Mode,
                    accelerations: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rigid wall constraints of the points on the wall.

    Returns ``(rows, directions, targets, owners)``: the constraint ``rows[i] . x =
    targets[i]`` on the accelerations ``x = q''`` (``accelerations``; with Baumgarte's
    feedback) or on the rates ``x = q'`` (target 0: the point stays on the wall), the
    generalised direction of each multiplier, and where it goes in the force vector
    (``2 point`` normal, ``2 point + 1`` tangential).
    """
    positions, jacobians, biases = contact_kinematics(q, qd, system.p)
    n_rows = 0
    for point in range(N_POINTS):
        if mode.ints[WALL_PHASE, point] == STICKING:
            n_rows += 2
        elif mode.ints[WALL_PHASE, point] == SLIDING:
            n_rows += 1
    rows = np.empty((n_rows, 4))
    directions = np.empty((n_rows, 4))
    targets = np.zeros(n_rows)
    owners = np.empty(n_rows, dtype=np.int64)
    row = 0
    mu = system.wall.friction
    for point in range(N_POINTS):
        phase = mode.ints[WALL_PHASE, point]
        if not on_wall(phase):
            continue
        wall = mode.ints[WALL_SIDE, point]
        n_x = inward(wall)
        normal = n_x * jacobians[point, 0]
        rows[row] = normal
        owners[row] = 2 * point
        if accelerations:
            rate = normal @ qd
            targets[row] = -n_x * biases[point, 0] - BAUMGARTE * (2.0 * rate + BAUMGARTE * gap(positions[point, 0],
                                                                                              wall, system))
        if phase == SLIDING:
            directions[row] = normal - mu * mode.floats[SLIDE, point] * jacobians[point, 1]
            row += 1
            continue
        directions[row] = normal
        row += 1
        rows[row] = jacobians[point, 1]
        directions[row] = jacobians[point, 1]
        owners[row] = 2 * point + 1
        if accelerations:
            targets[row] = -biases[point, 1] - 2.0 * BAUMGARTE * (jacobians[point, 1] @ qd)
        row += 1
    return rows, directions, targets, owners


@numba.njit(cache=True)
def constraint_solution(mass: np.ndarray, base: np.ndarray, rows: np.ndarray, directions: np.ndarray,
                        targets: np.ndarray, basis: np.ndarray,
                        active: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, residual, multipliers)`` with ``M x = base + directions^T multipliers`` and ``rows x = targets``.

    ``x`` lives on the free structural coordinates (the locked ones held, as in
    :func:`~siro.model.equations.constrained_accelerations`, whose ``residual`` it
    returns: the stop torques, or impulses). The response is linear in the force, so
    the multipliers come from one small solve of the rows against the responses to
    each direction.
    """
    k = basis.shape[1]
    held = np.zeros(k)
    x, residual = constrained_accelerations(mass, base, basis, active, held)
    n = rows.shape[0]
    responses = np.empty((n, 4))
    reactions = np.empty((n, k))
    for j in range(n):
        responses[j], reactions[j] = constrained_accelerations(mass, directions[j], basis, active, held)
    schur = np.empty((n, n))
    rhs = np.empty(n)
    for i in range(n):
        rhs[i] = targets[i] - rows[i] @ x
        for j in range(n):
            schur[i, j] = rows[i] @ responses[j]
    # Redundant constraints (both tips braced on the walls with the arms locked hold
    # more than the free coordinates can move) make the system singular: the forces are
    # then statically indeterminate, and the least-squares solution of least norm is
    # the one taken; otherwise this is the plain solve.
    multipliers = np.linalg.pinv(schur, 1e-12) @ rhs
    for j in range(n):
        x = x + multipliers[j] * responses[j]
        residual = residual + multipliers[j] * reactions[j]
    return x, residual, multipliers


@numba.njit(cache=True)
def held_accelerations(mass: np.ndarray, forcing: np.ndarray, q: np.ndarray, qd: np.ndarray, system: System,
                       active: np.ndarray, mode: Mode) -> tuple[np.ndarray, np.ndarray]:
    """``(qdd, forces)`` with the points on the wall held there (rigid contact).

    ``forces`` holds the stop torques first, then from WALL_FORCES each point's normal
    force and friction force (N).
    """
    rows, directions, targets, owners = constraint_rows(q, qd, system, mode, True)
    qdd, residual, multipliers = constraint_solution(mass, forcing, rows, directions, targets, system.basis,
                                                     active)
    forces = np.zeros(N_FORCES)
    forces[:residual.shape[0]] = residual
    for j in range(owners.shape[0]):
        forces[WALL_FORCES + owners[j]] = multipliers[j]
        point = owners[j] // 2
        if mode.ints[WALL_PHASE, point] == SLIDING:
            forces[WALL_FORCES + owners[j] + 1] = -system.wall.friction * mode.floats[SLIDE, point] * multipliers[j]
    return qdd, forces


@numba.njit(cache=True)
def free_gap_acceleration(y: np.ndarray, point: int, system: System, mode: Mode) -> float:
    """Rigid: the acceleration of ``point``'s gap if it were let go (the others held), m/s^2.

    Positive: it would accelerate off the wall, so it leaves. This, rather than the
    sign of its normal force, decides the contact: where sliding friction makes the
    constrained problem inconsistent (Painleve's paradox) the multiplier's sign lies.
    """
    phase = mode.ints[WALL_PHASE, point]
    mode.ints[WALL_PHASE, point] = AWAY
    q, qd = y[:4], y[4:]
    mass, forcing = driven_mass_and_forcing(y, system)
    if in_contact(mode):
        qdd, _ = held_accelerations(mass, forcing, q, qd, system, mode.active, mode)
    else:
        qdd, _ = constrained_accelerations(mass, forcing, system.basis, mode.active, np.zeros(system.basis.shape[1]))
    mode.ints[WALL_PHASE, point] = phase
    _, jacobians, biases = contact_kinematics(q, qd, system.p)
    return inward(mode.ints[WALL_SIDE, point]) * (jacobians[point, 0] @ qdd + biases[point, 0])


@numba.njit(cache=True)
def wall_slot_values(y: np.ndarray, forces: np.ndarray, system: System, mode: Mode, values: np.ndarray) -> None:
    """Fill the wall's event slots of ``values`` (two per point, from WALL_SLOTS).

    * away from the wall (either law): the penetration past the right wall and past
      the left one (the contact's onset);
    * rigid, just off it (LEAVING): the gap less :data:`CONTACT_DEPTH` (clear of it)
      and how much deeper than where it came off the point is, less that depth
      (back on it);
    * compliant, compressing: the gap's rate (the deepest point); restoring: the gap
      (separation) and minus its rate (compressing again);
    * rigid, on the wall: the gap's acceleration were the point let go (it leaves,
      :func:`free_gap_acceleration`); sticking, the friction force's excess over the
      cone; sliding, minus the velocity along the slide (it stops).
    """
    q = y[:4]
    qd = y[4:]
    if not in_contact(mode):
        clearance = clear_of_walls(q, system)
        if clearance > 0.0:
            # no point can be near: a bound keeps the slots' signs without the kinematics
            values[WALL_SLOTS:] = -clearance
            return
    positions, jacobians, _ = contact_kinematics(q, qd, system.p)
    for point in range(N_POINTS):
        slot = WALL_SLOTS + 2 * point
        phase = mode.ints[WALL_PHASE, point]
        x = positions[point, 0]
        if phase == AWAY:
            values[slot] = -gap(x, RIGHT_WALL, system)
            values[slot + 1] = -gap(x, LEFT_WALL, system)
            continue
        wall = mode.ints[WALL_SIDE, point]
        if phase == LEAVING:
            values[slot] = gap(x, wall, system) - CONTACT_DEPTH
            values[slot + 1] = mode.floats[LEAVE_GAP, point] - CONTACT_DEPTH - gap(x, wall, system)
            continue
        velocity = jacobians[point] @ qd
        if system.contact.compliant:
            rate = inward(wall) * velocity[0]
            if phase == COMPRESSION:
                values[slot] = rate
            elif phase == RESTITUTION:
                values[slot] = gap(x, wall, system)
                values[slot + 1] = -rate
            continue
        normal = forces[WALL_FORCES + 2 * point]
        values[slot] = free_gap_acceleration(y, point, system, mode)
        if phase == STICKING:
            values[slot + 1] = abs(forces[WALL_FORCES + 2 * point + 1]) - system.wall.friction * normal
        else:
            values[slot + 1] = -mode.floats[SLIDE, point] * velocity[1]


@numba.njit(**LEAF)
def state_only(slot: int, system: System, mode: Mode) -> bool:
    """Whether a wall slot depends on the state alone (then sampled inside a step)."""
    phase = mode.ints[WALL_PHASE, (slot - WALL_SLOTS) // 2]
    if system.contact.compliant or phase == AWAY or phase == LEAVING:
        return True
    return slot % 2 == 1 and phase == SLIDING


@numba.njit(cache=True)
def smallest_gap(q: np.ndarray, p: np.ndarray, right: float, left: float) -> float:
    """The smallest gap of any point to the walls at ``x = right`` and ``x = -left``, m (negative: inside)."""
    positions = contact_positions(q, p)
    smallest = np.inf
    for point in range(N_POINTS):
        x = positions[point, 0]
        smallest = min(smallest, right - x, x + left)
    return smallest


@numba.njit(cache=True)
def smallest_gaps(states: np.ndarray, p: np.ndarray, right: float, left: float, shifts: np.ndarray) -> np.ndarray:
    """:func:`smallest_gap` of each row of ``states`` (shape (n, 8)), m, the hanging point
    at ``shifts[i]`` (m, along x; a trolley moves it) for row ``i``."""
    out = np.empty(states.shape[0])
    for i in range(states.shape[0]):
        out[i] = smallest_gap(states[i, :4], p, right - shifts[i], left + shifts[i])
    return out
