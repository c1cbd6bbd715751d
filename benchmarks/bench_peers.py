"""Peers benchmark: siro against heyoka (Taylor method, LLVM JIT) at matched accuracy.

Issue 12 asks whether siro is as fast as the fastest ODE tool a user could pick
instead. This script measures both in one process on four workloads (default robot,
free space: ``wall=False``, ``psi0 = 0``, arms released at rest from the release
angle, 20 s):

* **W-A** fixed arms, ``theta0 = 2.5 deg``, 100 Hz output; error targets 1e-6 and
  1e-9 rad.
* **W-B** symmetric arms: the opening and the plastic stop impact, then the locked
  double pendulum; 1e-9 rad on the 100 Hz grid, and the same run with the final
  state only.
* **W-C** 1,000 W-B runs, ``theta0`` evenly over [0, 6] deg, 1e-8 rad at 20 s (final
  state), one core: siro's batch engine (``siro.simulation.batch.run_batch``, what
  the sweeps call) against heyoka scalar (a Python loop) and heyoka's batch mode
  (``taylor_adaptive_batch``, 4 lanes).
* **W-D** W-C with independent arms, siro only: its cost per run against W-C's.

The error of a run is the largest ``|theta - ref|`` and ``|psi - ref|`` over its
output samples (W-C, W-D: over the final states of the runs; W-D leaves out the
few whose number of stop hits differs from the reference's), the reference being
siro at ``rtol = 1e-13, atol = 1e-15``; heyoka's own tight run (``tol = 1e-15``)
is checked against it. Each side gets the cheapest setting of its tolerance ladder
that meets the target (siro: the ``rtol, atol`` with the fewest right-hand-side
evaluations; heyoka: the loosest ``tol``), then the best of N warm calls is its
time, the two sides taking turns. siro is measured through its public API only
(``siro.simulate``, ``batch_case`` and ``run_batch``); heyoka's equations are built
here from siro's own derivation (``siro.model.derivation.rigid_body_lagrange``)
restricted to the structural basis, trig-simplified, with the robot's parameter
values substituted, and converted with ``heyoka.from_sympy``; W-B's hybrid logic
(terminal event at the stop, plastic momentum map, locked system) is written here.

Run ``python benchmarks/bench_peers.py [--quick] [--json PATH]``; it needs the
``bench`` extra (heyoka) and sympy. See ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bench_core  # best_of, machine and source descriptions, JSON of numpy values

THETA0_DEG = 2.5
DURATION = 20.0
SAMPLE_RATE = 100.0
FINAL_ONLY_RATE = 1.0 / DURATION  # samples at 0 and 20 s only
REFERENCE_RTOL = 1e-13
REFERENCE_ATOL = 1e-15
HEYOKA_TIGHT = 1e-15

W_A_TARGETS = (1e-6, 1e-9)
W_B_TARGET = 1e-9
W_C_TARGET = 1e-8
W_C_THETA_DEG = (0.0, 6.0)
BATCH_LANES = 4
CHUNK = 100  # runs per timed call of W-C and W-D (a multiple of BATCH_LANES)

# the ladders, loosest first; siro's rtol must lie in [1e-14, 1)
SIRO_RTOLS = tuple(10.0 ** -k for k in range(4, 13))  # 1e-4 .. 1e-12, looser than the reference
SIRO_ATOL_RATIOS = (1.0, 1e-2)
HEYOKA_TOLS = tuple(10.0 ** -k for k in range(4, 16))


@dataclass(frozen=True)
class Repeats:
    """How often each thing is run (``--quick`` lowers them)."""

    single: int  # best-of for one run (W-A, W-B), final timing
    batch: int  # best-of for each chunk of a W-C / W-D batch
    runs: int  # W-C / W-D runs
    subset: int  # runs on which the W-C / W-D ladders are scanned


FULL = Repeats(single=50, batch=2, runs=1000, subset=100)
QUICK = Repeats(single=10, batch=2, runs=200, subset=40)


def max_angle_error(states: np.ndarray, reference: np.ndarray) -> float:
    """Largest ``|theta - ref|`` or ``|psi - ref|`` (rad); columns 0 and 1 are theta and psi."""
    return float(np.max(np.abs(np.asarray(states)[..., :2] - np.asarray(reference)[..., :2])))


def cheapest(candidates: Sequence[Any], error: Callable[[Any], float], cost: Callable[[Any], float],
             target: float) -> tuple[Any, list[dict]]:
    """The candidate of least ``cost`` among those whose ``error`` meets ``target``.

    Returns ``(chosen, scan)``, ``scan`` listing every candidate's error and (where it
    met the target) cost; ``chosen`` is None when none met it.
    """
    scan, best, best_cost = [], None, math.inf
    for candidate in candidates:
        e = error(candidate)
        entry = {"setting": candidate, "error": e}
        if e <= target:
            c = cost(candidate)
            entry["cost"] = c
            if c < best_cost:
                best, best_cost = candidate, c
        scan.append(entry)
    return best, scan


# --------------------------------------------------------------------------- heyoka's model


class HeyokaModel:
    """siro's rigid-body equations as heyoka expressions, for fixed, symmetric and locked arms.

    The 4-coordinate ``M(q) q'' = f`` of ``rigid_body_lagrange()`` is restricted to the
    symmetric basis ``J = [e0, e1, e2 + e3]`` (``alpha1 = alpha2 = alpha``): ``J^T M J``
    and ``J^T f``, each entry expanded and trig-simplified once with the parameters as
    symbols, then checked against the unsimplified restriction at random states. The
    fixed and locked 2-DOF systems are its theta-psi block at a constant ``alpha``
    (``J = [e0, e1]`` is the first two columns of the symmetric basis, so the block is
    exactly ``J^T M J`` of the fixed basis). The robot's parameter values are
    substituted before the conversion to heyoka (constants folded at build time).
    """

    def __init__(self, robot) -> None:
        import heyoka as hy
        import sympy as sp

        from siro.model import derivation
        from siro.model.parameters import PARAMETER_NAMES, parameter_vector

        self.timings: dict[str, float] = {}
        start = time.perf_counter()
        system = derivation.rigid_body_lagrange()
        self.timings["derivation_s"] = time.perf_counter() - start

        q, qd = derivation.state_symbols()
        alpha, alpha_dot = sp.symbols("alpha alpha_dot")
        basis = sp.Matrix([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 1]])
        symmetric = {q[2]: alpha, q[3]: alpha, qd[2]: alpha_dot, qd[3]: alpha_dot}
        raw_mass = (basis.T * system.mass_matrix * basis).subs(symmetric)
        raw_forcing = (basis.T * system.forcing).subs(symmetric)
        start = time.perf_counter()
        mass = raw_mass.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
        forcing = raw_forcing.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
        self.timings["trigsimp_s"] = time.perf_counter() - start

        values = {derivation.parameter_symbols()[name]: float(v)
                  for name, v in zip(PARAMETER_NAMES, parameter_vector(robot), strict=True)}
        self.coordinates = (q[0], q[1], alpha, qd[0], qd[1], alpha_dot)  # theta, psi, alpha and rates
        self.simplification_error = self._check(raw_mass, raw_forcing, mass, forcing, values)
        self.mass = mass.subs(values)
        self.forcing = forcing.subs(values)
        self.stop = float(robot.arms.stop_angle)
        self.release = float(robot.arms.release_angle)
        self.hy = hy
        start = time.perf_counter()
        self.vars3 = hy.make_vars("theta", "psi", "alpha", "theta_dot", "psi_dot", "alpha_dot")
        self.vars2 = hy.make_vars("theta", "psi", "theta_dot", "psi_dot")
        self.symmetric = self._symmetric_system()
        self.fixed = self._two_dof_system(self.release)
        self.locked = self._two_dof_system(self.stop)
        self.impact = self._impact_map()
        self.timings["to_heyoka_s"] = time.perf_counter() - start

    def _check(self, raw_mass, raw_forcing, mass, forcing, values: dict) -> float:
        """Largest relative difference of the simplified equations from the raw ones at 20 random states."""
        import sympy as sp

        symbols = list(self.coordinates) + list(values)
        rng = np.random.default_rng(12)
        raw = sp.lambdify(symbols, list(raw_mass) + list(raw_forcing), modules="math")
        simple = sp.lambdify(symbols, list(mass) + list(forcing), modules="math")
        worst = 0.0
        for _ in range(20):
            state = list(rng.uniform(-2.0, 2.0, 6)) + list(values.values())
            a, b = np.array(raw(*state)), np.array(simple(*state))
            worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(a))))))
        return worst

    def _entries(self, matrix, variables: dict) -> list[list]:
        """Every entry of a sympy ``matrix`` as a heyoka expression (``variables``: sympy symbol -> heyoka var)."""
        hy = self.hy
        return [[hy.from_sympy(matrix[i, j], variables) for j in range(matrix.shape[1])]
                for i in range(matrix.shape[0])]

    def _symmetric_system(self) -> list[tuple]:
        """The 3-DOF (theta, psi, alpha) system; accelerations by a generated LDL^T solve."""
        x = self.vars3
        variables = dict(zip(self.coordinates, x, strict=True))
        m = self._entries(self.mass, variables)
        f = [row[0] for row in self._entries(self.forcing, variables)]
        acceleration = ldl_solve(m, f)
        return [(x[k], x[k + 3]) for k in range(3)] + [(x[k + 3], acceleration[k]) for k in range(3)]

    def _two_dof_block(self, alpha_value: float, variables: dict) -> tuple[list[list], list]:
        """The theta-psi block of the mass matrix and forcing at a constant ``alpha``, as heyoka expressions."""
        sub = {self.coordinates[2]: alpha_value, self.coordinates[5]: 0}
        m = self._entries(self.mass[:2, :2].subs(sub), variables)
        f = [row[0] for row in self._entries(self.forcing[:2, :].subs(sub), variables)]
        return m, f

    def _two_dof_system(self, alpha_value: float) -> list[tuple]:
        """The theta-psi system with both arms held at ``alpha_value``; 2x2 solved by Cramer's rule."""
        x = self.vars2
        variables = {self.coordinates[0]: x[0], self.coordinates[1]: x[1],
                     self.coordinates[3]: x[2], self.coordinates[4]: x[3]}
        m, f = self._two_dof_block(alpha_value, variables)
        return [(x[0], x[2]), (x[1], x[3])] + list(zip(x[2:], cramer2(m, f), strict=True))

    def _impact_map(self):
        """Compiled plastic impact at the stop: (theta, psi, alpha, rates) -> (theta_dot, psi_dot) after.

        The impulse acts along alpha only, so the generalised momenta of theta and psi
        (rows 0 and 1 of the reduced mass matrix times the rates) are kept and
        ``alpha_dot`` becomes 0: ``M[:2, :2] u_after = M[:2, :] u_before``.
        """
        hy = self.hy
        x = self.vars3
        m = self._entries(self.mass, dict(zip(self.coordinates, x, strict=True)))
        momentum = [m[i][0] * x[3] + m[i][1] * x[4] + m[i][2] * x[5] for i in range(2)]
        after = cramer2([row[:2] for row in m[:2]], momentum)
        return hy.cfunc(after, vars=list(x))


def cramer2(m: list[list], b: list) -> list:
    """``m^-1 b`` for a 2x2 ``m`` of heyoka expressions (one reciprocal of the determinant)."""
    inverse_det = 1.0 / (m[0][0] * m[1][1] - m[0][1] * m[1][0])
    return [(m[1][1] * b[0] - m[0][1] * b[1]) * inverse_det, (m[0][0] * b[1] - m[1][0] * b[0]) * inverse_det]


def ldl_solve(m: list[list], b: list) -> list:
    """``m^-1 b`` for a symmetric ``m`` of heyoka expressions, by an unrolled LDL^T factorisation.

    One reciprocal per pivot; in heyoka's Taylor decomposition this was slightly
    cheaper than the adjugate formula with one reciprocal of the determinant (W-B's
    opening to the stop, tol 1e-9: 0.019 against 0.025 ms, measured once by hand).
    """
    n = len(b)
    lower = [[None] * n for _ in range(n)]
    d, inverse_d = [None] * n, [None] * n
    for i in range(n):
        for j in range(i):
            s = m[i][j]
            for k in range(j):
                s = s - lower[i][k] * lower[j][k] * d[k]
            lower[i][j] = s * inverse_d[j]
        d[i] = m[i][i]
        for k in range(i):
            d[i] = d[i] - lower[i][k] * lower[i][k] * d[k]
        inverse_d[i] = 1.0 / d[i]
    z = list(b)
    for i in range(n):
        for k in range(i):
            z[i] = z[i] - lower[i][k] * z[k]
    x = [None] * n
    for i in reversed(range(n)):
        x[i] = z[i] * inverse_d[i]
        for k in range(i + 1, n):
            x[i] = x[i] - lower[k][i] * x[k]
    return x


# --------------------------------------------------------------------------- heyoka's runs


class HeyokaRuns:
    """heyoka's integrators for the workloads, built once per (kind, tol, lanes), and their runs.

    Kinds: ``"fixed"`` (2-DOF, arms at the release angle), ``"opening"`` (3-DOF
    symmetric arms with a terminal event at ``alpha = stop``, rising) and ``"locked"``
    (2-DOF, arms at the stop). Compact mode off, every other option at heyoka's default.
    """

    def __init__(self, model: HeyokaModel) -> None:
        import heyoka as hy

        self.hy = hy
        self.model = model
        self._built: dict[tuple, Any] = {}
        self.build_seconds: dict[str, float] = {}
        self.event_outcome = hy.taylor_outcome(-1)  # terminal event 0 stopped the integration

    def _construct(self, kind: str, tol: float, lanes: int):
        """A new integrator of ``kind`` (scalar for one lane, batch mode for more), state zero."""
        hy, model = self.hy, self.model
        system = {"fixed": model.fixed, "opening": model.symmetric, "locked": model.locked}[kind]
        size = len(system)
        options: dict[str, Any] = {"tol": tol, "compact_mode": False}
        if kind == "opening":
            event = hy.t_event if lanes == 1 else hy.t_event_batch
            options["t_events"] = [event(model.vars3[2] - model.stop, direction=hy.event_direction.positive)]
        if lanes == 1:
            return hy.taylor_adaptive(system, [0.0] * size, **options)
        return hy.taylor_adaptive_batch(system, np.zeros((size, lanes)), **options)

    def integrator(self, kind: str, tol: float, lanes: int = 1):
        """The integrator, constructed on first use (heyoka's JIT caches may serve it)."""
        key = (kind, tol, lanes)
        if key not in self._built:
            start = time.perf_counter()
            self._built[key] = self._construct(kind, tol, lanes)
            self.build_seconds[f"{kind} tol={tol:g} lanes={lanes}"] = time.perf_counter() - start
        return self._built[key]

    def cold_jit(self, kind: str, tol: float, lanes: int = 1) -> float:
        """Seconds to construct the integrator with heyoka's in-memory and on-disk JIT caches off."""
        state = self.hy.llvm_state
        enabled = state.get_diskcache_enabled()
        state.clear_memcache()
        state.set_diskcache_enabled(False)
        try:
            start = time.perf_counter()
            self._construct(kind, tol, lanes)
            return time.perf_counter() - start
        finally:
            state.set_diskcache_enabled(enabled)

    def initial(self, theta0: float) -> list[float]:
        """The 3-DOF initial state: arms at rest at the release angle."""
        return [theta0, 0.0, self.model.release, 0.0, 0.0, 0.0]

    def fixed_grid(self, tol: float, grid: np.ndarray, theta0: float) -> np.ndarray:
        """W-A: the states (theta, psi, rates) on ``grid``."""
        ta = self.integrator("fixed", tol)
        ta.time = 0.0
        ta.state[:] = (theta0, 0.0, 0.0, 0.0)
        outcome, *_, states = ta.propagate_grid(grid)
        if outcome != self.hy.taylor_outcome.time_limit:
            raise RuntimeError(f"heyoka W-A stopped with {outcome}")
        return states

    def _impact(self, state: np.ndarray, locked) -> None:
        """Set ``locked``'s state from the opening's state at the stop (plastic impact)."""
        locked.state[:2] = state[:2]
        locked.state[2:] = self.model.impact(state)

    def _open(self, ta, theta0: float, run: Callable) -> Any:
        """Reset the opening integrator ``ta`` to ``theta0`` and ``run`` it; it must end at the stop."""
        ta.time = 0.0
        ta.state[:] = self.initial(theta0)
        result = run(ta)
        if result[0] != self.event_outcome:
            raise RuntimeError(f"heyoka's opening ended with {result[0]}, not at the stop")
        return result

    def hybrid_grid(self, tol: float, grid: np.ndarray, theta0: float) -> tuple[np.ndarray, float, np.ndarray]:
        """W-B on ``grid``: ``(states (theta, psi, ...), event time, state just after the impact)``."""
        ta, locked = self.integrator("opening", tol), self.integrator("locked", tol)
        before = self._open(ta, theta0, lambda t: t.propagate_grid(grid))[-1]
        event_time = ta.time
        locked.time = event_time
        self._impact(ta.state, locked)
        after_state = locked.state.copy()
        # the rest of the grid, from the impact (propagate_grid starts at the current time)
        rest = grid[before.shape[0]:]
        after = locked.propagate_grid(np.concatenate(([event_time], rest)))[-1][1:]
        return np.vstack((before[:, :2], after[:, :2])), event_time, after_state

    def hybrid_final(self, tol: float, theta0: float) -> np.ndarray:
        """W-B, final state only: ``(theta, psi, theta_dot, psi_dot)`` at 20 s."""
        ta, locked = self.integrator("opening", tol), self.integrator("locked", tol)
        self._open(ta, theta0, lambda t: t.propagate_until(DURATION))
        locked.time = ta.time
        self._impact(ta.state, locked)
        locked.propagate_until(DURATION)
        return locked.state.copy()

    def loop_final(self, tol: float, thetas: np.ndarray) -> np.ndarray:
        """W-C in scalar mode: one run after the other, final states, shape (n, 4)."""
        return np.array([self.hybrid_final(tol, theta0) for theta0 in thetas])

    def batch_final(self, tol: float, thetas: np.ndarray, lanes: int = BATCH_LANES) -> np.ndarray:
        """W-C in batch mode, ``lanes`` runs in lock step; final states, shape (n, 4).

        A terminal event stops the whole batch when it triggers in any lane, so the
        opening is resumed with the lanes already at their stop held in place (their
        target time is their own time) until every lane has reached it; then the
        locked batch starts each lane at its own impact time and runs to 20 s.
        """
        hy = self.hy
        ta, locked = self.integrator("opening", tol, lanes), self.integrator("locked", tol, lanes)
        n = len(thetas)
        padded = np.concatenate((thetas, np.full(-n % lanes, thetas[-1])))
        out = np.empty((padded.size, 4))
        zeros = np.zeros(lanes)
        for start in range(0, padded.size, lanes):
            ta.set_time(zeros)
            ta.state[:] = 0.0
            ta.state[0] = padded[start:start + lanes]
            ta.state[2] = self.model.release
            done = np.zeros(lanes, dtype=bool)
            at_stop = np.empty((6, lanes))
            while not done.all():
                ta.propagate_until(np.where(done, ta.time, DURATION))
                for lane, result in enumerate(ta.propagate_res):
                    if done[lane]:
                        continue
                    if result[0] == self.event_outcome:
                        done[lane] = True
                        at_stop[:, lane] = ta.state[:, lane]
                    elif result[0] != hy.taylor_outcome.success:
                        raise RuntimeError(f"heyoka batch lane {lane} ended with {result[0]}, not at the stop")
            locked.set_time(ta.time)
            self._impact(at_stop, locked)
            locked.propagate_until(DURATION)
            out[start:start + lanes] = locked.state.T
        return out[:n]


# --------------------------------------------------------------------------- siro's runs


def siro_settings() -> list[tuple[float, float]]:
    """siro's ladder: ``(rtol, atol)`` for each rtol and atol ratio, loosest first."""
    return [(rtol, rtol * ratio) for rtol in SIRO_RTOLS for ratio in SIRO_ATOL_RATIOS]


def siro_run(robot, arms: str, tolerances: tuple[float, float], sample_rate: float = SAMPLE_RATE,
             theta0: float = math.radians(THETA0_DEG)):
    """One ``siro.simulate`` call of the workloads (free space)."""
    import siro

    rtol, atol = tolerances
    return siro.simulate(robot, theta0=theta0, arms=arms, duration=DURATION, sample_rate=sample_rate,
                         solver=siro.SolverSettings(rtol=rtol, atol=atol), wall=False)


def siro_cases(robot, arms: str, tolerances: tuple[float, float], thetas: np.ndarray) -> list:
    """The batch cases of W-C / W-D: samples at 0 and 20 s only."""
    import siro
    from siro.simulation.batch import batch_case

    solver = siro.SolverSettings(rtol=tolerances[0], atol=tolerances[1])
    return [batch_case(robot, theta0=float(theta0), arms=arms, duration=DURATION, sample_rate=FINAL_ONLY_RATE,
                       solver=solver, wall=False) for theta0 in thetas]


def siro_batch(cases: list):
    """``run_batch`` keeping the two samples per case; raises if a case failed."""
    from siro.simulation.batch import run_batch

    result = run_batch(cases, keep_samples=True)
    failed = [error for error in result.errors if error]
    if failed:
        raise RuntimeError(f"{len(failed)} siro batch runs failed, e.g. {failed[0]}")
    return result


# --------------------------------------------------------------------------- workloads


def interleaved(functions: dict[str, Callable[[], Any]], rounds: int,
                inner: dict[str, int] | None = None) -> dict[str, dict]:
    """Best-of timing of each function, the functions taking turns.

    On a machine shared with other work the load changes over seconds; taking turns
    lets every side see the same load, so that their ratio holds even when the
    absolute times drift. ``inner[name]`` calls of ``name`` per round (the short ones).

    Returns ``{name: {"seconds": best, "result": last result}}``.
    """
    inner = inner or {}
    out = {name: {"seconds": math.inf, "result": None} for name in functions}
    for _ in range(rounds):
        for name, function in functions.items():
            for _ in range(inner.get(name, 1)):
                start = time.perf_counter()
                out[name]["result"] = function()
                out[name]["seconds"] = min(out[name]["seconds"], time.perf_counter() - start)
    return out


def chunked(functions: dict[str, Callable[[slice], Any]], n: int, rounds: int,
            inner: dict[str, int] | None = None) -> dict[str, float]:
    """Seconds for all ``n`` runs: per chunk of ``CHUNK`` runs the best of ``rounds`` turns, summed.

    A whole 1,000-run siro batch takes 7-13 s, heyoka's 0.03-0.15 s: a best of whole
    batches would let heyoka's short calls find the quiet moments of a shared machine
    and average siro's over its busy ones. Chunks of ``CHUNK`` runs, taken in turns,
    give both sides short windows under the same load.
    """
    total = dict.fromkeys(functions, 0.0)
    for start in range(0, n, CHUNK):
        part = slice(start, min(start + CHUNK, n))
        timed = interleaved({name: (lambda f=f, part=part: f(part)) for name, f in functions.items()}, rounds, inner)
        for name in functions:
            total[name] += timed[name]["seconds"]
    return total


def siro_one_run(run: Callable[[tuple], Any], reference: np.ndarray, target: float) -> dict:
    """Scan siro's ladder on one run: the cheapest setting that meets ``target``.

    The cost of a setting is its number of right-hand-side evaluations (deterministic,
    unlike a timing on a busy machine; ties go to the looser setting).
    """
    evaluations: dict[tuple, int] = {}

    def error(tolerances):
        result = run(tolerances)
        evaluations[tolerances] = result.statistics["rhs_evaluations"]
        return max_angle_error(result.states, reference)

    chosen, scan = cheapest(siro_settings(), error, lambda s: evaluations[s], target)
    if chosen is None:
        raise RuntimeError(f"no siro setting meets {target:g}")
    return {"rtol": chosen[0], "atol": chosen[1], "rhs_evaluations": evaluations[chosen], "scan": scan}


def heyoka_one_run(run: Callable[[float], np.ndarray], reference: np.ndarray, target: float) -> dict:
    """Scan heyoka's tol ladder on one run: the loosest tol that meets ``target``.

    At a nearly constant number of steps heyoka's cost grows with the Taylor order,
    which grows with ``-log(tol)``: the loosest tol that meets is its cheapest
    (the scans in the JSON show the errors of every rung).
    """
    chosen, scan = cheapest(HEYOKA_TOLS, lambda tol: max_angle_error(run(tol), reference), HEYOKA_TOLS.index,
                            target)
    if chosen is None:
        raise RuntimeError(f"no heyoka tol meets {target:g}")
    return {"tol": chosen, "scan": scan}


def one_run_pair(siro_run_: Callable[[tuple], Any], heyoka_run: Callable[[float], np.ndarray],
                 reference: np.ndarray, target: float, repeats: Repeats) -> dict:
    """Both sides' settings for one run, then their times taking turns, and their errors."""
    siro_side = siro_one_run(siro_run_, reference, target)
    heyoka_side = heyoka_one_run(heyoka_run, reference, target)
    tolerances = (siro_side["rtol"], siro_side["atol"])
    timed = interleaved({"siro": lambda: siro_run_(tolerances), "heyoka": lambda: heyoka_run(heyoka_side["tol"])},
                        repeats.single)
    siro_side.update(seconds=timed["siro"]["seconds"], error=max_angle_error(timed["siro"]["result"].states, reference))
    heyoka_side.update(seconds=timed["heyoka"]["seconds"], error=max_angle_error(timed["heyoka"]["result"], reference))
    return {"siro": siro_side, "heyoka": heyoka_side}


def workload_a(robot, heyoka: HeyokaRuns, repeats: Repeats) -> dict:
    """W-A: fixed arms on the 100 Hz grid, at each error target."""
    theta0 = math.radians(THETA0_DEG)
    reference = siro_run(robot, "fixed", (REFERENCE_RTOL, REFERENCE_ATOL))
    grid = reference.time
    tight = heyoka.fixed_grid(HEYOKA_TIGHT, grid, theta0)
    out = {"heyoka_tight_vs_reference": max_angle_error(tight, reference.states), "targets": {}}
    for target in W_A_TARGETS:
        out["targets"][f"{target:g}"] = one_run_pair(
            lambda s: siro_run(robot, "fixed", s), lambda tol: heyoka.fixed_grid(tol, grid, theta0),
            reference.states, target, repeats)
    return out


def workload_b(robot, heyoka: HeyokaRuns, repeats: Repeats) -> dict:
    """W-B: symmetric arms, the opening, the plastic impact and the locked swing."""
    theta0 = math.radians(THETA0_DEG)
    reference = siro_run(robot, "symmetric", (REFERENCE_RTOL, REFERENCE_ATOL))
    kinds = [(event.kind, event.arm, event.stop) for event in reference.events]
    if kinds != [("stop_hit", "both", "shoulder"), ("lock", "both", "shoulder")]:
        raise RuntimeError(f"W-B: siro's events are {kinds}, not one shoulder hit and lock")
    hit = reference.events[0]
    after = hit.state_after
    grid = reference.time
    tight, event_time, after_state = heyoka.hybrid_grid(HEYOKA_TIGHT, grid, theta0)
    agreement = {
        "grid_angles": max_angle_error(tight, reference.states),
        "event_time_s": abs(event_time - hit.time),
        "event_time_siro_s": hit.time,
        "after_impact_angles": max(abs(after_state[0] - after["theta"]), abs(after_state[1] - after["psi"])),
        "after_impact_rates": max(abs(after_state[2] - after["theta_dot"]), abs(after_state[3] - after["psi_dot"])),
    }
    grid_run = one_run_pair(lambda s: siro_run(robot, "symmetric", s),
                            lambda tol: heyoka.hybrid_grid(tol, grid, theta0)[0], reference.states, W_B_TARGET,
                            repeats)
    # the final state only, at the tolerances the grid needed
    tolerances = (grid_run["siro"]["rtol"], grid_run["siro"]["atol"])
    tol = grid_run["heyoka"]["tol"]
    timed = interleaved({"siro": lambda: siro_run(robot, "symmetric", tolerances, FINAL_ONLY_RATE),
                         "heyoka": lambda: heyoka.hybrid_final(tol, theta0)}, repeats.single)
    final_reference = reference.states[-1:]
    final = {"siro": {"seconds": timed["siro"]["seconds"],
                      "error": max_angle_error(timed["siro"]["result"].states[-1:], final_reference)},
             "heyoka": {"seconds": timed["heyoka"]["seconds"],
                        "error": max_angle_error(timed["heyoka"]["result"][None, :], final_reference)}}
    return {"heyoka_tight_vs_reference": agreement, "grid": grid_run, "final": final}


def subset_indices(candidates: np.ndarray, count: int) -> np.ndarray:
    """``count`` of the run indices ``candidates``, spread evenly over them."""
    return candidates[np.unique(np.linspace(0, len(candidates) - 1, min(count, len(candidates))).round().astype(int))]


def siro_many(robot, arms: str, thetas: np.ndarray, reference, target: float, repeats: Repeats) -> dict:
    """Scan siro's ladder on a subset of runs by right-hand-side evaluations, then validate on all runs.

    The cost of a setting on the subset is its number of right-hand-side
    evaluations (deterministic, unlike a timing on a busy machine); the cheapest
    setting that meets the target on the subset is run on every case, and the next
    cheapest tried if it misses there. A run counts towards the error only where it
    has as many stop hits as the reference run (``reference`` is that batch's
    result): where a stop hit appears or disappears with the tolerance (a grazing
    release and re-lock of a locked arm, with independent arms), the final state
    jumps, and no error bound can be had short of that run's own reference. Those
    runs are integrated and timed all the same, counted, and their error reported
    apart. The result has the chosen ``cases`` (not for JSON).
    """
    from siro.simulation.batch import METRIC_NAMES

    column = METRIC_NAMES.index("impacts")
    finals, hits = reference.trajectories[:, -1, :], reference.metrics[:, column]
    subset = subset_indices(np.arange(len(thetas)), repeats.subset)
    evaluations: dict[tuple, int] = {}
    differing: dict[tuple, int] = {}

    def error(tolerances):
        result = siro_batch(siro_cases(robot, arms, tolerances, thetas[subset]))
        evaluations[tolerances] = int(result.statistics[:, 2].sum())
        same = result.metrics[:, column] == hits[subset]
        differing[tolerances] = int((~same).sum())
        return max_angle_error(result.trajectories[same, -1, :], finals[subset][same])

    _, scan = cheapest(siro_settings(), error, lambda s: evaluations[s], target)
    for entry in scan:
        entry["subset_runs_with_other_stop_hits"] = differing[entry["setting"]]
    for entry in sorted((entry for entry in scan if "cost" in entry), key=lambda entry: entry["cost"]):
        tolerances = entry["setting"]
        start = time.perf_counter()
        cases = siro_cases(robot, arms, tolerances, thetas)
        cases_s = time.perf_counter() - start
        result = siro_batch(cases)
        same = result.metrics[:, column] == hits
        e = max_angle_error(result.trajectories[same, -1, :], finals[same])
        if e <= target:
            return {"rtol": tolerances[0], "atol": tolerances[1], "batch_case_seconds_per_run": cases_s / len(thetas),
                    "error": e, "runs_with_other_stop_hits": int((~same).sum()),
                    "their_theta0_deg": [round(math.degrees(t), 4) for t in thetas[~same]],
                    "error_all_runs": max_angle_error(result.trajectories[:, -1, :], finals),
                    "rhs_evaluations_per_run": float(result.statistics[:, 2].mean()),
                    "accepted_steps_per_run": float(result.statistics[:, 0].mean()), "scan": scan, "cases": cases}
        entry["full_error"] = e
    raise RuntimeError(f"no siro setting meets {target:g} on all {arms} runs")


def heyoka_many(run: Callable[[float, np.ndarray], np.ndarray], thetas: np.ndarray, reference: np.ndarray,
                target: float) -> dict:
    """Scan heyoka's tol ladder on a subset (the loosest tol that meets), then validate on all runs."""
    subset = subset_indices(np.arange(len(thetas)), FULL.subset)
    _, scan = cheapest(HEYOKA_TOLS, lambda tol: max_angle_error(run(tol, thetas[subset]), reference[subset]),
                       HEYOKA_TOLS.index, target)
    for entry in (entry for entry in scan if "cost" in entry):
        tol = entry["setting"]
        e = max_angle_error(run(tol, thetas), reference)
        if e <= target:
            return {"tol": tol, "error": e, "scan": scan}
        entry["full_error"] = e
    raise RuntimeError(f"no heyoka tol meets {target:g} on all runs")


def workload_c(robot, heyoka: HeyokaRuns, repeats: Repeats) -> dict:
    """W-C: many W-B runs, final states; siro's batch engine, heyoka scalar and batch.

    The three are timed taking turns, heyoka's (short) runs three times per turn.
    """
    from siro.simulation.batch import METRIC_NAMES

    thetas = np.radians(np.linspace(*W_C_THETA_DEG, repeats.runs))
    start = time.perf_counter()
    reference_run = siro_batch(siro_cases(robot, "symmetric", (REFERENCE_RTOL, REFERENCE_ATOL), thetas))
    reference_s = time.perf_counter() - start
    impacts = reference_run.metrics[:, METRIC_NAMES.index("impacts")]
    if not np.all(impacts == 1):
        raise RuntimeError("W-C: not every reference run has exactly one stop hit")
    reference = reference_run.trajectories[:, -1, :]
    tight = max_angle_error(heyoka.loop_final(HEYOKA_TIGHT, thetas), reference)
    siro_side = siro_many(robot, "symmetric", thetas, reference_run, W_C_TARGET, repeats)
    scalar = heyoka_many(heyoka.loop_final, thetas, reference, W_C_TARGET)
    batch = heyoka_many(heyoka.batch_final, thetas, reference, W_C_TARGET)
    cases = siro_side["cases"]
    timed = chunked({"siro": lambda part: siro_batch(cases[part]),
                     "scalar": lambda part: heyoka.loop_final(scalar["tol"], thetas[part]),
                     "batch": lambda part: heyoka.batch_final(batch["tol"], thetas[part])},
                    len(thetas), repeats.batch, {"scalar": 3, "batch": 3})
    for side, name in ((siro_side, "siro"), (scalar, "scalar"), (batch, "batch")):
        side["seconds_per_run"] = timed[name] / len(thetas)
    return {"runs": len(thetas), "thetas": thetas, "reference_seconds": reference_s,
            "heyoka_tight_vs_reference": tight, "siro": siro_side, "heyoka_scalar": scalar, "heyoka_batch": batch}


def workload_d(robot, w_c: dict, repeats: Repeats) -> dict:
    """W-D: W-C with independent arms, siro only; timed taking turns with W-C's siro batch, for their ratio."""
    thetas = w_c["thetas"]
    start = time.perf_counter()
    reference = siro_batch(siro_cases(robot, "independent", (REFERENCE_RTOL, REFERENCE_ATOL), thetas))
    reference_s = time.perf_counter() - start
    siro_side = siro_many(robot, "independent", thetas, reference, W_C_TARGET, repeats)
    cases_d, cases_c = siro_side["cases"], w_c["siro"]["cases"]
    timed = chunked({"w_d": lambda part: siro_batch(cases_d[part]), "w_c": lambda part: siro_batch(cases_c[part])},
                    len(thetas), repeats.batch)
    siro_side["seconds_per_run"] = timed["w_d"] / len(thetas)
    siro_side["w_c_seconds_per_run_same_turns"] = timed["w_c"] / len(thetas)
    return {"runs": len(thetas), "reference_seconds": reference_s, "siro": siro_side}


def one_off_siro(robot) -> dict:
    """The first ``simulate`` and the first ``run_batch`` of the process: numba loading (or compiling) the engine."""
    from siro.simulation.batch import batch_case, run_batch

    start = time.perf_counter()
    siro_run(robot, "fixed", (1e-10, 1e-12))
    first_simulate = time.perf_counter() - start
    case = batch_case(robot, theta0=0.01, arms="symmetric", duration=1.0, sample_rate=FINAL_ONLY_RATE, wall=False)
    start = time.perf_counter()
    run_batch([case])
    return {"first_simulate_s": first_simulate, "first_run_batch_s": time.perf_counter() - start}


def one_off_heyoka(heyoka: HeyokaRuns, r: dict) -> dict:
    """heyoka's JIT compilation, caches off, of each integrator at the tolerance it was timed with."""
    wanted = {("fixed", r["w_a"]["targets"][f"{t:g}"]["heyoka"]["tol"], 1) for t in W_A_TARGETS}
    for tol, lanes in ((r["w_b"]["grid"]["heyoka"]["tol"], 1), (r["w_c"]["heyoka_scalar"]["tol"], 1),
                       (r["w_c"]["heyoka_batch"]["tol"], BATCH_LANES)):
        wanted |= {("opening", tol, lanes), ("locked", tol, lanes)}
    return {f"{kind} tol={tol:g} lanes={lanes}": heyoka.cold_jit(kind, tol, lanes)
            for kind, tol, lanes in sorted(wanted)}


# --------------------------------------------------------------------------- report


def rows(r: dict) -> list[dict]:
    """The table: one row per workload, times in seconds per run."""
    out = []
    for target in W_A_TARGETS:
        w = r["w_a"]["targets"][f"{target:g}"]
        out.append({"workload": f"W-A fixed arms, 100 Hz, <= {target:g} rad", "siro": w["siro"], "heyoka": w["heyoka"]})
    w = r["w_b"]
    out.append({"workload": f"W-B symmetric + impact, 100 Hz, <= {W_B_TARGET:g}", "siro": w["grid"]["siro"],
                "heyoka": w["grid"]["heyoka"]})
    out.append({"workload": "W-B final state only (same tolerances)",
                "siro": {**w["grid"]["siro"], **w["final"]["siro"]},
                "heyoka": {**w["grid"]["heyoka"], **w["final"]["heyoka"]}})
    w = r["w_c"]
    for mode in ("scalar", "batch"):
        h = w[f"heyoka_{mode}"]
        label = "scalar loop" if mode == "scalar" else f"batch, {BATCH_LANES} lanes"
        out.append({"workload": f"W-C {w['runs']} W-B runs, final, <= {W_C_TARGET:g}, heyoka {label}",
                    "siro": {**w["siro"], "seconds": w["siro"]["seconds_per_run"]},
                    "heyoka": {**h, "seconds": h["seconds_per_run"]}})
    d = r["w_d"]["siro"]
    out.append({"workload": "W-D W-C with independent arms (siro only)", "siro": {**d, "seconds": d["seconds_per_run"]},
                "heyoka": None})
    return out


def report(r: dict) -> None:
    """Print the table and the checks."""
    print(f"\nsiro {r['source']}, heyoka {r['heyoka_version']}, {r['machine']['cpu']}, "
          f"{r['machine']['usable_cores']} cores, load average {r['load_average'][0]:.2f} at the start, "
          f"{r['load_average_end'][0]:.2f} at the end")
    header = f"{'workload':58s} {'siro ms':>9s} {'heyoka ms':>9s} {'ratio':>7s}  {'siro rtol/atol':>15s} " \
             f"{'heyoka tol':>10s}  {'error siro / heyoka (rad)':>25s}"
    print("\n" + header + "\n" + "-" * len(header))
    for row in rows(r):
        s, h = row["siro"], row["heyoka"]
        tolerances = f"{s['rtol']:.0e}/{s['atol']:.0e}"
        if h is None:
            ratio = s["seconds"] / s["w_c_seconds_per_run_same_turns"]
            print(f"{row['workload']:58s} {s['seconds'] * 1e3:9.3f} {'-':>9s} {ratio:6.2f}x  {tolerances:>15s} "
                  f"{'-':>10s}  {s['error']:11.1e} /         -   (ratio: against siro's W-C, timed in turns)")
            continue
        print(f"{row['workload']:58s} {s['seconds'] * 1e3:9.3f} {h['seconds'] * 1e3:9.3f} "
              f"{s['seconds'] / h['seconds']:6.1f}x  {tolerances:>15s} {h['tol']:10.0e}  "
              f"{s['error']:11.1e} / {h['error']:9.1e}")
    w_c = r["w_c"]
    print(f"\nW-C runs per second: siro {1 / w_c['siro']['seconds_per_run']:,.0f} (run_batch; building the cases "
          f"adds {w_c['siro']['batch_case_seconds_per_run'] * 1e3:.3f} ms per run), heyoka scalar "
          f"{1 / w_c['heyoka_scalar']['seconds_per_run']:,.0f}, heyoka batch "
          f"{1 / w_c['heyoka_batch']['seconds_per_run']:,.0f}")
    o = r["one_off_siro"]
    cold = r["one_off_heyoka"]
    print(f"one-off: siro's first simulate() {o['first_simulate_s']:.2f} s and first run_batch() "
          f"{o['first_run_batch_s']:.2f} s (numba loading its cache; compiling if stale); heyoka's JIT with its "
          f"caches off {min(cold.values()):.2f} to {max(cold.values()):.2f} s per integrator, "
          f"{sum(cold.values()):.1f} s for the {len(cold)} timed here; building heyoka's equations from siro's "
          f"derivation {sum(r['heyoka_model'][k] for k in ('derivation_s', 'trigsimp_s', 'to_heyoka_s')):.1f} s "
          f"(trigsimp {r['heyoka_model']['trigsimp_s']:.1f} s)")
    a = r["w_a"]["heyoka_tight_vs_reference"]
    b = r["w_b"]["heyoka_tight_vs_reference"]
    print(f"checks: simplified equations vs raw {r['heyoka_model']['simplification_error']:.1e} (relative); "
          f"heyoka tol {HEYOKA_TIGHT:g} vs siro's reference: W-A {a:.1e} rad, W-B grid {b['grid_angles']:.1e} rad, "
          f"event time {b['event_time_s']:.1e} s (at {b['event_time_siro_s']:.6f} s), after the impact "
          f"{b['after_impact_angles']:.1e} rad and {b['after_impact_rates']:.1e} rad/s, W-C finals "
          f"{w_c['heyoka_tight_vs_reference']:.1e} rad")
    d = r["w_d"]["siro"]
    print(f"W-D: error over the {r['w_d']['runs'] - d['runs_with_other_stop_hits']} of {r['w_d']['runs']} runs with "
          f"as many stop hits as the reference; {d['runs_with_other_stop_hits']} runs (theta0 = "
          f"{', '.join(f'{t:g}' for t in d['their_theta0_deg'][:10]) or '-'} deg) have a grazing release and "
          f"re-lock more or fewer: over all runs the error is {d['error_all_runs']:.1e} rad")

def main(argv: Sequence[str] | None = None) -> int:
    """Run every workload, print the table, optionally write JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=pathlib.Path, help="also write every number as JSON to this path")
    parser.add_argument("--quick", action="store_true",
                        help=f"a smoke test: {QUICK.runs} W-C/W-D runs, fewer repeats")
    options = parser.parse_args(argv)
    repeats = QUICK if options.quick else FULL
    import heyoka

    import siro

    started = time.perf_counter()
    robot = siro.default_robot()
    results: dict[str, Any] = {"machine": bench_core.machine_description(), "source": bench_core.source_state(),
                               "heyoka_version": heyoka.__version__, "load_average": os.getloadavg(),
                               "quick": options.quick, "repeats": repeats.__dict__,
                               "numbalsoda": "left out: it does not build on this machine"}
    results["one_off_siro"] = one_off_siro(robot)  # first: nothing compiled has run yet
    model = HeyokaModel(robot)
    results["heyoka_model"] = {**model.timings, "simplification_error": model.simplification_error}
    runs = HeyokaRuns(model)
    for name, workload in (("w_a", workload_a), ("w_b", workload_b), ("w_c", workload_c)):
        start = time.perf_counter()
        results[name] = workload(robot, runs, repeats)
        print(f"{name} done in {time.perf_counter() - start:.0f} s", flush=True)
    start = time.perf_counter()
    results["w_d"] = workload_d(robot, results["w_c"], repeats)
    print(f"w_d done in {time.perf_counter() - start:.0f} s", flush=True)
    results["one_off_heyoka"] = one_off_heyoka(runs, results)
    results["heyoka_first_construction_s"] = runs.build_seconds  # JIT caches on: maybe served from disk
    results["table"] = [{"workload": row["workload"], "siro_s": row["siro"]["seconds"],
                         "heyoka_s": row["heyoka"]["seconds"] if row["heyoka"] else None} for row in rows(results)]
    results["load_average_end"] = os.getloadavg()
    results["wall_s"] = time.perf_counter() - started
    report(results)
    print(f"\nbenchmark wall time: {results['wall_s']:.0f} s")
    if options.json:
        options.json.parent.mkdir(parents=True, exist_ok=True)
        for name in ("w_c", "w_d"):
            results[name]["siro"].pop("cases")
        options.json.write_text(json.dumps(results, indent=2, default=bench_core._json_default) + "\n")
        print(f"wrote {options.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
