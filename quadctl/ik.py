"""Whole-leg QP inverse kinematics: four foot targets in the body frame -> 12 joint targets.

Each call runs damped Gauss-Newton iterations. Iteration ``k`` solves the QP

    minimise    1/2 ||J dq - e||^2 + 1/2 lambda ||dq||^2
    subject to  max(q_min - q, -step) <= dq <= min(q_max - q, step)

where ``J`` (12x12, block diagonal with one 3x3 block per leg) is the foot-position Jacobian,
``e`` (12,) the stacked foot-position error and, on each leg's block,
``lambda_k = damping + error_damping * ||e_k||^2`` (Sugihara-style damping, which keeps
unreachable targets well posed without slowing the legs that can reach theirs). The QP is built by
:func:`build_qp` (so tests can inspect it) and solved by a :class:`QPBackend`; the default keeps one
persistent OSQP problem and only updates its numbers between solves.

Closed-form steps (``IKConfig.closed_form``, on by default): the QP separates into four 3-variable
QPs with box bounds. Each leg's unconstrained minimiser ``(J_k^T J_k + lambda_k I)^-1 J_k^T e_k``
is computed by a 3x3 Cholesky factorisation; when every component lies within its bounds, that is
the QP's exact solution (the KKT conditions hold with zero multipliers) and the backend is not
called. When any bound would be violated (5 % of the QPs in ``benchmarks/bench.py``'s random-action
rollout, none along the trot) the whole QP goes to the backend. Along the trot this is 2.3 times
cheaper per tick than calling OSQP every iteration, and more exact (OSQP stops at ``osqp_eps``).

An unreachable target ends at the closest configuration within the joint limits that the
iterations find, with ``reached`` False for that leg; it never raises. A non-finite or misshaped
input raises :class:`IKInputError`. A QP the backend reports as unsolved is never applied: the
iteration stops and the result carries the solver status.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import isfinite, sqrt
from operator import add, sub
from typing import NamedTuple, Protocol

import numpy as np
import scipy.sparse as sp

from quadctl.errors import ConfigError, IKInputError, SolverError, UnknownNameError
from quadctl.kinematics import LegKinematics
from quadctl.robot import Robot

NV = 12
# Upper triangles of the four 3x3 diagonal blocks, in CSC (column-major) storage order: the
# row and column in the (12, 12) matrix, and the flat index into the (4, 3, 3) block array.
_P_COLS = np.array([c for c in range(NV) for _ in range(3 * (c // 3), c + 1)])
_P_ROWS = np.array([r for c in range(NV) for r in range(3 * (c // 3), c + 1)])
_P_INDPTR = np.concatenate([[0], np.cumsum([c % 3 + 1 for c in range(NV)])])
_P_FLAT = 9 * (_P_COLS // 3) + 3 * (_P_ROWS % 3) + _P_COLS % 3


@dataclass(frozen=True)
class IKConfig:
    """Settings of :class:`WholeLegIK`.

    Attributes:
        tolerance: foot-position error under which a leg counts as reached [m].
        max_iterations: Gauss-Newton iterations per solve.
        step_limit: largest joint change per iteration [rad].
        damping: constant Levenberg-Marquardt damping [m^2/rad^2].
        error_damping: damping added per squared foot error of the leg [1/rad^2].
        min_step: iterations stop when every joint moved less than this [rad].
        min_improvement: iterations stop when no leg's error fell by more than this [m].
        solver: ``"osqp"`` (persistent problem) or any qpsolvers backend name (``"daqp"``, ...).
        extrapolate: also try ``2 q[t-1] - q[t-2]`` (first-order extrapolation of the last two
            solutions) as the start, kept when it is closer than ``q[t-1]``. Off by default: along
            the 50 Hz trot it spared the second QP on only 20 % of ticks, and its extra
            forward-kinematics pass made the median tick slower (``benchmarks/bench.py`` measures
            both), and the plain warm start converges further below ``tolerance``.
        osqp_eps: absolute and relative tolerance of OSQP.
        closed_form: take the QP's solution in closed form when no bound is active at it (see
            the module docstring); False sends every QP to the backend.
    """

    tolerance: float = 5e-5
    max_iterations: int = 30
    step_limit: float = 0.5
    damping: float = 1e-9
    error_damping: float = 0.1
    min_step: float = 1e-9
    min_improvement: float = 1e-9
    solver: str = "osqp"
    osqp_eps: float = 1e-6
    extrapolate: bool = False
    closed_form: bool = True

    def __post_init__(self) -> None:
        positive = {
            "tolerance": (self.tolerance, "> 0 m"),
            "step_limit": (self.step_limit, "> 0 rad"),
            "min_step": (self.min_step, "> 0 rad"),
            "min_improvement": (self.min_improvement, "> 0 m"),
            "osqp_eps": (self.osqp_eps, "> 0"),
        }
        for name, (value, allowed) in positive.items():
            if not (np.isfinite(value) and value > 0):
                raise ConfigError("IKConfig", name, value, allowed)
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ConfigError("IKConfig", "max_iterations", self.max_iterations, "integer >= 1")
        for name in ("damping", "error_damping"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ConfigError("IKConfig", name, value, ">= 0")
        if self.solver != "osqp" and self.solver not in available_solvers():
            raise UnknownNameError("QP solver", self.solver, ("osqp", *available_solvers()))


class QPProblem(NamedTuple):
    """One IK iteration's QP: minimise 1/2 x^T P x + g^T x subject to lb <= x <= ub.

    Attributes:
        blocks: (4, 3, 3) the diagonal blocks of the Hessian ``P`` (one per leg), each symmetric
            positive definite; ``P`` is zero elsewhere.
        g: (12,) linear cost.
        lb, ub: (12,) bounds on the joint step [rad].
    """

    blocks: np.ndarray
    g: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    def dense_P(self) -> np.ndarray:
        """The (12, 12) Hessian."""
        P = np.zeros((NV, NV))
        for k in range(4):
            P[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = self.blocks[k]
        return P


class QPSolution(NamedTuple):
    """A backend's answer. ``x`` is only meaningful when ``found`` is True."""

    x: np.ndarray
    found: bool
    status: str


class IKResult(NamedTuple):
    """Result of :meth:`WholeLegIK.solve`.

    Attributes:
        q: (12,) joint targets [rad], always within the joint limits.
        converged: every leg reached its target within ``tolerance``.
        reached: (4,) per-leg reached flags.
        error_per_leg: (4,) remaining foot-position error [m].
        iterations: QP iterations run.
        status: ``"converged"``, ``"stationary"`` (no further progress: closest configuration),
            ``"max_iterations"``, or ``"qp_failed:<solver status>"``.
        backend_solves: how many of the ``iterations`` QPs went to the backend (the others were
            solved in closed form, see :class:`IKConfig`).
    """

    q: np.ndarray
    converged: bool
    reached: np.ndarray
    error_per_leg: np.ndarray
    iterations: int
    status: str
    backend_solves: int = 0


def build_qp(
    jac_blocks: np.ndarray,
    errors: np.ndarray,
    q: np.ndarray,
    q_min: np.ndarray,
    q_max: np.ndarray,
    config: IKConfig,
    e2_leg: np.ndarray | None = None,
) -> QPProblem:
    """Build one Gauss-Newton QP.

    Args:
        jac_blocks: (4, 3, 3) foot-position Jacobian of each leg with respect to its own joints
            (the diagonal blocks of the stacked Jacobian; the rest is zero) [m/rad].
        errors: (12,) stacked target minus current foot positions [m].
        q: (12,) current joint angles [rad], within the limits.
        q_min, q_max: (12,) joint limits [rad].
        config: damping and step limit.
        e2_leg: (4,) squared foot error per leg, when the caller already has it [m^2].
    """
    e = errors.reshape(4, 3, 1)
    if e2_leg is None:
        e2_leg = (errors * errors).reshape(4, 3).sum(axis=1)
    jt = jac_blocks.transpose(0, 2, 1)
    blocks = jt @ jac_blocks
    # Per-leg damping on each block's diagonal (flat indices 0, 4, 8): an unreachable leg is
    # damped hard without slowing the other legs.
    blocks.reshape(4, 9)[:, ::4] += (config.damping + config.error_damping * e2_leg)[:, None]
    g = (jt @ e).reshape(NV)
    np.negative(g, out=g)
    lb = np.subtract(q_min, q)
    np.maximum(lb, -config.step_limit, out=lb)
    ub = np.subtract(q_max, q)
    np.minimum(ub, config.step_limit, out=ub)
    return QPProblem(blocks, g, lb, ub)


class QPBackend(Protocol):
    """Solves a :class:`QPProblem` with the block-diagonal sparsity of :func:`build_qp`."""

    def solve(self, problem: QPProblem) -> QPSolution: ...

    def reset(self) -> None: ...


class OSQPBackend:
    """A persistent OSQP problem: set up once, then updated (P values, g, bounds) and re-solved.

    OSQP warm-starts each solve from the previous primal and dual solution. The numbers are pushed
    through the compiled solver object behind ``osqp.OSQP``: the Python wrapper's ``update`` and
    ``solve`` add about 30 us of bookkeeping per call (a derivative cache, an info namespace) to
    a 15 us solve. ``tests/test_ik.py`` checks both paths give the same answer.
    """

    def __init__(self, eps: float = 1e-9, max_iter: int = 4000, check_termination: int = 5) -> None:
        import osqp

        self._osqp = osqp
        self._settings = dict(
            verbose=False,
            eps_abs=eps,
            eps_rel=eps,
            max_iter=max_iter,
            polishing=False,
            warm_starting=True,
            adaptive_rho=True,
            check_termination=check_termination,
        )
        self._solved = int(osqp.SolverStatus.OSQP_SOLVED)
        self._wrapper: object | None = None
        self._ext: object | None = None

    @staticmethod
    def upper_csc_values(blocks: np.ndarray) -> np.ndarray:
        """(24,) upper-triangular values of the block-diagonal P, given its (4, 3, 3) blocks, in
        CSC storage order."""
        return blocks.take(_P_FLAT)

    def _setup(self, problem: QPProblem) -> None:
        # Explicit pattern: every upper-triangular entry of the four 3x3 blocks is stored, even
        # when it is zero now, so later value updates always match the setup's sparsity.
        P = sp.csc_matrix((self.upper_csc_values(problem.blocks), _P_ROWS, _P_INDPTR), shape=(NV, NV))
        # The builtin algebra by name: the default would first try to import osqp_cuda and osqp_mkl,
        # about 1 ms of failed imports on every setup (after each reset), and would change with them.
        solver = self._osqp.OSQP(algebra="builtin")
        solver.setup(P, problem.g, sp.identity(NV, format="csc"), problem.lb, problem.ub, **self._settings)
        self._wrapper = solver
        ext = getattr(solver, "_solver", None)
        needed = ("update_data_vec", "update_data_mat", "solve", "info", "solution")
        self._ext = ext if ext is not None and all(hasattr(ext, a) for a in needed) else None

    def solve(self, problem: QPProblem) -> QPSolution:
        ext = self._ext
        if self._wrapper is None:
            self._setup(problem)
            ext = self._ext
            if ext is not None:
                ext.solve()
        else:
            Px = problem.blocks.take(_P_FLAT)
            if ext is not None:
                # Positional arguments (q, l, u) and (P_x, P_i, A_x, A_i): keywords cost pybind11 ~1 us.
                flag_vec = ext.update_data_vec(problem.g, problem.lb, problem.ub)
                flag_mat = ext.update_data_mat(Px, None, None, None)
                if flag_vec or flag_mat:
                    raise SolverError(f"OSQP rejected the problem update (error codes {(flag_vec, flag_mat)})")
                ext.solve()
            else:
                self._wrapper.update(Px=Px, q=problem.g, l=problem.lb, u=problem.ub)
        if ext is not None:
            info = ext.info
            status_val = info.status_val
            x = ext.solution.x  # a fresh (12,) float64 array on every access
            if status_val == self._solved and x.shape == (NV,) and np.isfinite(x.sum()):
                return QPSolution(x, True, "solved")
            status = str(info.status)
        else:
            res = self._wrapper.solve(raise_error=False)
            status_val, status = int(res.info.status_val), str(res.info.status)
            x = np.array(res.x, dtype=float)
        found = status_val == self._solved and x.shape == (NV,) and bool(np.isfinite(x).all())
        return QPSolution(x, found, status)

    def reset(self) -> None:
        self._wrapper = None
        self._ext = None


class QpsolversBackend:
    """Any qpsolvers backend (daqp, proxqp, quadprog, ...), for comparison with OSQP."""

    def __init__(self, name: str) -> None:
        import qpsolvers

        if name not in qpsolvers.available_solvers:
            raise UnknownNameError("QP solver", name, qpsolvers.available_solvers)
        self._qpsolvers = qpsolvers
        self.name = name

    def solve(self, problem: QPProblem) -> QPSolution:
        qp = self._qpsolvers.Problem(problem.dense_P(), problem.g, lb=problem.lb, ub=problem.ub)
        sol = self._qpsolvers.solve_problem(qp, solver=self.name)
        found = bool(sol.found) and sol.x is not None and bool(np.all(np.isfinite(sol.x)))
        x = np.asarray(sol.x, dtype=float) if sol.x is not None else np.full(NV, np.nan)
        return QPSolution(x, found, "solved" if found else "not_found")

    def reset(self) -> None:
        pass


def available_solvers() -> tuple[str, ...]:
    """Backend names accepted by :class:`IKConfig` besides ``"osqp"``."""
    try:
        import qpsolvers
    except ImportError:  # pragma: no cover - qpsolvers is a dependency
        return ()
    return tuple(qpsolvers.available_solvers)


def make_backend(config: IKConfig) -> QPBackend:
    """The backend named by ``config.solver``."""
    if config.solver == "osqp":
        return OSQPBackend(eps=config.osqp_eps)
    return QpsolversBackend(config.solver)


def _check_array(name: str, value: object, shape: tuple[int, ...]) -> tuple[np.ndarray, list[float]]:
    """``value`` as a float array of ``shape``, and its values as a flat list."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise IKInputError(name, f"cannot be read as a float array ({exc})") from exc
    if arr.shape != shape:
        raise IKInputError(name, f"has shape {arr.shape}; expected {shape}")
    values = arr.ravel().tolist()
    # One sum on the hot path; only a non-finite sum (NaN, inf, or an overflow) gets the full check.
    if not isfinite(sum(values)) and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr)).tolist()
        raise IKInputError(name, f"holds NaN or infinite values at indices {bad}")
    return arr, values


def _squared_leg_errors(errors: list[float]) -> list[float]:
    e0, e1, e2, e3, e4, e5, e6, e7, e8, e9, e10, e11 = errors
    return [
        e0 * e0 + e1 * e1 + e2 * e2,
        e3 * e3 + e4 * e4 + e5 * e5,
        e6 * e6 + e7 * e7 + e8 * e8,
        e9 * e9 + e10 * e10 + e11 * e11,
    ]


def closed_form_step(
    jac_columns: list[tuple[float, float, float]],
    errors: list[float],
    e2_leg: list[float],
    q: list[float],
    q_min: list[float],
    q_max: list[float],
    config: IKConfig,
) -> list[float] | None:
    """The solution of :func:`build_qp`'s QP when no bound is active at it; None otherwise.

    Each leg's step solves ``(J_k^T J_k + lambda_k I) x_k = J_k^T e_k`` by a 3x3 Cholesky
    factorisation. When all 12 components lie within their bounds, this is the QP's minimiser.
    None when a component does not (the QP needs a solver) or a pivot is not positive (the
    damped block is numerically singular).

    Args:
        jac_columns: the 12 Jacobian columns of :meth:`LegKinematics.jacobian_columns` [m/rad].
        errors: (12,) target minus current foot positions [m]. e2_leg: (4,) their squared norm
            per leg [m^2].
        q: (12,) current joint angles [rad]. q_min, q_max: (12,) joint limits [rad].
        config: damping and step limit.
    """
    step = config.step_limit
    x: list[float] = []
    for k in range(4):
        i = 3 * k
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = jac_columns[i], jac_columns[i + 1], jac_columns[i + 2]
        ex, ey, ez = errors[i], errors[i + 1], errors[i + 2]
        lam = config.damping + config.error_damping * e2_leg[k]
        # Cholesky factor L of the damped block P = J^T J + lambda I, then L L^T x = J^T e.
        p00 = a0 * a0 + a1 * a1 + a2 * a2 + lam
        if not p00 > 0.0:
            return None
        l00 = sqrt(p00)
        l10 = (a0 * b0 + a1 * b1 + a2 * b2) / l00
        l20 = (a0 * c0 + a1 * c1 + a2 * c2) / l00
        d11 = b0 * b0 + b1 * b1 + b2 * b2 + lam - l10 * l10
        if not d11 > 0.0:
            return None
        l11 = sqrt(d11)
        l21 = (b0 * c0 + b1 * c1 + b2 * c2 - l20 * l10) / l11
        d22 = c0 * c0 + c1 * c1 + c2 * c2 + lam - l20 * l20 - l21 * l21
        if not d22 > 0.0:
            return None
        l22 = sqrt(d22)
        y0 = (a0 * ex + a1 * ey + a2 * ez) / l00
        y1 = (b0 * ex + b1 * ey + b2 * ez - l10 * y0) / l11
        y2 = (c0 * ex + c1 * ey + c2 * ez - l20 * y0 - l21 * y1) / l22
        x2 = y2 / l22
        x1 = (y1 - l21 * x2) / l11
        x0 = (y0 - l10 * x1 - l20 * x2) / l00
        x += (x0, x1, x2)
    # The bounds of build_qp: max(q_min - q, -step) <= x <= min(q_max - q, step).
    for xj, qj, lo, hi in zip(x, q, q_min, q_max, strict=True):
        if not (-step <= xj <= step and lo - qj <= xj <= hi - qj):
            return None
    return x


def _closed_form_step_at(
    kin: LegKinematics,
    p: list[float],
    errors: list[float],
    e2_leg: list[float],
    q: list[float],
    q_min: list[float],
    q_max: list[float],
    config: IKConfig,
) -> list[float] | None:
    """:func:`closed_form_step` with the Jacobian columns of ``kin`` (at foot positions ``p``)
    formed inline: the same operations in the same order, so bitwise the same step, without the
    12 intermediate column tuples (this runs on every Gauss-Newton iteration of every tick)."""
    v0, v1, v2, w0, w1, w2 = kin._pin_jacobians.tolist()
    index = kin._column_index
    damping, error_damping, step = config.damping, config.error_damping, config.step_limit
    x: list[float] = []
    for k in range(4):
        i = 3 * k
        px, py, pz = p[i], p[i + 1], p[i + 2]
        ja, jb, jc = index[i], index[i + 1], index[i + 2]
        wx, wy, wz = w0[ja], w1[ja], w2[ja]
        a0, a1, a2 = v0[ja] + (wy * pz - wz * py), v1[ja] + (wz * px - wx * pz), v2[ja] + (wx * py - wy * px)
        wx, wy, wz = w0[jb], w1[jb], w2[jb]
        b0, b1, b2 = v0[jb] + (wy * pz - wz * py), v1[jb] + (wz * px - wx * pz), v2[jb] + (wx * py - wy * px)
        wx, wy, wz = w0[jc], w1[jc], w2[jc]
        c0, c1, c2 = v0[jc] + (wy * pz - wz * py), v1[jc] + (wz * px - wx * pz), v2[jc] + (wx * py - wy * px)
        ex, ey, ez = errors[i], errors[i + 1], errors[i + 2]
        lam = damping + error_damping * e2_leg[k]
        p00 = a0 * a0 + a1 * a1 + a2 * a2 + lam
        if not p00 > 0.0:
            return None
        l00 = sqrt(p00)
        l10 = (a0 * b0 + a1 * b1 + a2 * b2) / l00
        l20 = (a0 * c0 + a1 * c1 + a2 * c2) / l00
        d11 = b0 * b0 + b1 * b1 + b2 * b2 + lam - l10 * l10
        if not d11 > 0.0:
            return None
        l11 = sqrt(d11)
        l21 = (b0 * c0 + b1 * c1 + b2 * c2 - l20 * l10) / l11
        d22 = c0 * c0 + c1 * c1 + c2 * c2 + lam - l20 * l20 - l21 * l21
        if not d22 > 0.0:
            return None
        l22 = sqrt(d22)
        y0 = (a0 * ex + a1 * ey + a2 * ez) / l00
        y1 = (b0 * ex + b1 * ey + b2 * ez - l10 * y0) / l11
        y2 = (c0 * ex + c1 * ey + c2 * ez - l20 * y0 - l21 * y1) / l22
        x2 = y2 / l22
        x1 = (y1 - l21 * x2) / l11
        x0 = (y0 - l10 * x1 - l20 * x2) / l00
        # The bounds of build_qp: max(q_min - q, -step) <= x <= min(q_max - q, step).
        q0, q1, q2 = q[i], q[i + 1], q[i + 2]
        if not (
            -step <= x0 <= step
            and -step <= x1 <= step
            and -step <= x2 <= step
            and q_min[i] - q0 <= x0 <= q_max[i] - q0
            and q_min[i + 1] - q1 <= x1 <= q_max[i + 1] - q1
            and q_min[i + 2] - q2 <= x2 <= q_max[i + 2] - q2
        ):
            return None
        x += (x0, x1, x2)
    return x


class GaussNewtonResult(NamedTuple):
    """End state of :func:`gauss_newton`: the configuration (12,) [rad], the squared foot error
    per leg (4,) [m^2], the status, and the iterations and backend solves counted so far."""

    q: np.ndarray
    e2_leg: list[float]
    status: str
    iterations: int
    backend_solves: int


def gauss_newton(
    kin: LegKinematics,
    backend: QPBackend,
    cfg: IKConfig,
    goal: list[float],
    q_arr: np.ndarray,
    q_min_arr: np.ndarray,
    q_max_arr: np.ndarray,
    q_min: list[float],
    q_max: list[float],
    iterations: int = 0,
    backend_solves: int = 0,
) -> GaussNewtonResult:
    """The damped Gauss-Newton iterations of :class:`WholeLegIK`, from ``q_arr`` (12,) [rad], where
    ``kin`` already holds the kinematics, towards the foot targets ``goal`` (12 floats, leg-major)
    [m]. ``iterations`` and ``backend_solves`` continue the counts of iterations already run (the
    batched IK hands its last environments over to this loop mid-solve). A QP the backend reports
    unsolved is never applied: the iteration stops and the backend is reset.
    """
    q = q_arr.tolist()
    p = kin.foot_positions_flat()
    errors = list(map(sub, goal, p))
    e2 = _squared_leg_errors(errors)
    tol2 = cfg.tolerance * cfg.tolerance
    status = "max_iterations"
    while True:
        if max(e2) <= tol2:
            status = "converged"
            break
        if iterations >= cfg.max_iterations:
            break
        x = None
        if cfg.closed_form:
            x = _closed_form_step_at(kin, p, errors, e2, q, q_min, q_max, cfg)
        if x is None:
            problem = build_qp(
                kin.leg_jacobian_blocks(), np.array(errors), q_arr, q_min_arr, q_max_arr, cfg, np.array(e2)
            )
            sol = backend.solve(problem)
            backend_solves += 1
            if not sol.found:
                iterations += 1
                status = f"qp_failed:{sol.status}"
                backend.reset()
                break
            x = sol.x.tolist()
        iterations += 1
        # Within the limits (the QP's bounds keep it there; the clip only removes rounding).
        q = [lo if v < lo else hi if v > hi else v for v, lo, hi in zip(map(add, q, x), q_min, q_max, strict=True)]
        q_arr = np.array(q)
        kin.update(q_arr)
        p = kin.foot_positions_flat()
        errors = list(map(sub, goal, p))
        e2_prev, e2 = e2, _squared_leg_errors(errors)
        if max(e2) <= tol2:
            status = "converged"
            break
        a0, a1, a2, a3 = e2_prev
        b0, b1, b2, b3 = e2
        improvement = max(sqrt(a0) - sqrt(b0), sqrt(a1) - sqrt(b1), sqrt(a2) - sqrt(b2), sqrt(a3) - sqrt(b3))
        if max(map(abs, x)) < cfg.min_step or improvement < cfg.min_improvement:
            status = "stationary"
            break
    return GaussNewtonResult(q_arr, e2, status, iterations, backend_solves)


class WholeLegIK:
    """QP inverse kinematics of the four legs, warm-started from its previous solution.

    The kinematics at the last solution are kept, so a warm-started solve begins without a
    forward-kinematics pass. With ``config.extrapolate``, the extrapolated start ``2 q[t-1] -
    q[t-2]`` is tried too and kept only when it starts closer to the targets.

    The iteration works on plain lists of 12 floats: on 3x3 blocks that is cheaper than NumPy
    calls, and this runs on every controller tick.

    Args:
        robot: the robot (limits and Pinocchio model).
        config: solver settings; ``IKConfig()`` when None.
    """

    def __init__(self, robot: Robot, config: IKConfig | None = None) -> None:
        self.robot = robot
        self.config = config if config is not None else IKConfig()
        self.kinematics = LegKinematics(robot)
        self._trial = LegKinematics(robot)
        self.backend = make_backend(self.config)
        self._q_min = robot.q_min.copy()
        self._q_max = robot.q_max.copy()
        self._q_min_list = self._q_min.tolist()
        self._q_max_list = self._q_max.tolist()
        self._q_warm: np.ndarray | None = None
        self._q_warm_prev: np.ndarray | None = None
        self._kin_at_warm = False  # self.kinematics holds the state at self._q_warm

    def reset(self, q: np.ndarray | None = None) -> None:
        """Forget the warm start (or set it to ``q``) and reset the QP backend."""
        self._q_warm = None if q is None else _check_array("q", q, (NV,))[0].copy()
        self._q_warm_prev = None
        self._kin_at_warm = False
        self.backend.reset()

    def _clip(self, q: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(q, self._q_min, out=q), self._q_max, out=q)

    def _start(self, target_flat: np.ndarray, q_current: np.ndarray | None) -> np.ndarray:
        """Start configuration; ``self.kinematics`` is left at that configuration."""
        kin = self.kinematics
        if q_current is not None or self._q_warm is None:
            q = self.robot.q_nominal() if q_current is None else q_current.copy()
            self._clip(q)
            kin.update(q)
            return q
        q = self._q_warm.copy()
        if not self._kin_at_warm:
            kin.update(q)
        if self.config.extrapolate and self._q_warm_prev is not None:
            errors = target_flat - kin.foot_positions().ravel()
            q_ex = self._clip(2.0 * q - self._q_warm_prev)
            self._trial.update(q_ex)
            errors_ex = target_flat - self._trial.foot_positions().ravel()
            if errors_ex @ errors_ex < errors @ errors:
                self.kinematics, self._trial = self._trial, kin
                return q_ex
        return q

    def solve(self, p_feet_target: np.ndarray, q_current: np.ndarray | None = None) -> IKResult:
        """Joint angles placing the feet at ``p_feet_target`` (4, 3) [m], body frame.

        Args:
            p_feet_target: (4, 3) foot targets, legs in ``FL, FR, RL, RR`` order [m].
            q_current: (12,) start configuration [rad]; defaults to the previous solution, then to
                the mid-range configuration. It is clipped into the joint limits first.
        """
        target, goal = _check_array("p_feet_target", p_feet_target, (4, 3))
        if q_current is not None:
            q_current = _check_array("q_current", q_current, (NV,))[0]
        cfg = self.config
        q_arr = self._start(target.ravel(), q_current)
        q_arr, e2, status, iterations, backend_solves = gauss_newton(
            self.kinematics,
            self.backend,
            cfg,
            goal,
            q_arr,
            self._q_min,
            self._q_max,
            self._q_min_list,
            self._q_max_list,
        )
        err_leg = [sqrt(v) for v in e2]
        reached = [v <= cfg.tolerance for v in err_leg]
        self._q_warm_prev = self._q_warm if status == "converged" else None
        self._q_warm = q_arr
        self._kin_at_warm = True
        return IKResult(
            q_arr.copy(), all(reached), np.array(reached), np.array(err_leg), iterations, status, backend_solves
        )
