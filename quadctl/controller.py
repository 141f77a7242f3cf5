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
from operator import add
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


def _finite_floats(name: str, value: np.ndarray | list[float], shape: tuple[int, ...]) -> list[float]:
    """``value`` as a flat list of floats; :class:`ActionError` unless it has ``shape`` (or, as a
    flat list, as many elements) and is finite."""
    if isinstance(value, list) and len(value) == math.prod(shape):
        values = value  # already flat (the environments pass lists)
    else:
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ActionError(f"{name} cannot be read as numbers: {exc}") from exc
        if a.shape != shape:
            raise ActionError(f"{name} must have shape {shape}; got {a.shape}")
        values = a.ravel().tolist()
    # One sum on the hot path; only a non-finite sum (NaN, inf or an overflow) gets the full check.
    try:
        total = sum(values)
    except TypeError as exc:
        raise ActionError(f"{name} must hold numbers: {exc}") from exc
    if not math.isfinite(total) and not all(map(math.isfinite, values)):
        raise ActionError(f"{name} must be finite; got {values!r}")
    return values


def _rotate_rows_rp(p: list[float], roll: float, pitch: float) -> list[float]:
    """Rows of ``p`` (12 floats, leg-major x y z) times ``R_y(pitch) @ R_x(roll)``, i.e. each row
    is mapped by ``R^T``: level-frame targets seen from the tilted body."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    spsr, spcr, cpsr, cpcr = sp * sr, sp * cr, cp * sr, cp * cr
    out: list[float] = []
    for i in range(0, 12, 3):
        x, y, z = p[i], p[i + 1], p[i + 2]
        out += (x * cp - z * sp, x * spsr + y * cr + z * cpsr, x * spcr - y * sr + z * cpcr)
    return out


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
        self._side = [1.0 if leg.p_hip_in_body[1] > 0 else -1.0 for leg in robot.legs]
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

    def _residuals(self) -> list[float] | None:
        """(12,) foot residuals to add to the gait's targets [m], or None for none."""
        return None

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
        stride_delta = None
        if body_rpy is not None:
            try:
                values = body_rpy.tolist() if isinstance(body_rpy, np.ndarray) else body_rpy
                roll, pitch, yaw = (float(v) for v in values)
            except (TypeError, ValueError):
                roll = math.nan
            if not (math.isfinite(roll) and math.isfinite(pitch) and math.isfinite(yaw)):
                raise ActionError(f"body_rpy must be 3 finite angles [rad]; got {body_rpy!r}")
            if self._heading is None:
                self._heading = yaw
            yaw_error = (yaw - self._heading + math.pi) % (2 * math.pi) - math.pi
            limit = self.max_stride_delta
            delta = min(max(self.heading_gain * yaw_error, -limit), limit)
            stride_delta = [side * delta for side in self._side]
        params = self.params
        self.gait.advance(dt, params)
        p, swing, leg_phase, _ = self.gait.foot_targets_lists(params, stride_delta)
        residuals = self._residuals()
        if residuals is not None:
            p = [a + b for a, b in zip(p, residuals, strict=True)]
        if body_rpy is not None and self.attitude_gain > 0.0:
            p = _rotate_rows_rp(p, self.attitude_gain * roll, self.attitude_gain * pitch)
        return self._solve(np.array(p).reshape(4, 3), np.array(swing), np.array(leg_phase))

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
        self._residual_list = [0.0] * 12
        self._lo_list, self._hi_list = self.ranges.lows().tolist(), self.ranges.highs().tolist()

    @property
    def residuals(self) -> np.ndarray:
        """(4, 3) the foot residuals in force [m] (a copy)."""
        return np.array(self._residual_list).reshape(4, 3)

    def reset(self, q_measured: np.ndarray | None = None, phase: float = 0.0) -> None:
        super().reset(q_measured, phase)
        self._residual_list = [0.0] * 12

    def apply_action(self, param_deltas: np.ndarray | None, residuals: np.ndarray | None) -> None:
        """Accumulate gait-parameter deltas and set the foot residuals.

        Args:
            param_deltas: (4,) increments in ``PARAM_NAMES`` order (units of each parameter), or
                None; the sums are clamped to the ranges.
            residuals: (4, 3) foot offsets in the body frame [m] (or a flat list of 12, leg-major),
                or None; each component is clamped to ``[-residual_scale, residual_scale]``.
        """
        if param_deltas is not None:
            d = _finite_floats("param_deltas", param_deltas, (4,))
            p = self.params
            current = (p.step_height, p.step_length, p.cycle_time, p.body_height)
            values = [
                lo if v < lo else hi if v > hi else v
                for v, lo, hi in zip(map(add, current, d), self._lo_list, self._hi_list, strict=True)
            ]
            self.params = GaitParams(*values, duty_factor=p.duty_factor)
        if residuals is not None:
            bound = self.residual_scale
            r = _finite_floats("residuals", residuals, (4, 3))
            self._residual_list = [-bound if v < -bound else bound if v > bound else v for v in r]

    def _residuals(self) -> list[float]:
        return self._residual_list
