"""The controllers users import: gait -> foot targets -> residuals -> QP IK -> joint targets.

:class:`BaselineController` runs the hand-designed trot with fixed gait parameters.
:class:`AdaptiveController` adds what a policy controls: the gait parameters, clamped to the
robot's :class:`GaitRanges` (by default as per-step deltas that accumulate, the reference design;
with ``param_action="offset"`` as offsets from the nominal parameters that replace the last ones,
so nothing accumulates: :data:`PARAM_ACTIONS`), and per-leg foot residuals clamped to
``residual_scale``. Neither knows anything about the simulator: they take time steps and,
optionally, the measured body roll and pitch, and return joint targets.

Heading hold (``heading_gain``): with the measured yaw, the legs of one side lengthen their stroke
and the other side's shorten by ``heading_gain * yaw_error`` [m] (at most ``max_stride_delta``), a
differential-drive turn back to the heading held at the first tick after :meth:`reset`.

Attitude levelling (``attitude_gain``): the foot targets of a level body are rotated into the
measured body frame by ``gain * (roll, pitch)``, so on a slope the legs keep the trunk level
instead of following the ground. ``attitude_gain = 0`` turns it off.

Gait pattern: the nominal parameters' ``pattern`` (:data:`quadctl.gait.GAIT_PATTERNS`: trot,
walk, pace, bound) gives the leg phase offsets; :meth:`BaselineController.set_pattern` changes it.

Commands: until :meth:`BaselineController.set_command` is called the controller runs the open-loop
gait above, exactly as it always has. Under a command ``(vx, vy, yaw_rate)`` (body frame [m/s,
m/s, rad/s], checked against ``command_ranges``, :class:`quadctl.commands.CommandRanges`):

- the command the gait follows ramps towards the one set under the acceleration limits of
  :class:`quadctl.commands.CommandConfig` (:attr:`BaselineController.followed_command`);
- the stance feet move with the followed twist and the swing feet land at the Raibert point of
  :class:`quadctl.commands.CommandConfig` (:meth:`quadctl.gait.TrotGait.command_targets_lists`),
  which uses the measured body velocity when ``step`` is given one (``body_velocity``);
- the held heading advances by ``yaw_rate * dt`` every tick, so the heading hold corrects the
  drift from the commanded turn instead of turning back to the start heading;
- ``step_length`` minus its nominal value is an additive stroke correction on top of the stroke
  the command asks for (``v * T_stance``): zero for the baseline and for a zero action, and the
  adaptive action keeps its 16-D layout (step height, cycle time and body height act as in open
  loop). The heading hold's differential stroke adds to it, per side;
- a zero command stands (``CommandConfig.idle = "stand"``: legs finish their swing and lift no
  more) or steps in place (``"step"``).

A command persists across :meth:`~BaselineController.reset` (which restarts the gait from the
neutral stance) until :meth:`~BaselineController.clear_command` returns to the open-loop gait.
"""

from __future__ import annotations

import math
from dataclasses import replace
from operator import add
from typing import NamedTuple

import numpy as np

from quadctl.commands import BodyCommand, CommandConfig, CommandRanges, ramp
from quadctl.errors import ActionError, ConfigError
from quadctl.gait import GAIT_PATTERNS, PARAM_NAMES, GaitParams, GaitRanges, TrotGait
from quadctl.ik import IKConfig, IKResult, WholeLegIK
from quadctl.robot import JOINT_NAMES, Robot
from quadctl.validation import is_number, require_float

#: Default bound of each foot-residual component [m].
DEFAULT_RESIDUAL_SCALE = 0.01
#: How an adaptive action's gait-parameter entries act. ``"delta"`` (the reference design): an
#: increment added to the parameters in force, accumulated step after step (a constant bias in the
#: action walks the parameter to a range limit). ``"offset"``: the parameters are the nominal ones
#: plus the entry, every step (the action is the parameters' offset, as a trajectory-generator
#: modulating policy outputs them; a zero action is the nominal gait).
PARAM_ACTIONS: tuple[str, ...] = ("delta", "offset")
_TWO_PI = 2 * math.pi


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


def _numbers(name: str, value: object, shape: tuple[int, ...], what: str = "") -> list[float]:
    """``value`` as a flat list of floats; :class:`ActionError` (``name`` must be ``what``) unless
    it is an array or a (nested) list of ``shape`` (or a flat list of as many items) whose items are
    all numbers. A string is not a list of numbers, a bool is not a number, nor is ``"0.1"``."""
    what = what or f"numbers of shape {shape}"
    if isinstance(value, (str, bytes)):
        raise ActionError(f"{name} must be {what}; got the string {value!r} (a string is not a list of numbers)")
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
        a = value
    else:
        try:
            a = np.asarray(value, dtype=object)
        except ValueError as exc:  # ragged nesting
            raise ActionError(f"{name} must be {what}; got {value!r} ({exc})") from exc
        bad = [v for v in a.ravel().tolist() if not is_number(v)]
        if bad:
            raise ActionError(
                f"{name} must be {what}; got {bad[0]!r} ({type(bad[0]).__name__}) in {value!r} "
                "(bools and strings are not numbers)"
            )
    if a.shape != shape and not (isinstance(value, list) and a.ndim == 1 and a.size == math.prod(shape)):
        raise ActionError(f"{name} must be {what}; got shape {a.shape}")
    return [float(v) for v in a.ravel().tolist()]


def _finite_floats(name: str, value: np.ndarray | list[float], shape: tuple[int, ...]) -> list[float]:
    """``value`` as a flat list of floats; :class:`ActionError` unless it has ``shape`` (or, as a
    flat list, as many elements), holds numbers only (see :func:`_numbers`) and is finite."""
    if isinstance(value, list) and len(value) == math.prod(shape) and all(type(v) is float for v in value):
        values = value  # already flat floats (the environments pass lists): no conversion
    else:
        values = _numbers(name, value, shape)
    # One sum on the hot path; only a non-finite sum (NaN, inf or an overflow) gets the full check.
    if not math.isfinite(sum(values)) and not all(map(math.isfinite, values)):
        raise ActionError(f"{name} must be finite; got {values!r}")
    return values


def _read_rpy(body_rpy: np.ndarray | list[float]) -> tuple[float, float, float]:
    """(roll, pitch, yaw) [rad] as floats; :class:`ActionError` unless three finite numbers."""
    if type(body_rpy) is np.ndarray and body_rpy.dtype.kind == "f" and body_rpy.shape == (3,):
        roll, pitch, yaw = body_rpy.tolist()  # the environments' reading: no conversion
    else:
        roll, pitch, yaw = _numbers("body_rpy", body_rpy, (3,), "3 finite angles [rad]")
    if not (math.isfinite(roll) and math.isfinite(pitch) and math.isfinite(yaw)):
        raise ActionError(f"body_rpy must be 3 finite angles [rad]; got {body_rpy!r}")
    return roll, pitch, yaw


def _read_velocity_xy(body_velocity: np.ndarray | list[float]) -> tuple[float, float]:
    """(vx, vy) [m/s] of a (3,) body velocity; :class:`ActionError` unless three finite numbers."""
    what = "3 finite speeds [m/s] in the body frame"
    vx, vy, vz = _numbers("body_velocity", body_velocity, (3,), what)
    if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(vz)):
        raise ActionError(f"body_velocity must be {what}; got {body_velocity!r}")
    return vx, vy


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
    """Hand-designed gait (the diagonal trot by default) with fixed gait parameters, open loop or
    following a body-velocity command.

    Args:
        robot: the robot.
        params: gait parameters (their ``pattern`` included); ``ranges.defaults()`` when None.
        ranges: parameter ranges; ``GaitRanges()`` when None. ``params`` must lie within them.
        ik_config: IK settings; ``IKConfig()`` when None.
        attitude_gain: fraction of the measured roll and pitch that the foot targets cancel.
        heading_gain: stroke-length difference per radian of heading error [m/rad].
        max_stride_delta: bound of that difference [m].
        command_ranges: the commands :meth:`set_command` accepts; ``CommandRanges()`` when None.
        command_config: how the gait follows a command (acceleration limits, foot placement);
            ``CommandConfig()`` when None. Its reach is taken at the nominal body height.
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
        *,
        command_ranges: CommandRanges | None = None,
        command_config: CommandConfig | None = None,
    ) -> None:
        owner = "BaselineController"
        for name, value, kind in (("params", params, GaitParams), ("ranges", ranges, GaitRanges)):
            if value is not None and not isinstance(value, kind):
                raise ConfigError(owner, name, value, f"None or a {kind.__name__}")
        if ik_config is not None and not isinstance(ik_config, IKConfig):
            raise ConfigError(owner, "ik_config", ik_config, "None or an IKConfig")
        self.robot = robot
        self.ranges = ranges if ranges is not None else GaitRanges()
        self.nominal_params = params if params is not None else self.ranges.defaults()
        values = self.nominal_params.as_array()
        lo, hi = self.ranges.lows(), self.ranges.highs()
        for name, v, a, b in zip(PARAM_NAMES, values, lo, hi, strict=True):
            if not a <= v <= b:
                raise ConfigError("GaitParams", name, float(v), f"[{a}, {b}] (the robot's GaitRanges)")
        self.attitude_gain = require_float(owner, "attitude_gain", attitude_gain, 0.0, 1.0)
        self.heading_gain = require_float(owner, "heading_gain", heading_gain, 0.0, unit="m/rad")
        self.max_stride_delta = require_float(owner, "max_stride_delta", max_stride_delta, 0.0, unit="m")
        # +1 for left legs (y > 0): they lengthen their stroke to turn right.
        self._side = [1.0 if leg.p_hip_in_body[1] > 0 else -1.0 for leg in robot.legs]
        self._heading: float | None = None
        self.command_ranges = command_ranges if command_ranges is not None else CommandRanges()
        self.command_config = command_config if command_config is not None else CommandConfig()
        for name, value, kind in (
            ("command_ranges", self.command_ranges, CommandRanges),
            ("command_config", self.command_config, CommandConfig),
        ):
            if not isinstance(value, kind):
                raise ConfigError("BaselineController", name, value, f"None or a {kind.__name__}")
        #: Bound of the landing offsets under a command [m] (:meth:`CommandConfig.reach`).
        self.placement_reach = self.command_config.reach(robot, self.nominal_params.body_height)
        self._command: BodyCommand | None = None  # the command set
        self._followed: BodyCommand | None = None  # the command the gait follows (ramped towards it)
        self._ticked = False  # a tick since the last reset (else the robot stands in the neutral stance)
        self._foot_lift: list[float] | None = None  # (12,) foothold offsets, x y z per leg (set_foot_lift)
        self.gait = TrotGait(robot, GAIT_PATTERNS[self.nominal_params.pattern].offsets)
        self.ik = WholeLegIK(robot, ik_config)
        self.params = self.nominal_params
        self._q_good = robot.q_nominal()
        self.ik_failures = 0

    def reset(self, q_measured: np.ndarray | None = None, phase: float = 0.0) -> None:
        """Restart the gait and the IK warm start (from ``q_measured`` (12,) [rad] if given).

        A command in force stays in force; the gait restarts it from the neutral stance.
        """
        phase = require_float(f"{type(self).__name__}.reset", "phase", phase)  # any finite number, taken mod 1
        if q_measured is not None:
            q_measured = np.array(_finite_floats("q_measured", q_measured, (len(JOINT_NAMES),)))
        self.gait.reset(phase)
        self.params = self.nominal_params
        self.ik.reset(q_measured)
        self._q_good = self.robot.q_nominal() if q_measured is None else q_measured.copy()
        self.ik_failures = 0
        self._heading = None
        self._ticked = False
        self._followed = None
        self._foot_lift = None

    def set_foot_lift(self, z: np.ndarray | None) -> None:
        """Vertical offsets (4,) [m] of the foot targets from the next tick on (body frame, added
        after the residuals and before attitude levelling; :mod:`quadctl.footholds` computes them
        from a terrain map), or None for none. :meth:`reset` clears them."""
        if z is None:
            self._foot_lift = None
            return
        z0, z1, z2, z3 = _finite_floats("foot lift", z, (4,))
        self._foot_lift = [0.0, 0.0, z0, 0.0, 0.0, z1, 0.0, 0.0, z2, 0.0, 0.0, z3]

    @property
    def command(self) -> BodyCommand | None:
        """The command in force, or None (the open-loop gait)."""
        return self._command

    @property
    def followed_command(self) -> BodyCommand | None:
        """The command the gait followed at the last tick (the set one, reached under the
        acceleration limits of ``command_config``), or None before the first tick under a command."""
        return self._followed

    def set_command(self, vx: float, vy: float, yaw_rate: float) -> None:
        """Follow the body-velocity command ``(vx, vy, yaw_rate)`` [m/s, m/s, rad/s] (body frame)
        from the next tick on.

        Raises:
            quadctl.commands.CommandError: (an :class:`ActionError`) a component is a bool, a string,
                not finite or outside ``command_ranges``; the command in force is unchanged.
        """
        self._command = self.command_ranges.check(vx, vy, yaw_rate)

    def clear_command(self) -> None:
        """Return to the open-loop gait (it continues at the current phase)."""
        self._command = None
        self._followed = None
        self.gait.stop_command()

    def set_pattern(self, pattern: str, duty_factor: float | None = None) -> None:
        """Walk with gait pattern ``pattern`` (a name of :data:`GAIT_PATTERNS`) at ``duty_factor``
        (None: the pattern's) from the next tick on; it also becomes the nominal pattern, which
        :meth:`reset` keeps. The leg phases jump to the new offsets at once, so switch while
        standing or accept one uneven step.
        """
        nominal = replace(self.nominal_params, pattern=pattern, duty_factor=duty_factor)
        self.nominal_params = nominal
        self.params = replace(self.params, pattern=pattern, duty_factor=nominal.duty_factor)
        self.gait.set_offsets(GAIT_PATTERNS[pattern].offsets)

    def _residuals(self) -> list[float] | None:
        """(12,) foot residuals to add to the gait's targets [m], or None for none."""
        return None

    def standing_targets(self) -> ControlOutput:
        """Joint targets of the neutral stance at the current body height (no stepping)."""
        p = self.gait.p_neutral.copy()
        p[:, 2] = -self.params.body_height
        return self._solve(p, np.zeros(4, dtype=bool), np.zeros(4))

    def step(
        self, dt: float, body_rpy: np.ndarray | None = None, body_velocity: np.ndarray | None = None
    ) -> ControlOutput:
        """Advance the gait by ``dt`` [s] and return the joint targets.

        Args:
            dt: controller period [s], > 0.
            body_rpy: optional (3,) measured body roll, pitch and yaw [rad], for attitude
                levelling and heading hold; without it the gait runs open loop.
            body_velocity: optional (3,) measured linear velocity of the body in the body frame
                [m/s], for the Raibert feedback of the foot placement under a command (used, and
                checked, only then); without it the placement assumes the commanded velocity.
        """
        if not (type(dt) is float and dt > 0.0 and dt != math.inf):
            dt = require_float("BaselineController.step", "dt", dt, 0.0, low_open=True, unit="s")
        if self._command is not None:
            return self._step_command(dt, body_rpy, body_velocity)
        self._ticked = True
        stride_delta = None
        if body_rpy is not None:
            roll, pitch, yaw = _read_rpy(body_rpy)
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
        if self._foot_lift is not None:
            p = [a + b for a, b in zip(p, self._foot_lift, strict=True)]
        if body_rpy is not None and self.attitude_gain > 0.0:
            p = _rotate_rows_rp(p, self.attitude_gain * roll, self.attitude_gain * pitch)
        return self._solve(np.array(p).reshape(4, 3), np.array(swing), np.array(leg_phase))

    def _step_command(self, dt: float, body_rpy: np.ndarray | None, body_velocity: np.ndarray | None) -> ControlOutput:
        """:meth:`step` under the command in force (see the module docstring)."""
        velocity = None if body_velocity is None else _read_velocity_xy(body_velocity)
        params = self.params
        config = self.command_config
        followed = self._followed
        if followed is None:
            # From rest after a reset, else from the open-loop gait's forward speed.
            followed = BodyCommand(params.nominal_speed() if self._ticked else 0.0, 0.0, 0.0)
        command = self._followed = ramp(followed, self._command, dt, config)
        correction = params.step_length - self.nominal_params.step_length
        if self._heading is not None:
            self._heading = (self._heading + command.yaw_rate * dt + math.pi) % _TWO_PI - math.pi
        if body_rpy is not None:
            roll, pitch, yaw = _read_rpy(body_rpy)
            if self._heading is None:
                self._heading = yaw
            yaw_error = (yaw - self._heading + math.pi) % _TWO_PI - math.pi
            limit = self.max_stride_delta
            delta = min(max(self.heading_gain * yaw_error, -limit), limit)
            extra = [correction + side * delta for side in self._side]
        else:
            extra = [correction] * 4
        hold = config.idle == "stand" and command.is_zero
        gait = self.gait
        gait.advance(dt, params)
        if not gait.command_active:
            gait.start_command(params, from_neutral=not self._ticked, hold=hold)
        self._ticked = True
        p, swing, leg_phase, _ = gait.command_targets_lists(
            dt,
            params,
            command,
            velocity,
            extra,
            raibert_gain=config.raibert_gain,
            reach=self.placement_reach,
            hold=hold,
        )
        residuals = self._residuals()
        if residuals is not None:
            p = [a + b for a, b in zip(p, residuals, strict=True)]
        if self._foot_lift is not None:
            p = [a + b for a, b in zip(p, self._foot_lift, strict=True)]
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

    Under a command, the step-length delta accumulates into a stroke correction (see the module
    docstring); the other deltas and the residuals act as in open loop.

    Args:
        residual_scale: bound of each residual component [m] (default 0.01).
        residual_scale_z: bound of the vertical components [m]; ``residual_scale`` when None.
        param_action: how :meth:`apply_action`'s parameter entries act, ``"delta"`` or
            ``"offset"`` (:data:`PARAM_ACTIONS`).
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
        *,
        command_ranges: CommandRanges | None = None,
        command_config: CommandConfig | None = None,
        param_action: str = "delta",
        residual_scale_z: float | None = None,
    ) -> None:
        super().__init__(
            robot,
            params,
            ranges,
            ik_config,
            attitude_gain,
            heading_gain,
            max_stride_delta,
            command_ranges=command_ranges,
            command_config=command_config,
        )
        self.residual_scale = require_float("AdaptiveController", "residual_scale", residual_scale, 0.0, unit="m")
        z = self.residual_scale
        if residual_scale_z is not None:
            z = require_float("AdaptiveController", "residual_scale_z", residual_scale_z, 0.0, unit="m")
        self.residual_scale_z = z
        self._bound_list = [self.residual_scale, self.residual_scale, z] * 4
        if param_action not in PARAM_ACTIONS:
            raise ConfigError("AdaptiveController", "param_action", param_action, f"one of {list(PARAM_ACTIONS)}")
        self.param_action = param_action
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
        """Accumulate gait-parameter deltas (or set the offsets) and set the foot residuals.

        Args:
            param_deltas: (4,) values in ``PARAM_NAMES`` order (units of each parameter), or None:
                increments of the parameters in force (``param_action="delta"``) or offsets from
                the nominal parameters (``"offset"``); the sums are clamped to the ranges. Not
                applied while the zero command is set, with ``CommandConfig.hold_params``.
            residuals: (4, 3) foot offsets in the body frame [m] (or a flat list of 12, leg-major),
                or None; each component is clamped to ``[-residual_scale, residual_scale]`` (the
                vertical ones to ``residual_scale_z``).
        """
        if param_deltas is not None:
            d = _finite_floats("param_deltas", param_deltas, (4,))
        standing = self.command_config.holds_params_standing and self._command is not None and self._command.is_zero
        if param_deltas is not None and not standing:
            p = self.params
            base = self.nominal_params if self.param_action == "offset" else p
            current = (base.step_height, base.step_length, base.cycle_time, base.body_height)
            values = [
                lo if v < lo else hi if v > hi else v
                for v, lo, hi in zip(map(add, current, d), self._lo_list, self._hi_list, strict=True)
            ]
            self.params = GaitParams(*values, p.duty_factor, p.pattern)
        if residuals is not None:
            r = _finite_floats("residuals", residuals, (4, 3))
            self._residual_list = [
                -b if v < -b else b if v > b else v for v, b in zip(r, self._bound_list, strict=True)
            ]

    def _residuals(self) -> list[float]:
        return self._residual_list
