"""Batched whole-leg QP IK: :class:`quadctl.ik.WholeLegIK` for N environments at once.

Each environment runs exactly the scalar solver's damped Gauss-Newton iterations (see
:mod:`quadctl.ik`): the same start (warm start, or the clipped mid-range configuration), the same
closed-form QP steps, the same clip, the same convergence, stationarity and iteration-limit tests,
so its result is bitwise the scalar one. What is vectorised is everything between the
kinematics calls, over the environments still iterating: the errors, the squared errors per leg,
the Jacobian columns ``v + w x p``, the per-leg damping, the 3x3 Cholesky step of
:func:`quadctl.ik.closed_form_step` and its bound checks, the update and clip of ``q``. An
environment that stops (converged, stationary, QP failure) keeps its row frozen while the others
go on, so each stops at the iteration where its scalar twin would.

The forward kinematics and joint Jacobians of the environments still iterating come from
:class:`quadctl.batched.kinematics.BatchedLegKinematics` in one NumPy pass, Pinocchio's to the
bit (checked on the robot at construction); where that check fails, the model is not supported
or every QP goes to the backend (``closed_form=False``), one
:class:`quadctl.kinematics.LegKinematics` (one Pinocchio data object) per environment fills
the same (6, 12, N) and (12, N) buffers, its ``data.J`` and foot translations copied after every
update. Each environment's Pinocchio object is brought to the buffers' configuration only where
the scalar code needs it: before a QP goes to the backend (its leg Jacobian blocks) and before the
scalar tail.

Per environment, in Python, stay what cannot be vectorised bitwise:

- the QPs with an active bound (or a non-positive pivot): built by :func:`quadctl.ik.build_qp` as
  the scalar solver builds them and solved by that environment's own persistent backend, because
  OSQP's warm start makes an answer depend on the backend's history.

``IKConfig.extrapolate`` is not supported (it is off by default): its extra start needs a second
kinematics pass and a BLAS dot product per environment, for a slower median tick.

All sums are written as the scalar code writes them, ``a0 * b0 + a1 * b1 + a2 * b2`` evaluated
left to right, never as ``np.sum``/``@``/``einsum`` whose reduction order differs; the maximum
of a row (``np.max``) is exact in any order.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from typing import NamedTuple

import numpy as np

from quadctl.batched.indexing import env_indices
from quadctl.batched.kinematics import BatchedLegKinematics
from quadctl.errors import ConfigError, IKInputError
from quadctl.ik import NV, IKConfig, QPBackend, build_qp, gauss_newton, make_backend
from quadctl.kinematics import LegKinematics
from quadctl.robot import Robot

#: Status codes of :class:`BatchedIKResult` before they become the scalar status strings.
_CONVERGED, _STATIONARY, _MAX_ITERATIONS, _QP_FAILED = 0, 1, 2, 3
_STATUS_NAMES = ("converged", "stationary", "max_iterations")
_STATUS_CODES = {name: code for code, name in enumerate(_STATUS_NAMES)}
#: When at most this many environments are still iterating, each finishes in the scalar loop
#: (:func:`quadctl.ik.gauss_newton`): a vectorised iteration costs about as much as ten scalar
#: ones whatever the number of columns still active, and a few environments far from their
#: targets (up to ``max_iterations``) would otherwise set the cost of every tick.
SCALAR_TAIL = 8


class BatchedIKResult(NamedTuple):
    """Result of :meth:`BatchedWholeLegIK.solve` for n environments: the fields of
    :class:`quadctl.ik.IKResult`, stacked.

    Attributes:
        q: (n, 12) joint targets [rad], within the joint limits.
        converged: (n,) every leg reached its target within ``tolerance``.
        reached: (n, 4) per-leg reached flags.
        error_per_leg: (n, 4) remaining foot-position error [m].
        iterations: (n,) QP iterations run.
        status: n status strings: ``"converged"``, ``"stationary"``, ``"max_iterations"`` or
            ``"qp_failed:<solver status>"``.
        backend_solves: (n,) how many of the iterations' QPs went to the backend.
        qp_failed: (n,) the backend reported a QP unsolved (the status starts with ``qp_failed``).
    """

    q: np.ndarray
    converged: np.ndarray
    reached: np.ndarray
    error_per_leg: np.ndarray
    iterations: np.ndarray
    status: tuple[str, ...]
    backend_solves: np.ndarray
    qp_failed: np.ndarray


def jacobian_columns(joint_jacobians: np.ndarray, p_feet: np.ndarray) -> np.ndarray:
    """The foot-position Jacobian columns of :meth:`LegKinematics.jacobian_columns`, batched.

    Args:
        joint_jacobians: (6, 12, n) world-frame joint Jacobians (Pinocchio's ``data.J`` of each
            problem, problems last), linear rows first [m/rad, 1].
        p_feet: (12, n) foot positions at the same configurations, leg-major x y z [m].

    Returns:
        (3, 4, 3, n) ``C[i, k, m, e]``: component ``i`` (x, y, z) of the column ``v + w x p`` of
        joint ``m`` of leg ``k`` of problem ``e`` [m/rad].
    """
    n = p_feet.shape[1]
    v0, v1, v2, w0, w1, w2 = joint_jacobians.reshape(6, 4, 3, n)
    p = p_feet.reshape(4, 3, 1, n)
    px, py, pz = p[:, 0], p[:, 1], p[:, 2]
    out = np.empty((3, 4, 3, n))
    np.add(v0, w1 * pz - w2 * py, out=out[0])
    np.add(v1, w2 * px - w0 * pz, out=out[1])
    np.add(v2, w0 * py - w1 * px, out=out[2])
    return out


def squared_leg_errors(errors: np.ndarray) -> np.ndarray:
    """(4, n) squared norm of each leg's error, ``ex * ex + ey * ey + ez * ez`` in that order,
    given the (12, n) stacked errors, leg-major x y z [m^2]."""
    e = errors.reshape(4, 3, -1)
    ex, ey, ez = e[:, 0], e[:, 1], e[:, 2]
    return ex * ex + ey * ey + ez * ez


def closed_form_steps(
    columns: np.ndarray,
    errors: np.ndarray,
    e2_leg: np.ndarray,
    q: np.ndarray,
    q_min: np.ndarray,
    q_max: np.ndarray,
    config: IKConfig,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`quadctl.ik.closed_form_step` for n problems at once, bitwise equal to it.

    Problems come last in every array, so that each quantity of the four legs is one (4, n) slice
    and the reductions over legs or joints run along the first axis.

    Args:
        columns: (3, 4, 3, n) Jacobian columns of :func:`jacobian_columns` [m/rad].
        errors: (12, n) target minus current foot positions, leg-major x y z [m].
        e2_leg: (4, n) their squared norm per leg [m^2].
        q: (12, n) current joint angles [rad]. q_min, q_max: (12,) joint limits [rad].
        config: damping and step limit.

    Returns:
        ``x`` (12, n), the steps [rad], and ``ok`` (n,): where ``ok`` is False the scalar function
        returns None (a pivot is not positive, or a component violates its bound) and that column
        of ``x`` is meaningless (it may hold NaN). Call inside ``np.errstate(invalid="ignore",
        divide="ignore")`` to silence the warnings of those problems.
    """
    n = q.shape[1]
    # The three joint columns a, b, c of each leg and its error e, components first: (3, 4, 4, n).
    vectors = np.concatenate((columns, errors.reshape(4, 3, 1, n).transpose(1, 0, 2, 3)), axis=2)
    # dots[k, m, l] = vector m . vector l of leg k, summed x + y + z as the scalar
    # a0 * b0 + a1 * b1 + a2 * b2; l = 3 is the error (J^T e).
    products = columns[:, :, :, None] * vectors[:, :, None, :]
    dots = products[0] + products[1] + products[2]
    lam = config.damping + config.error_damping * e2_leg
    # Cholesky factor L of the damped block P = J^T J + lambda I, then L L^T x = J^T e.
    p00 = dots[:, 0, 0] + lam
    l00 = np.sqrt(p00)
    l10 = dots[:, 0, 1] / l00
    l20 = dots[:, 0, 2] / l00
    d11 = dots[:, 1, 1] + lam - l10 * l10
    l11 = np.sqrt(d11)
    l21 = (dots[:, 1, 2] - l20 * l10) / l11
    d22 = dots[:, 2, 2] + lam - l20 * l20 - l21 * l21
    l22 = np.sqrt(d22)
    y0 = dots[:, 0, 3] / l00
    y1 = (dots[:, 1, 3] - l10 * y0) / l11
    y2 = (dots[:, 2, 3] - l20 * y0 - l21 * y1) / l22
    x = np.empty((4, 3, n))
    x2 = np.divide(y2, l22, out=x[:, 2])
    x1 = np.divide(y1 - l21 * x2, l11, out=x[:, 1])
    np.divide(y0 - l10 * x1 - l20 * x2, l00, out=x[:, 0])
    x = x.reshape(NV, n)
    # A pivot that is not positive (or NaN) fails: np.minimum propagates NaN.
    ok = (np.minimum(np.minimum(p00, d11), d22) > 0.0).all(axis=0)
    # The bounds of build_qp: max(q_min - q, -step) <= x <= min(q_max - q, step).
    step = config.step_limit
    lower = np.maximum(q_min[:, None] - q, -step)
    upper = np.minimum(q_max[:, None] - q, step)
    ok &= ((lower <= x) & (x <= upper)).all(axis=0)
    return x, ok


class BatchedWholeLegIK:
    """:class:`quadctl.ik.WholeLegIK` for ``n_envs`` environments, each warm-started from its own
    previous solution.

    Args:
        robot: the robot (limits and Pinocchio model).
        n_envs: number of environments N.
        config: solver settings; ``IKConfig()`` when None. ``extrapolate=True`` is rejected.
        backend_factory: builds one QP backend per environment; ``make_backend(config)`` when None
            (a persistent OSQP problem by default).
        scalar_tail: when at most this many environments are still iterating, they finish in the
            scalar loop (same results, bitwise; 0 keeps every iteration vectorised).
        batched_kinematics: compute the kinematics with :class:`BatchedLegKinematics` where it is
            Pinocchio's to the bit on this robot and the QPs have closed-form steps
            (:attr:`batched_kinematics` says whether it is used); False always asks Pinocchio per
            environment.
    """

    def __init__(
        self,
        robot: Robot,
        n_envs: int,
        config: IKConfig | None = None,
        backend_factory: Callable[[], QPBackend] | None = None,
        scalar_tail: int = SCALAR_TAIL,
        batched_kinematics: bool = True,
    ) -> None:
        if not (isinstance(n_envs, (int, np.integer)) and n_envs >= 1):
            raise ConfigError("BatchedWholeLegIK", "n_envs", n_envs, "integer >= 1")
        if not (isinstance(scalar_tail, (int, np.integer)) and scalar_tail >= 0):
            raise ConfigError("BatchedWholeLegIK", "scalar_tail", scalar_tail, "integer >= 0")
        self.scalar_tail = int(scalar_tail)
        cfg = config if config is not None else IKConfig()
        if cfg.extrapolate:
            raise ConfigError("BatchedWholeLegIK", "config.extrapolate", True, "False (not supported batched)")
        self.robot = robot
        self.n_envs = n = int(n_envs)
        self.config = cfg
        factory = backend_factory if backend_factory is not None else partial(make_backend, cfg)
        #: One kinematics object and one QP backend per environment.
        self.kinematics = [LegKinematics(robot) for _ in range(n)]
        self.backends: list[QPBackend] = [factory() for _ in range(n)]
        self._q_min = robot.q_min.copy()
        self._q_max = robot.q_max.copy()
        self._q_min_list = self._q_min.tolist()
        self._q_max_list = self._q_max.tolist()
        self._q_min_col = self._q_min[:, None]
        self._q_max_col = self._q_max[:, None]
        # WholeLegIK's cold start: the mid-range configuration, clipped the way its _clip does.
        self._q_cold = np.minimum(np.maximum(robot.q_nominal(), self._q_min), self._q_max)
        # Each environment's kinematics at its current configuration, environments last: column e
        # is written by the NumPy pass, or (Pinocchio per environment, and after the scalar tail)
        # copied from Pinocchio's live views (the joint Jacobians and the foot translations).
        self._J = np.zeros((6, NV, n))
        self._P = np.zeros((NV, n))
        foot_ids = [int(i) for i in robot.pin_foot_frame_ids]
        self._copies = [
            (
                kin.update,
                self._J[:, :, e],
                # Pinocchio's live Jacobians, in role order only when the URDF's joint order is
                # (a mapped robot reorders them on each read of joint_jacobians).
                kin.data.J if not kin.mapped else None,
                *(self._P[3 * k : 3 * k + 3, e] for k in range(4)),
                *(kin.data.oMf[fid].translation for fid in foot_ids),
            )
            for e, kin in enumerate(self.kinematics)
        ]
        #: The NumPy kinematics, or None where Pinocchio is asked per environment. Not with
        #: ``closed_form=False``: every QP then goes to the backend, which needs each
        #: environment's Pinocchio object at every iteration anyway.
        use = batched_kinematics and cfg.closed_form
        self.batched_kinematics = BatchedLegKinematics.for_robot(robot) if use else None
        # The configuration the buffers' column e holds, and whether kinematics[e] (Pinocchio) is
        # behind it (only ever with the NumPy kinematics).
        self._q_buffers = np.zeros((n, NV))
        self._pin_behind = np.zeros(n, dtype=bool)
        self._q_warm = np.zeros((n, NV))
        self._has_warm = np.zeros(n, dtype=bool)
        self._kin_at_warm = np.zeros(n, dtype=bool)  # the buffers hold the state at _q_warm[e]

    def reset(self, env_ids: Sequence[int] | np.ndarray | None = None, q: np.ndarray | None = None) -> None:
        """Forget the warm starts of ``env_ids`` (all when None), or set them to ``q`` (n, 12)
        [rad], and reset their QP backends."""
        ids = env_indices("BatchedWholeLegIK.reset", env_ids, self.n_envs)
        if q is not None:
            self._q_warm[ids] = _checked("q", q, (ids.size, NV))
        self._has_warm[ids] = q is not None
        self._kin_at_warm[ids] = False
        for e in ids.tolist():
            self.backends[e].reset()

    def _update(self, env_ids: list[int], q_rows: np.ndarray | None, rows: list[int]) -> None:
        """Kinematics of environment ``env_ids[i]`` at ``q_rows[rows[i]]`` (12,), into the buffers
        (``q_rows`` None: copy the kinematics each environment's Pinocchio object already holds)."""
        if q_rows is not None and self.batched_kinematics is not None:
            q_new = q_rows[rows]
            jac, p_feet = self.batched_kinematics.compute(np.ascontiguousarray(q_new.T))
            self._J[:, :, env_ids] = jac
            self._P[:, env_ids] = p_feet
            self._q_buffers[env_ids] = q_new
            self._pin_behind[env_ids] = True
            return
        copies = self._copies
        self._pin_behind[env_ids] = False
        for e, r in zip(env_ids, rows, strict=True):
            update, j_buf, j_live, p0, p1, p2, p3, t0, t1, t2, t3 = copies[e]
            if q_rows is not None:
                update(q_rows[r])
            j_buf[...] = j_live if j_live is not None else self.kinematics[e].joint_jacobians
            p0[...] = t0
            p1[...] = t1
            p2[...] = t2
            p3[...] = t3

    def _pinocchio_at_buffers(self, env: int) -> None:
        """Bring environment ``env``'s Pinocchio object to the configuration its buffers hold."""
        if self._pin_behind[env]:
            self.kinematics[env].update(self._q_buffers[env])
            self._pin_behind[env] = False

    def solve(self, p_feet_target: np.ndarray, env_ids: Sequence[int] | np.ndarray | None = None) -> BatchedIKResult:
        """Joint angles placing the feet of environments ``env_ids`` (all when None) at
        ``p_feet_target`` (n, 4, 3) [m], body frame, each started from its previous solution."""
        ids = env_indices("BatchedWholeLegIK.solve", env_ids, self.n_envs)
        n = ids.size
        goal = np.ascontiguousarray(_checked("p_feet_target", p_feet_target, (n, 4, 3)).reshape(n, NV).T)
        cfg = self.config
        q_min, q_max = self._q_min_col, self._q_max_col
        full = env_ids is None  # the buffers are then the arrays of this solve: no gathering
        q_rows = self._q_warm[ids]
        cold = ~self._has_warm[ids]
        if cold.any():
            q_rows[cold] = self._q_cold
        stale = np.flatnonzero(~self._kin_at_warm[ids])
        if stale.size:
            self._update(ids[stale].tolist(), q_rows, stale.tolist())
        q = q_rows.T
        jac, p = (self._J, self._P) if full else (self._J[:, :, ids], self._P[:, ids])
        errors = goal - p
        e2 = squared_leg_errors(errors)
        tol2 = cfg.tolerance * cfg.tolerance
        status = np.full(n, _MAX_ITERATIONS, dtype=np.int8)
        iterations = np.zeros(n, dtype=np.int64)
        backend_solves = np.zeros(n, dtype=np.int64)
        failures: dict[int, str] = {}
        converged = e2.max(axis=0) <= tol2
        status[converged] = _CONVERGED
        active = ~converged
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            for _ in range(cfg.max_iterations):
                if not active.any():
                    break
                if cfg.closed_form:
                    x, ok = closed_form_steps(jacobian_columns(jac, p), errors, e2, q, self._q_min, self._q_max, cfg)
                    to_backend = active & ~ok
                else:
                    x, to_backend = np.empty((NV, n)), active.copy()
                if to_backend.any():
                    for r in np.flatnonzero(to_backend).tolist():
                        backend_solves[r] += 1
                        failure = self._backend_step(int(ids[r]), r, x, errors, e2, q)
                        if failure is not None:
                            iterations[r] += 1
                            status[r] = _QP_FAILED
                            failures[r] = failure
                            active[r] = False
                    if not active.any():
                        break
                iterations += active
                # Within the limits (the QP's bounds keep it there; the clip only removes rounding).
                v = q + x
                v = np.where(v < q_min, q_min, v)
                q = np.where(active, np.where(v > q_max, q_max, v), q)
                rows = np.flatnonzero(active)
                self._update(ids[rows].tolist(), q.T.copy(), rows.tolist())
                if not full:
                    jac, p = self._J[:, :, ids], self._P[:, ids]
                errors = goal - p
                e2_prev, e2 = e2, squared_leg_errors(errors)
                converged = active & (e2.max(axis=0) <= tol2)
                improvement = (np.sqrt(e2_prev) - np.sqrt(e2)).max(axis=0)
                stationary = (np.abs(x).max(axis=0) < cfg.min_step) | (improvement < cfg.min_improvement)
                stationary &= active & ~converged
                status[converged] = _CONVERGED
                status[stationary] = _STATIONARY
                active &= ~(converged | stationary)
                tail = np.flatnonzero(active)
                if 0 < tail.size <= self.scalar_tail:
                    self._finish_scalar(tail.tolist(), ids, goal, q, e2, status, iterations, backend_solves, failures)
                    active[tail] = False
                    if not full:
                        jac, p = self._J[:, :, ids], self._P[:, ids]
        q_out = q.T.copy()
        self._q_warm[ids] = q_out
        self._has_warm[ids] = True
        self._kin_at_warm[ids] = True
        err_leg = np.sqrt(e2.T)
        reached = err_leg <= cfg.tolerance
        names = [_STATUS_NAMES[c] if c != _QP_FAILED else "" for c in status.tolist()]
        for r, solver_status in failures.items():
            names[r] = f"qp_failed:{solver_status}"
        return BatchedIKResult(
            q_out, reached.all(axis=1), reached, err_leg, iterations, tuple(names), backend_solves, status == _QP_FAILED
        )

    def _finish_scalar(
        self,
        rows: list[int],
        ids: np.ndarray,
        goal: np.ndarray,
        q: np.ndarray,
        e2: np.ndarray,
        status: np.ndarray,
        iterations: np.ndarray,
        backend_solves: np.ndarray,
        failures: dict[int, str],
    ) -> None:
        """Finish problems ``rows`` with the scalar iterations, from where the vectorised loop left
        them (each environment's buffers are at its ``q``; its Pinocchio object is brought there
        first), writing their end state back."""
        cfg = self.config
        for r in rows:
            env = int(ids[r])
            self._pinocchio_at_buffers(env)
            res = gauss_newton(
                self.kinematics[env],
                self.backends[env],
                cfg,
                goal[:, r].tolist(),
                np.array(q[:, r]),
                self._q_min,
                self._q_max,
                self._q_min_list,
                self._q_max_list,
                int(iterations[r]),
                int(backend_solves[r]),
            )
            q[:, r] = res.q
            e2[:, r] = res.e2_leg
            iterations[r] = res.iterations
            backend_solves[r] = res.backend_solves
            if res.status.startswith("qp_failed:"):
                status[r] = _QP_FAILED
                failures[r] = res.status[len("qp_failed:") :]
            else:
                status[r] = _STATUS_CODES[res.status]
        self._update([int(ids[r]) for r in rows], None, rows)

    def _backend_step(
        self, env: int, r: int, x: np.ndarray, errors: np.ndarray, e2: np.ndarray, q: np.ndarray
    ) -> str | None:
        """Solve problem ``r`` (environment ``env``) by its backend, as the scalar IK does, into
        ``x[:, r]``. None when solved; otherwise the solver's status (the backend is then reset)."""
        self._pinocchio_at_buffers(env)
        # Fresh contiguous arrays, as the scalar IK passes: build_qp's small matmuls must take
        # the same code path for the same rounding.
        problem = build_qp(
            self.kinematics[env].leg_jacobian_blocks(),
            np.array(errors[:, r]),
            np.array(q[:, r]),
            self._q_min,
            self._q_max,
            self.config,
            np.array(e2[:, r]),
        )
        backend = self.backends[env]
        sol = backend.solve(problem)
        if sol.found:
            x[:, r] = sol.x
            return None
        backend.reset()
        return sol.status


def _checked(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of ``shape``; :class:`IKInputError` otherwise or if not finite."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise IKInputError(name, f"cannot be read as a float array ({exc})") from exc
    if arr.shape != shape:
        raise IKInputError(name, f"has shape {arr.shape}; expected {shape}")
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr)).tolist()
        raise IKInputError(name, f"holds NaN or infinite values at indices {bad}")
    return arr
