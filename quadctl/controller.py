"""The controllers users import: gait -> foot targets -> residuals -> QP IK -> joint targets.

:class:`BaselineController` runs the hand-designed trot with fixed gait parameters.
:class:`AdaptiveController` adds what a policy controls: gait-parameter deltas, accumulated and
clamped to the robot's :class:`GaitRanges`, and per-leg foot residuals clamped to
``residual_scale``. Neither knows anything about the simulator: they take time steps and,
optionally, the measured body roll and pitch, and return joint targets.

Heading hold (``heading_gain``): with the measured yaw, the legs of one side lengthen their stroke
and the other side's shorten by ``heading_gain * yaw_error`` [m] (at most ``max_stride_delta``), a
differential-drive turn back to the heading held at the first tick after :meth:`reset`.

Attitude levelling (``attitude_gain``): the foot targets of a level body are rotated into the
measured body frame by ``gain * (roll, pitch)``, so on a slope the legs keep the trunk level
instead of following the ground. ``attitude_gain = 0`` turns it off.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from quadctl.errors import ActionError, ConfigError
from quadctl.gait import PARAM_NAMES, GaitParams, GaitRanges, TrotGait
from quadctl.ik import IKConfig, IKResult, WholeLegIK
from quadctl.robot import Robot

#: Default bound of each foot-residual component [m].
DEFAULT_RESIDUAL_SCALE = 0.01


class ControlOutput(NamedTuple):
    """One controller tick.

    Attributes:
        q_target: (12,) joint position targets [rad] (the last good ones when IK failed).
        p_feet_target: (4, 3) final foot targets in the body frame [m].
        swing: (4,) swing flags.
        leg_phase: (4,) leg phases in [0, 1).
        params: gait parameters used this tick.
        ik: the IK result of this tick.
        ik_failed: the QP reported no solution, so ``q_target`` was held.
    """

    q_target: np.ndarray
    p_feet_target: np.ndarray
    swing: np.ndarray
    leg_phase: np.ndarray
    params: GaitParams
    ik: IKResult
    ik_failed: bool


def _rotation_rp(roll: float, pitch: float) -> np.ndarray:
    """R_y(pitch) @ R_x(roll)."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return np.array([[cp, sp * sr, sp * cr], [0.0, cr, -sr], [-sp, cp * sr, cp * cr]])


class BaselineController:
    """Hand-designed diagonal trot with fixed gait parameters.

    Args:
        robot: the robot.
        params: gait parameters; ``ranges.defaults()`` when None.
        ranges: parameter ranges; ``GaitRanges()`` when None. ``params`` must lie within them.
        ik_config: IK settings; ``IKConfig()`` when None.
        attitude_gain: fraction of the measured roll and pitch that the foot targets cancel.
        heading_gain: stroke-length difference per radian of heading error [m/rad].
        max_stride_delta: bound of that difference [m].
    """

    def __init__(
        self,
        robot: Robot,
        params: GaitParams | None = None,
        ranges: GaitRanges | None = None,
        ik_config: IKConfig | None = None,
        attitude_gain: float = 0.5,
        heading_gain: float = 0.15,
        max_stride_delta: float = 0.02,
    ) -> None:
        self.robot = robot
        self.ranges = ranges if ranges is not None else GaitRanges()
        self.nominal_params = params if params is not None else self.ranges.defaults()
        values = self.nominal_params.as_array()
        lo, hi = self.ranges.lows(), self.ranges.highs()
        for name, v, a, b in zip(PARAM_NAMES, values, lo, hi, strict=True):
            if not a <= v <= b:
                raise ConfigError("GaitParams", name, float(v), f"[{a}, {b}] (the robot's GaitRanges)")
        if not (np.isfinite(attitude_gain) and 0.0 <= attitude_gain <= 1.0):
            raise ConfigError("BaselineController", "attitude_gain", attitude_gain, "[0, 1]")
        self.attitude_gain = float(attitude_gain)
        for name, value in (("heading_gain", heading_gain), ("max_stride_delta", max_stride_delta)):
            if not (np.isfinite(value) and value >= 0):
                raise ConfigError("BaselineController", name, value, ">= 0")
        self.heading_gain = float(heading_gain)
        self.max_stride_delta = float(max_stride_delta)
        # +1 for left legs (y > 0): they lengthen their stroke to turn right.
        self._side = np.array([1.0 if leg.p_hip_in_body[1] > 0 else -1.0 for leg in robot.legs])
        self._heading: float | None = None
        self.gait = TrotGait(robot)
        self.ik = WholeLegIK(robot, ik_config)
        self.params = self.nominal_params
        self._q_good = robot.q_nominal()
        self.ik_failures = 0

    def reset(self, q_measured: np.ndarray | None = None, phase: float = 0.0) -> None:
        """Restart the gait and the IK warm start (from ``q_measured`` (12,) [rad] if given)."""
        self.gait.reset(phase)
        self.params = self.nominal_params
        self.ik.reset(q_measured)
        self._q_good = self.robot.q_nominal() if q_measured is None else np.array(q_measured, dtype=float)
        self.ik_failures = 0
        self._heading = None

    def _residuals(self) -> np.ndarray:
        return np.zeros((4, 3))

    def standing_targets(self) -> ControlOutput:
        """Joint targets of the neutral stance at the current body height (no stepping)."""
        p = self.gait.p_neutral.copy()
        p[:, 2] = -self.params.body_height
        return self._solve(p, np.zeros(4, dtype=bool), np.zeros(4))

    def step(self, dt: float, body_rpy: np.ndarray | None = None) -> ControlOutput:
        """Advance the gait by ``dt`` [s] and return the joint targets.

        Args:
            dt: controller period [s], > 0.
            body_rpy: optional (3,) measured body roll, pitch and yaw [rad], for attitude
                levelling and heading hold; without it the gait runs open loop.
        """
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError("BaselineController.step", "dt", dt, "> 0 s")
        rpy = None
        stride_delta = None
        if body_rpy is not None:
            arr = np.asarray(body_rpy, dtype=float)
            rpy = arr.tolist() if arr.shape == (3,) else None
            if rpy is None or not all(math.isfinite(v) for v in rpy):
                raise ActionError(f"body_rpy must be 3 finite angles [rad]; got {arr!r}")
            if self._heading is None:
                self._heading = rpy[2]
            yaw_error = (rpy[2] - self._heading + math.pi) % (2 * math.pi) - math.pi
            limit = self.max_stride_delta
            stride_delta = self._side * min(max(self.heading_gain * yaw_error, -limit), limit)
        self.gait.advance(dt, self.params)
        state = self.gait.foot_targets(self.params, stride_delta)
        p = state.p_feet + self._residuals()
        if rpy is not None and self.attitude_gain > 0.0:
            rot = _rotation_rp(self.attitude_gain * rpy[0], self.attitude_gain * rpy[1])
            p = p @ rot  # row-wise R^T p: level-frame targets seen from the tilted body
        return self._solve(p, state.swing, state.leg_phase)

    def _solve(self, p: np.ndarray, swing: np.ndarray, leg_phase: np.ndarray) -> ControlOutput:
        result = self.ik.solve(p)
        failed = result.status.startswith("qp_failed")
        if failed:
            self.ik_failures += 1
        else:
            self._q_good = result.q
        return ControlOutput(self._q_good.copy(), p, swing, leg_phase, self.params, result, failed)


class AdaptiveController(BaselineController):
    """Baseline plus gait-parameter deltas and foot residuals from a policy.

    Args:
        residual_scale: bound of each residual component [m] (default 0.01).
        Other arguments as :class:`BaselineController`.
    """

    def __init__(
        self,
        robot: Robot,
        params: GaitParams | None = None,
        ranges: GaitRanges | None = None,
        ik_config: IKConfig | None = None,
        attitude_gain: float = 0.5,
        heading_gain: float = 0.15,
        max_stride_delta: float = 0.02,
        residual_scale: float = DEFAULT_RESIDUAL_SCALE,
    ) -> None:
        super().__init__(robot, params, ranges, ik_config, attitude_gain, heading_gain, max_stride_delta)
        if not (np.isfinite(residual_scale) and residual_scale >= 0):
            raise ConfigError("AdaptiveController", "residual_scale", residual_scale, ">= 0 m")
        self.residual_scale = float(residual_scale)
        self.residuals = np.zeros((4, 3))
        self._lo, self._hi = self.ranges.lows(), self.ranges.highs()

    def reset(self, q_measured: np.ndarray | None = None, phase: float = 0.0) -> None:
        super().reset(q_measured, phase)
        self.residuals = np.zeros((4, 3))

    def apply_action(self, param_deltas: np.ndarray | None, residuals: np.ndarray | None) -> None:
        """Accumulate gait-parameter deltas and set the foot residuals.

        Args:
            param_deltas: (4,) increments in ``PARAM_NAMES`` order (units of each parameter), or
                None; the sums are clamped to the ranges.
            residuals: (4, 3) foot offsets in the body frame [m], or None; each component is
                clamped to ``[-residual_scale, residual_scale]``.
        """
        if param_deltas is not None:
            d = np.asarray(param_deltas, dtype=float)
            if d.shape != (4,) or not np.isfinite(d).all():
                raise ActionError(f"param_deltas must be 4 finite numbers; got shape {d.shape}")
            values = np.minimum(np.maximum(self.params.as_array() + d, self._lo), self._hi)
            self.params = GaitParams.from_array(values, self.params.duty_factor)
        if residuals is not None:
            r = np.asarray(residuals, dtype=float)
            if r.shape != (4, 3) or not np.isfinite(r).all():
                raise ActionError(f"residuals must be (4, 3) finite numbers; got shape {r.shape}")
            self.residuals = np.minimum(np.maximum(r, -self.residual_scale), self.residual_scale)

    def _residuals(self) -> np.ndarray:
        return self.residuals
