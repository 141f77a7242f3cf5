"""The batched controller: N :class:`quadctl.controller.AdaptiveController` instances in one.

:class:`BatchedAdaptiveController` steps the controllers of N environments at once: gait-parameter
deltas accumulated and clamped to the :class:`GaitRanges`, foot residuals clamped to
``residual_scale``, heading hold, attitude levelling, then :class:`BatchedWholeLegIK`. Fed the
same inputs, every output is bitwise the one of N independent scalar controllers: each stage is
the scalar expression in the same operation order on arrays. The scalar ``min``/``max`` and
conditional clamps keep the first argument on a tie (``-0.0`` against ``0.0``), which
``np.minimum``/``np.maximum`` do not, so they are written as ``np.where``. The levelling rotation's
cosines and sines are computed with :mod:`math`, per environment, because NumPy's vectorised
``np.cos``/``np.sin`` may use SIMD implementations that differ from libm in the last bit.

Each environment has its own gait pattern (:meth:`BatchedAdaptiveController.set_pattern`, or the
``pattern`` of its nominal :class:`GaitParams`) and its own command
(:meth:`BatchedAdaptiveController.set_command`): environments without one run the open-loop gait,
exactly as before; those with one follow it as the scalar controller does (acceleration ramp,
twist-following stance, Raibert landing points, a held heading that advances with the command).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from quadctl.batched.gait import BatchedTrotGait, checked_phase
from quadctl.batched.ik import SCALAR_TAIL, BatchedIKResult, BatchedWholeLegIK
from quadctl.batched.indexing import env_indices
from quadctl.commands import BodyCommand, CommandConfig, CommandRanges
from quadctl.controller import DEFAULT_RESIDUAL_SCALE, PARAM_ACTIONS
from quadctl.errors import ActionError, ConfigError
from quadctl.gait import GAIT_PATTERNS, PARAM_NAMES, GaitParams, GaitRanges
from quadctl.ik import NV, IKConfig, QPBackend
from quadctl.robot import Robot

_TWO_PI = 2 * math.pi


class BatchedControlOutput(NamedTuple):
    """One controller tick of n environments (all N for :meth:`BatchedAdaptiveController.step`).

    Attributes:
        q_target: (n, 12) joint position targets [rad] (the last good ones where IK failed).
        p_feet_target: (n, 4, 3) final foot targets in the body frame [m].
        swing: (n, 4) swing flags.
        leg_phase: (n, 4) leg phases in [0, 1).
        params: (n, 4) gait parameters used this tick, in ``PARAM_NAMES`` order [m, m, s, m].
        duty_factor: (n,) stance fraction of the gait.
        ik_failed: (n,) the QP reported no solution, so ``q_target`` was held.
        ik_iterations: (n,) IK iterations of this tick.
        ik_backend_solves: (n,) of them, QPs solved by the backend.
        ik_error_per_leg: (n, 4) remaining foot-position error of the IK [m].
        ik_status: n IK status strings (see :class:`quadctl.ik.IKResult`).
    """

    q_target: np.ndarray
    p_feet_target: np.ndarray
    swing: np.ndarray
    leg_phase: np.ndarray
    params: np.ndarray
    duty_factor: np.ndarray
    ik_failed: np.ndarray
    ik_iterations: np.ndarray
    ik_backend_solves: np.ndarray
    ik_error_per_leg: np.ndarray
    ik_status: tuple[str, ...]


def _action_array(name: str, value: object, shape: tuple[int, ...], alt_shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of ``shape`` (reshaped from ``alt_shape``); :class:`ActionError`
    for any other shape or a non-finite value."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ActionError(f"{name} cannot be read as numbers: {exc}") from exc
    if a.shape == alt_shape:
        a = a.reshape(shape)
    if a.shape != shape:
        raise ActionError(f"{name} must have shape {shape} or {alt_shape}; got {a.shape}")
    if not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a)).tolist()
        raise ActionError(f"{name} must be finite; non-finite at indices {bad}")
    return a


class BatchedAdaptiveController:
    """``n_envs`` adaptive controllers stepped together (see :class:`quadctl.controller.AdaptiveController`).

    Args:
        robot: the robot.
        n_envs: number of environments N.
        params: nominal gait parameters: one :class:`GaitParams` for all environments or a
            sequence of N; ``ranges.defaults()`` when None. They must lie within ``ranges``.
        ranges: parameter ranges; ``GaitRanges()`` when None. Their lower bounds must be valid
            :class:`GaitParams` (the scalar controller would raise on reaching them).
        ik_config: IK settings; ``IKConfig()`` when None (``extrapolate=True`` is rejected).
        attitude_gain: fraction of the measured roll and pitch that the foot targets cancel, [0, 1].
        heading_gain: stroke-length difference per radian of heading error [m/rad].
        max_stride_delta: bound of that difference [m].
        residual_scale: bound of each foot-residual component [m].
        residual_scale_z: bound of the vertical components [m]; ``residual_scale`` when None.
        backend_factory: builds each environment's QP backend; ``quadctl.ik.make_backend(ik_config)``
            when None.
        scalar_tail: see :class:`BatchedWholeLegIK`.
        command_ranges: the commands :meth:`set_command` accepts; ``CommandRanges()`` when None.
        command_config: how the gaits follow a command; ``CommandConfig()`` when None (each
            environment's reach taken at its nominal body height).
        param_action: how :meth:`apply_action`'s parameter entries act, ``"delta"`` or
            ``"offset"`` (:data:`quadctl.controller.PARAM_ACTIONS`).
    """

    def __init__(
        self,
        robot: Robot,
        n_envs: int,
        params: GaitParams | Sequence[GaitParams] | None = None,
        ranges: GaitRanges | None = None,
        ik_config: IKConfig | None = None,
        attitude_gain: float = 0.5,
        heading_gain: float = 0.15,
        max_stride_delta: float = 0.02,
        residual_scale: float = DEFAULT_RESIDUAL_SCALE,
        backend_factory: Callable[[], QPBackend] | None = None,
        scalar_tail: int = SCALAR_TAIL,
        *,
        command_ranges: CommandRanges | None = None,
        command_config: CommandConfig | None = None,
        param_action: str = "delta",
        residual_scale_z: float | None = None,
    ) -> None:
        owner = "BatchedAdaptiveController"
        if not (isinstance(n_envs, (int, np.integer)) and n_envs >= 1):
            raise ConfigError(owner, "n_envs", n_envs, "integer >= 1")
        n = int(n_envs)
        if param_action not in PARAM_ACTIONS:
            raise ConfigError(owner, "param_action", param_action, f"one of {list(PARAM_ACTIONS)}")
        self.param_action = param_action
        self.robot = robot
        self.n_envs = n
        self.ranges = ranges if ranges is not None else GaitRanges()
        nominal = params if params is not None else self.ranges.defaults()
        nominal_list = [nominal] * n if isinstance(nominal, GaitParams) else list(nominal)
        if len(nominal_list) != n or not all(isinstance(p, GaitParams) for p in nominal_list):
            raise ConfigError(owner, "params", params, f"None, one GaitParams or a sequence of {n}")
        lo, hi = self.ranges.lows(), self.ranges.highs()
        for p in nominal_list:
            for name, v, a, b in zip(PARAM_NAMES, p.as_array(), lo, hi, strict=True):
                if not a <= v <= b:
                    raise ConfigError("GaitParams", name, float(v), f"[{a}, {b}] (the robot's GaitRanges)")
            # Every clamped value is then a valid GaitParams, as the scalar apply_action requires.
            GaitParams.from_array(lo, duty_factor=p.duty_factor)
        for name, value, allowed in (
            ("attitude_gain", attitude_gain, (0.0, 1.0)),
            ("heading_gain", heading_gain, (0.0, math.inf)),
            ("max_stride_delta", max_stride_delta, (0.0, math.inf)),
            ("residual_scale", residual_scale, (0.0, math.inf)),
            ("residual_scale_z", residual_scale if residual_scale_z is None else residual_scale_z, (0.0, math.inf)),
        ):
            if not (np.isfinite(value) and allowed[0] <= value <= allowed[1]):
                raise ConfigError(owner, name, value, "[0, 1]" if allowed[1] == 1.0 else ">= 0")
        self.attitude_gain = float(attitude_gain)
        self.heading_gain = float(heading_gain)
        self.max_stride_delta = float(max_stride_delta)
        self.residual_scale = float(residual_scale)
        self.residual_scale_z = self.residual_scale if residual_scale_z is None else float(residual_scale_z)
        self._bound = np.tile([self.residual_scale, self.residual_scale, self.residual_scale_z], 4)
        #: (N, 4) nominal parameters and (N,) duty factors of each environment.
        self.nominal_params = np.array([p.as_array() for p in nominal_list])
        self.nominal_duty = np.array([float(p.duty_factor) for p in nominal_list])
        self.nominal_params.flags.writeable = False
        self.nominal_duty.flags.writeable = False
        self._lo, self._hi = lo, hi
        # +1 for left legs (y > 0): they lengthen their stroke to turn right.
        self._side = np.array([1.0 if leg.p_hip_in_body[1] > 0 else -1.0 for leg in robot.legs])
        self._patterns = [p.pattern for p in nominal_list]
        self.command_ranges = command_ranges if command_ranges is not None else CommandRanges()
        self.command_config = command_config if command_config is not None else CommandConfig()
        for name, value, kind in (
            ("command_ranges", self.command_ranges, CommandRanges),
            ("command_config", self.command_config, CommandConfig),
        ):
            if not isinstance(value, kind):
                raise ConfigError(owner, name, value, f"None or a {kind.__name__}")
        #: (N,) bound of each environment's landing offsets under a command [m].
        self.placement_reach = np.array([self.command_config.reach(robot, p.body_height) for p in nominal_list])
        self.placement_reach.flags.writeable = False
        self.gait = BatchedTrotGait(robot, n, np.array([GAIT_PATTERNS[p].offsets for p in self._patterns]))
        self.ik = BatchedWholeLegIK(robot, n, ik_config, backend_factory, scalar_tail)
        self._params = self.nominal_params.copy()
        self._duty = self.nominal_duty.copy()
        self._residuals = np.zeros((n, NV))
        self._heading = np.zeros(n)
        self._heading_set = np.zeros(n, dtype=bool)
        self._q_good = np.tile(robot.q_nominal(), (n, 1))
        self._ik_failures = np.zeros(n, dtype=np.int64)
        # Commands: the one set per environment (valid where _has_command), the one its gait
        # follows (valid where _followed_set), and whether it ticked since its reset.
        self._has_command = np.zeros(n, dtype=bool)
        self._command = np.zeros((n, 3))
        self._followed = np.zeros((n, 3))
        self._followed_set = np.zeros(n, dtype=bool)
        self._ticked = np.zeros(n, dtype=bool)
        #: (N, 12) foothold offsets, x y z per leg (set_foot_lift), or None.
        self._foot_lift: np.ndarray | None = None

    def set_foot_lift(self, z: np.ndarray | None) -> None:
        """Vertical offsets (N, 4) [m] of every environment's foot targets from the next tick on,
        as ``AdaptiveController.set_foot_lift``, or None for none."""
        if z is None:
            self._foot_lift = None
            return
        z = _action_array("foot lift", z, (self.n_envs, 4), (self.n_envs, 4))
        lift = np.zeros((self.n_envs, 4, 3))
        lift[:, :, 2] = z
        self._foot_lift = lift.reshape(self.n_envs, NV)

    @property
    def params(self) -> np.ndarray:
        """(N, 4) gait parameters in force, ``PARAM_NAMES`` order [m, m, s, m] (a copy)."""
        return self._params.copy()

    @property
    def duty_factor(self) -> np.ndarray:
        """(N,) duty factors in force (a copy)."""
        return self._duty.copy()

    @property
    def residuals(self) -> np.ndarray:
        """(N, 4, 3) foot residuals in force [m] (a copy)."""
        return self._residuals.reshape(self.n_envs, 4, 3).copy()

    @property
    def ik_failures(self) -> np.ndarray:
        """(N,) ticks since each environment's reset whose QP failed (a copy)."""
        return self._ik_failures.copy()

    @property
    def patterns(self) -> tuple[str, ...]:
        """The gait pattern of each environment (N names of :data:`GAIT_PATTERNS`)."""
        return tuple(self._patterns)

    @property
    def has_command(self) -> np.ndarray:
        """(N,) environments with a command in force (a copy)."""
        return self._has_command.copy()

    @property
    def commands(self) -> np.ndarray:
        """(N, 3) the command of each environment (vx, vy, yaw rate) [m/s, m/s, rad/s]; NaN
        rows where none is in force (a copy)."""
        return np.where(self._has_command[:, None], self._command, np.nan)

    @property
    def followed_commands(self) -> np.ndarray:
        """(N, 3) the command each gait followed at its last tick; NaN rows where none (a copy)."""
        return np.where((self._has_command & self._followed_set)[:, None], self._followed, np.nan)

    def gait_params(self, env: int) -> GaitParams:
        """The parameters in force in environment ``env`` as a :class:`GaitParams`."""
        return GaitParams.from_array(self._params[env], duty_factor=float(self._duty[env]), pattern=self._patterns[env])

    def set_command(self, commands: np.ndarray, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Commands (n, 3) (vx, vy, yaw rate) [m/s, m/s, rad/s], body frame, for environments
        ``env_ids`` (all when None), as ``BaselineController.set_command``; every row is checked
        against ``command_ranges`` before any is applied.

        Raises:
            quadctl.commands.CommandError: a component is a bool, a string, not finite or out of
                range (the message names it and its range).
            ActionError: ``commands`` does not have shape (n, 3).
        """
        ids = env_indices("BatchedAdaptiveController.set_command", env_ids, self.n_envs)
        rows = commands.tolist() if isinstance(commands, np.ndarray) else commands
        if isinstance(rows, (str, bytes)) or not hasattr(rows, "__len__") or len(rows) != ids.size:
            raise ActionError(f"commands must have shape ({ids.size}, 3); got {commands!r}")
        checked: list[BodyCommand] = []
        for row in rows:
            if isinstance(row, (str, bytes)) or not hasattr(row, "__len__") or len(row) != 3:
                raise ActionError(f"commands must have shape ({ids.size}, 3); got a row {row!r}")
            checked.append(self.command_ranges.check(*row))
        self._command[ids] = np.array(checked, dtype=float).reshape(ids.size, 3)
        self._has_command[ids] = True

    def clear_command(self, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Return environments ``env_ids`` (all when None) to the open-loop gait."""
        ids = env_indices("BatchedAdaptiveController.clear_command", env_ids, self.n_envs)
        self._has_command[ids] = False
        self._followed_set[ids] = False
        self.gait.stop_command(ids)

    def set_pattern(
        self, pattern: str, env_ids: Sequence[int] | np.ndarray | None = None, duty_factor: float | None = None
    ) -> None:
        """Gait pattern ``pattern`` at ``duty_factor`` (None: the pattern's) for environments
        ``env_ids`` (all when None), as ``BaselineController.set_pattern`` (also their nominal)."""
        ids = env_indices("BatchedAdaptiveController.set_pattern", env_ids, self.n_envs)
        duty = GaitParams(pattern=pattern, duty_factor=duty_factor).duty_factor  # checks both
        self.gait.set_offsets(ids, np.array(GAIT_PATTERNS[pattern].offsets))
        nominal_duty = self.nominal_duty.copy()
        nominal_duty[ids] = duty
        nominal_duty.flags.writeable = False
        self.nominal_duty = nominal_duty
        self._duty[ids] = duty
        for i in ids.tolist():
            self._patterns[i] = pattern

    def reset(
        self,
        env_ids: Sequence[int] | np.ndarray | None = None,
        q_measured: np.ndarray | None = None,
        phase: np.ndarray | float = 0.0,
    ) -> None:
        """Restart environments ``env_ids`` (all when None), as ``AdaptiveController.reset``.

        Their gait restarts at ``phase`` (scalar or (n,)), the parameters return to nominal, the
        residuals to zero, the held heading is forgotten, and the IK warm start becomes
        ``q_measured`` (n, 12) [rad] (the cold start when None), with a fresh QP backend. Their
        commands stay in force; their gaits restart them from the neutral stance.
        """
        ids = env_indices("BatchedAdaptiveController.reset", env_ids, self.n_envs)
        phase = checked_phase(phase, ids.shape)  # before the IK reset, so that nothing changes on an error
        self.ik.reset(ids, q_measured)  # checks q_measured before changing anything
        self.gait.reset(ids, phase)
        self._params[ids] = self.nominal_params[ids]
        self._duty[ids] = self.nominal_duty[ids]
        self._residuals[ids] = 0.0
        self._heading_set[ids] = False
        self._q_good[ids] = self.robot.q_nominal() if q_measured is None else np.asarray(q_measured, dtype=float)
        self._ik_failures[ids] = 0
        self._followed_set[ids] = False
        self._ticked[ids] = False

    def apply_action(self, param_deltas: np.ndarray | None, residuals: np.ndarray | None) -> None:
        """Accumulate gait-parameter deltas (or set the offsets) and set the foot residuals of
        every environment.

        Both are checked before either is applied.

        Args:
            param_deltas: (N, 4) values in ``PARAM_NAMES`` order (units of each parameter), or
                None: increments of the parameters in force (``param_action="delta"``) or offsets
                from each environment's nominal parameters (``"offset"``); the sums are clamped to
                the ranges. Not applied for the environments whose command set is the zero
                command, with ``CommandConfig.hold_params``.
            residuals: (N, 12) (leg-major) or (N, 4, 3) foot offsets in the body frame [m], or
                None; each component is clamped to ``[-residual_scale, residual_scale]`` (the
                vertical ones to ``residual_scale_z``).
        """
        n = self.n_envs
        d = None if param_deltas is None else _action_array("param_deltas", param_deltas, (n, 4), (n, 4))
        r = None if residuals is None else _action_array("residuals", residuals, (n, NV), (n, 4, 3))
        if d is not None:
            v = (self.nominal_params if self.param_action == "offset" else self._params) + d
            lo, hi = self._lo, self._hi
            v = np.where(v < lo, lo, np.where(v > hi, hi, v))
            if self.command_config.holds_params_standing:
                standing = self._has_command & (self._command == 0.0).all(axis=1)
                v = np.where(standing[:, None], self._params, v)
            self._params = v
        if r is not None:
            bound = self._bound  # (12,): r is (N, 12) here
            self._residuals = np.where(r < -bound, -bound, np.where(r > bound, bound, r))

    def standing_targets(self, env_ids: Sequence[int] | np.ndarray | None = None) -> BatchedControlOutput:
        """Joint targets of the neutral stance at the current body height of environments
        ``env_ids`` (all when None), as ``AdaptiveController.standing_targets`` (an IK solve from
        each one's warm start, which it updates)."""
        ids = env_indices("BatchedAdaptiveController.standing_targets", env_ids, self.n_envs)
        p = np.repeat(self.gait.p_neutral[None], ids.size, axis=0)
        p[:, :, 2] = -self._params[ids, 3:4]
        n = ids.size
        return self._solve(p, np.zeros((n, 4), dtype=bool), np.zeros((n, 4)), ids, env_ids is None)

    def step(
        self, dt: float, body_rpy: np.ndarray | None = None, body_velocity: np.ndarray | None = None
    ) -> BatchedControlOutput:
        """Advance every gait by ``dt`` [s] and return the joint targets of all N environments.

        Args:
            dt: controller period [s], > 0.
            body_rpy: optional (N, 3) measured body roll, pitch and yaw [rad], for attitude
                levelling and heading hold; without it the gaits run open loop.
            body_velocity: optional (N, 3) measured linear body velocity in the body frame [m/s],
                for the Raibert feedback of the environments under a command (checked only while
                one has a command); without it the placement assumes the commanded velocity.
        """
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError("BatchedAdaptiveController.step", "dt", dt, "> 0 s")
        n = self.n_envs
        has_command = self._has_command
        any_command = bool(has_command.any())
        velocity = None
        if any_command:
            if body_velocity is not None:
                velocity = _action_array("body_velocity", body_velocity, (n, 3), (n, 3))[:, :2]
            followed = self._ramp(dt)
            # The held heading advances with the followed yaw rate.
            turning = has_command & self._heading_set
            advanced = np.remainder(self._heading + followed[:, 2] * dt + math.pi, _TWO_PI) - math.pi
            self._heading = np.where(turning, advanced, self._heading)
        stride_delta = None
        delta = None
        if body_rpy is not None:
            try:
                rpy = np.asarray(body_rpy, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ActionError(f"body_rpy must be ({n}, 3) finite angles [rad]: {exc}") from exc
            if rpy.shape != (n, 3) or not np.isfinite(rpy).all():
                raise ActionError(f"body_rpy must be ({n}, 3) finite angles [rad]; got {body_rpy!r}")
            yaw = rpy[:, 2]
            if not self._heading_set.all():
                unset = ~self._heading_set
                self._heading[unset] = yaw[unset]
                self._heading_set[unset] = True
            yaw_error = np.remainder(yaw - self._heading + math.pi, _TWO_PI) - math.pi
            limit = self.max_stride_delta
            delta = self.heading_gain * yaw_error
            delta = np.where(-limit > delta, -limit, delta)
            delta = np.where(limit < delta, limit, delta)
            stride_delta = self._side * delta[:, None]
        params = self._params
        self.gait.advance(dt, params[:, 2])
        targets = self.gait.foot_targets(params, self._duty, stride_delta)
        p_feet, swing = targets.p_feet, targets.swing
        if any_command:
            correction = (params[:, 1] - self.nominal_params[:, 1])[:, None]
            extra = np.broadcast_to(correction, (n, 4)) if delta is None else correction + self._side * delta[:, None]
            hold = (followed == 0.0).all(axis=1) if self.command_config.idle == "stand" else np.zeros(n, dtype=bool)
            start = has_command & ~self.gait.command_active
            if start.any():
                ids = np.flatnonzero(start)
                self.gait.start_command(ids, params, self._duty, ~self._ticked[ids], hold[ids])
            commanded = self.gait.command_targets(
                dt,
                params,
                self._duty,
                followed,
                velocity,
                extra,
                self.command_config.raibert_gain,
                self.placement_reach,
                hold,
                has_command,
            )
            p_feet = np.where(has_command[:, None, None], commanded.p_feet, p_feet)
            swing = np.where(has_command[:, None], commanded.swing, swing)
        self._ticked[:] = True
        p = p_feet.reshape(n, NV) + self._residuals
        if self._foot_lift is not None:
            p = p + self._foot_lift
        if body_rpy is not None and self.attitude_gain > 0.0:
            p = _rotate_rows_rp(p, (self.attitude_gain * rpy[:, 0]).tolist(), (self.attitude_gain * rpy[:, 1]).tolist())
        return self._solve(p.reshape(n, 4, 3), swing, targets.leg_phase, None, True)

    def _ramp(self, dt: float) -> np.ndarray:
        """The (N, 3) commands the gaits follow this tick (``quadctl.commands.ramp`` per
        environment, from rest after a reset, else from the open-loop forward speed); stored
        for the environments with a command."""
        has_command = self._has_command
        start_speed = np.where(self._ticked, self._params[:, 1] / (self._duty * self._params[:, 2]), 0.0)
        start = np.zeros((self.n_envs, 3))
        start[:, 0] = start_speed
        value = np.where(self._followed_set[:, None], self._followed, start)
        target = self._command
        config = self.command_config
        out = np.empty_like(value)
        for cols, limit in ((slice(0, 2), config.max_acceleration), (slice(2, 3), config.max_yaw_acceleration)):
            v, t = value[:, cols], target[:, cols]
            if limit is None:
                out[:, cols] = t
            else:
                step = limit * dt
                d = t - v
                out[:, cols] = np.where(d < -step, v - step, np.where(d > step, v + step, t))
        self._followed = np.where(has_command[:, None], out, self._followed)
        self._followed_set |= has_command
        return out

    def _solve(
        self, p: np.ndarray, swing: np.ndarray, leg_phase: np.ndarray, ids: np.ndarray | None, full: bool
    ) -> BatchedControlOutput:
        result: BatchedIKResult = self.ik.solve(p, None if full else ids)
        failed = result.qp_failed
        if full:
            self._ik_failures += failed
            self._q_good = np.where(failed[:, None], self._q_good, result.q)
            q_target, params, duty = self._q_good.copy(), self._params.copy(), self._duty.copy()
        else:
            self._ik_failures[ids] += failed
            q_target = np.where(failed[:, None], self._q_good[ids], result.q)
            self._q_good[ids] = q_target
            params, duty = self._params[ids], self._duty[ids]
        return BatchedControlOutput(
            q_target,
            p,
            swing,
            leg_phase,
            params,
            duty,
            failed,
            result.iterations,
            result.backend_solves,
            result.error_per_leg,
            result.status,
        )


def _rotate_rows_rp(p: np.ndarray, roll: list[float], pitch: list[float]) -> np.ndarray:
    """:func:`quadctl.controller._rotate_rows_rp` for N environments: rows of ``p`` (N, 12),
    leg-major x y z [m], times ``R_y(pitch) @ R_x(roll)`` per environment ((N,) angles [rad])."""
    cr = np.array([math.cos(v) for v in roll])[:, None]
    sr = np.array([math.sin(v) for v in roll])[:, None]
    cp = np.array([math.cos(v) for v in pitch])[:, None]
    sp = np.array([math.sin(v) for v in pitch])[:, None]
    spsr, spcr, cpsr, cpcr = sp * sr, sp * cr, cp * sr, cp * cr
    p3 = p.reshape(-1, 4, 3)
    x, y, z = p3[:, :, 0], p3[:, :, 1], p3[:, :, 2]
    out = np.empty_like(p3)
    out[:, :, 0] = x * cp - z * sp
    out[:, :, 1] = x * spsr + y * cr + z * cpsr
    out[:, :, 2] = x * spcr - y * sr + z * cpcr
    return out.reshape(-1, NV)
