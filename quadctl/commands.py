"""Body-velocity commands: their ranges, the checked command value, and the foot-placement settings
of the gait that follows a command.

A command is a body twist in the body frame (x forward, y left, z up): forward speed ``vx``
[m/s], lateral speed ``vy`` [m/s] and yaw rate ``yaw_rate`` [rad/s] (counter-clockwise seen from
above). The controllers take one through ``set_command`` (:mod:`quadctl.controller`,
:mod:`quadctl.batched.controller`); the gait follows it (:meth:`quadctl.gait.TrotGait.command_targets`):

- stance: a foot at ``p`` moves with ``-(v + w x p)`` in the body frame, the exact solution of that
  linear ODE over each tick (:func:`twist_flow`), so a foot on the ground stays still in the world
  while the body moves with the commanded twist;
- swing: the foot lands at the Raibert point (:class:`CommandConfig`), recomputed every tick from the
  command and, when the controller is given one, the measured body velocity;
- the command the gait follows ramps towards the one set under acceleration limits (:func:`ramp`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from quadctl.errors import ActionError, ConfigError
from quadctl.robot import Robot
from quadctl.validation import is_number

#: The command's components, in order, with their units.
COMMAND_COMPONENTS: tuple[str, ...] = ("vx", "vy", "yaw_rate")
_UNITS = {"vx": "m/s", "vy": "m/s", "yaw_rate": "rad/s"}
#: What a zero command does: ``stand`` (feet stop once down) or ``step`` (step in place).
IDLE_MODES: tuple[str, ...] = ("stand", "step")


class CommandError(ActionError):
    """A command component is not a finite number within its range.

    Attributes:
        component: ``vx``, ``vy`` or ``yaw_rate``.
        value: the value given.
        low, high: the allowed range (units of the component).
    """

    def __init__(self, component: str, value: object, low: float, high: float) -> None:
        self.component = component
        self.value = value
        self.low = low
        self.high = high
        unit = _UNITS[component]
        super().__init__(
            f"command {component} = {value!r} is invalid; allowed: a finite number in [{low:g}, {high:g}] {unit}"
        )


class BodyCommand(NamedTuple):
    """A checked body-velocity command (body frame).

    Attributes:
        vx: forward speed [m/s].
        vy: lateral speed, + left [m/s].
        yaw_rate: yaw rate, + counter-clockwise [rad/s].
    """

    vx: float
    vy: float
    yaw_rate: float

    @property
    def is_zero(self) -> bool:
        """All three components are zero (the robot is asked to stand, or step in place)."""
        return self.vx == 0.0 and self.vy == 0.0 and self.yaw_rate == 0.0


def _check_range(owner: str, name: str, value: Any) -> tuple[float, float]:
    if (
        not isinstance(value, (tuple, list))
        or len(value) != 2
        or not all(is_number(v) and math.isfinite(float(v)) for v in value)
    ):
        raise ConfigError(owner, name, value, f"(low, high): two finite numbers [{_UNITS[name]}]")
    low, high = float(value[0]), float(value[1])
    if not low <= 0.0 <= high:
        raise ConfigError(owner, name, value, f"low <= 0 <= high [{_UNITS[name]}] (a zero command must be valid)")
    return low, high


@dataclass(frozen=True)
class CommandRanges:
    """The commands this robot accepts (closed intervals, body frame).

    Attributes:
        vx: (low, high) forward speed [m/s].
        vy: (low, high) lateral speed, + left [m/s].
        yaw_rate: (low, high) yaw rate, + counter-clockwise [rad/s].

    Each interval must contain 0, so a zero command (stand still) is always valid.
    """

    vx: tuple[float, float] = (-0.5, 1.2)
    vy: tuple[float, float] = (-0.4, 0.4)
    yaw_rate: tuple[float, float] = (-1.5, 1.5)

    def __post_init__(self) -> None:
        for name in COMMAND_COMPONENTS:
            object.__setattr__(self, name, _check_range("CommandRanges", name, getattr(self, name)))

    @classmethod
    def for_robot(cls, robot: Robot) -> CommandRanges:
        """The default ranges (quadctl's own robot's) scaled to ``robot`` at the same Froude
        numbers: speeds by ``sqrt(h / h_quadctl)`` (``robot.scale.speed``), yaw rates by its
        inverse (``1 / robot.scale.time``). Exactly the defaults for quadctl's own robot."""
        s = robot.scale
        d = cls()
        return cls(
            vx=(d.vx[0] * s.speed, d.vx[1] * s.speed),
            vy=(d.vy[0] * s.speed, d.vy[1] * s.speed),
            yaw_rate=(d.yaw_rate[0] / s.time, d.yaw_rate[1] / s.time),
        )

    def check(self, vx: Any, vy: Any, yaw_rate: Any) -> BodyCommand:
        """The command as a :class:`BodyCommand`; :class:`CommandError` (an :class:`ActionError`)
        naming the component and its range for a bool, a string, a non-finite value or a value
        outside the range."""
        values = []
        for name, value in zip(COMMAND_COMPONENTS, (vx, vy, yaw_rate), strict=True):
            low, high = getattr(self, name)
            if not is_number(value):
                raise CommandError(name, value, low, high)
            v = float(value)
            if not (math.isfinite(v) and low <= v <= high):
                raise CommandError(name, value, low, high)
            values.append(v + 0.0)  # -0.0 -> 0.0: a zero command is zero however it was written
        return BodyCommand(*values)


@dataclass(frozen=True)
class CommandConfig:
    """How the gait follows a command: the acceleration limits and where swing feet land.

    The command the gait follows moves towards the one set at most ``max_acceleration * dt`` per
    tick in each of vx and vy, and ``max_yaw_acceleration * dt`` in the yaw rate (:func:`ramp`),
    so a step in the command does not pitch the trunk over.

    Landing point (Raibert-style, in the body frame), per leg::

        offset = (T_st / 2) * v + raibert_gain * (v - v_cmd) + (T_st / 2) * (w_cmd x p_neutral)
        offset = offset * min(1, max_offset / |offset|)          # clipped to the leg's reach
        p_land = p_neutral + offset + (stride_extra / 2, 0)

    with ``T_st = duty_factor * cycle_time`` the stance time [s], ``v`` the measured horizontal
    body velocity (the commanded one when the controller is not given a measurement, so the
    feedback term vanishes), ``v_cmd`` and ``w_cmd`` the followed velocity [m/s] and yaw rate
    [rad/s], ``p_neutral`` the leg's neutral foot position (x, y) [m], and ``stride_extra`` the
    leg's additive stroke (the policy's step-length correction plus the heading hold's differential
    stroke) [m]. With ``v = v_cmd`` the stance then runs symmetrically about the neutral point. The
    first term is Raibert's neutral point (half the stance stroke ahead), the second his velocity
    feedback (land further ahead when the body is faster than asked, which slows it), the third the
    hip's turn during half a stance (MIT Cheetah's convex MPC places its feet the same way).

    Attributes:
        raibert_gain: ``k`` of the feedback term [s] (MIT Cheetah's 0.03 s).
        max_offset: bound of ``|offset|`` [m]; None: half the horizontal reach of the leg at the
            nominal body height, ``0.5 * sqrt(leg_reach^2 - body_height^2)`` (0.085 m for this
            robot at 0.17 m).
        idle: what a zero command does: ``"stand"``: legs finish their swing and lift no more
            (the feet stand still once all four are down; a leg whose lift-off was skipped rejoins
            the gait at its next stance); ``"step"``: the gait goes on, stepping in place.
        max_acceleration: bound of the change of the followed vx and vy [m/s^2]; None: none.
        max_yaw_acceleration: bound of the change of the followed yaw rate [rad/s^2]; None: none.
        hold_params: with ``idle = "stand"``, while the command set is the zero command the gait
            keeps its parameters: an adaptive controller's gait-parameter deltas are checked but
            not accumulated (its foot residuals still act). Off by default.
    """

    raibert_gain: float = 0.03
    max_offset: float | None = None
    idle: str = "stand"
    max_acceleration: float | None = 2.0
    max_yaw_acceleration: float | None = 6.0
    hold_params: bool = False

    def __post_init__(self) -> None:
        owner = "CommandConfig"
        g = self.raibert_gain
        if not (is_number(g) and math.isfinite(float(g)) and 0.0 <= float(g) <= 1.0):
            raise ConfigError(owner, "raibert_gain", g, "a finite number in [0, 1] s")
        for name, unit in (("max_offset", "m"), ("max_acceleration", "m/s^2"), ("max_yaw_acceleration", "rad/s^2")):
            m = getattr(self, name)
            if m is not None and not (is_number(m) and math.isfinite(float(m)) and float(m) > 0.0):
                raise ConfigError(owner, name, m, f"None or a finite number > 0 {unit}")
        if not isinstance(self.idle, str) or self.idle not in IDLE_MODES:
            raise ConfigError(owner, "idle", self.idle, f"one of {list(IDLE_MODES)}")
        if not isinstance(self.hold_params, bool):
            raise ConfigError(owner, "hold_params", self.hold_params, "True or False")

    @property
    def holds_params_standing(self) -> bool:
        """Whether the gait keeps its parameters while the zero command is set (``hold_params``
        with ``idle = "stand"``)."""
        return self.hold_params and self.idle == "stand"

    def reach(self, robot: Robot, body_height: float) -> float:
        """The bound of the landing offset [m] for ``robot`` at ``body_height`` [m]."""
        if self.max_offset is not None:
            return float(self.max_offset)
        reach = robot.leg_reach
        if not 0.0 < body_height < reach:
            raise ConfigError("CommandConfig", "body_height", body_height, f"(0, {reach:g}) m (the leg's reach)")
        return 0.5 * math.sqrt(reach * reach - body_height * body_height)


def ramp_component(value: float, target: float, step: float | None) -> float:
    """``value`` moved towards ``target`` by at most ``step`` (None: all the way); ``target``
    itself once within ``step`` of it."""
    if step is None:
        return target
    d = target - value
    if d < -step:
        return value - step
    if d > step:
        return value + step
    return target


def ramp(followed: BodyCommand, target: BodyCommand, dt: float, config: CommandConfig) -> BodyCommand:
    """The followed command one tick of ``dt`` [s] later, under the limits of ``config``."""
    a, ay = config.max_acceleration, config.max_yaw_acceleration
    step = None if a is None else a * dt
    return BodyCommand(
        ramp_component(followed.vx, target.vx, step),
        ramp_component(followed.vy, target.vy, step),
        ramp_component(followed.yaw_rate, target.yaw_rate, None if ay is None else ay * dt),
    )


class TwistFlow(NamedTuple):
    """The map of one tick of stance under a body twist: ``(x, y) -> (c x + s y + tx, -s x + c y + ty)``.

    Attributes:
        c, s: cosine and sine of ``yaw_rate * dt``.
        tx, ty: the translation [m].
    """

    c: float
    s: float
    tx: float
    ty: float


def twist_flow(dt: float, vx: float, vy: float, yaw_rate: float) -> TwistFlow:
    """The exact flow over ``dt`` [s] of ``dp/dt = -(v + w x p)`` in the plane (a stance foot seen
    from a body moving with velocity ``(vx, vy)`` [m/s] and yaw rate ``w`` [rad/s]).

    With ``a = w dt``: ``p(dt) = R(-a) p(0) - [[S, C], [-C, S]] v`` where ``S = sin(a) / w`` and
    ``C = (1 - cos a) / w = 2 sin^2(a / 2) / w`` (no cancellation), and ``S = dt``, ``C = 0`` at
    ``w = 0``. Plain floats from :mod:`math`: the batched controller calls this very function per
    environment, so both agree bit for bit.
    """
    a = yaw_rate * dt
    c, s = math.cos(a), math.sin(a)
    if yaw_rate == 0.0:
        sw, cw = dt, 0.0
    else:
        sh = math.sin(0.5 * a)
        sw, cw = s / yaw_rate, 2.0 * sh * sh / yaw_rate
    return TwistFlow(c, s, -vx * sw - vy * cw, vx * cw - vy * sw)
