"""What an environment scales with its robot: :func:`robot_scaling`.

quadctl's numbers (gait ranges, action scales, start offsets, the speed terms of the reward) were
tuned on its own robot. For another one they are scaled by dynamic similarity (equal Froude
numbers, :attr:`quadctl.robot.Robot.scale`): lengths along the body's height with the nominal hip
height, strides with the leg reach, durations and speeds with ``sqrt(hip height)``. For quadctl's
own robot every factor is exactly 1, so nothing changes there, bitwise.

The single environment, the batched one and the deploy runner all take their numbers from here.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from quadctl.envs.config import EnvConfig
from quadctl.envs.rewards import RewardWeights
from quadctl.errors import ConfigError
from quadctl.gait import GaitRanges
from quadctl.robot import Robot, load_robot

#: Per-policy-step scale of the four gait-parameter deltas for quadctl's robot [m, m, s, m].
PARAM_DELTA_SCALES: dict[str, float] = {
    "step_height": 0.005,
    "step_length": 0.005,
    "cycle_time": 0.05,
    "body_height": 0.003,
}

#: Start perturbation for quadctl's robot: +-START_OFFSET m in x and y (and +-0.2 rad of yaw).
START_OFFSET = 0.2


class EnvScaling(NamedTuple):
    """An environment's robot-dependent numbers.

    Attributes:
        ranges: the gait-parameter ranges (:meth:`GaitRanges.for_robot`).
        delta_scales: value of each gait parameter's action entry per unit (:func:`param_action_scales`):
            per-step deltas, height-like ones with the hip height, the step length with the
            reach, the cycle time with ``sqrt(h)``; or offsets, half the robot's range.
        residual_scale: foot residual per unit action [m] (``EnvConfig.residual_scale`` times the
            reach ratio).
        residual_scale_z: the vertical residual's (``EnvConfig.residual_scale_z`` times the
            hip-height ratio; ``residual_scale`` when that is None).
        weights: the reward weights (forward and lateral terms per unit of scaled speed, the
            forward cap in scaled speed).
        kind_weights: the weights of episodes on each terrain kind with its own overrides
            (``EnvConfig.reward_weights_by_kind``), scaled as ``weights``; see :meth:`weights_for`.
        start_offset: the start perturbation in x and y [m] (with the reach).
        hip_height: the robot's nominal hip height [m] (terrain levels are relative to it).
    """

    ranges: GaitRanges
    delta_scales: dict[str, float]
    residual_scale: float
    residual_scale_z: float
    weights: RewardWeights
    start_offset: float
    hip_height: float
    kind_weights: dict[str, RewardWeights]

    def weights_for(self, kind: str | None) -> RewardWeights:
        """The reward weights of an episode on generated terrain of ``kind`` (None on a world file)."""
        return self.kind_weights.get(kind, self.weights)

    @property
    def residual_bounds(self) -> np.ndarray:
        """(12,) foot residual per unit action of each component, leg-major ``(x, y, z)`` [m]."""
        return np.tile([self.residual_scale, self.residual_scale, self.residual_scale_z], 4)


def env_robot(config: EnvConfig, robot: Robot | None, owner: str) -> Robot:
    """The robot of ``config`` (loaded when ``robot`` is None); a given robot must be the one the
    configuration names."""
    if robot is None:
        return load_robot(config.robot)
    if robot.spec.name != config.robot:
        raise ConfigError(owner, "robot", robot.spec.name, f"the configuration's robot, {config.robot!r}")
    return robot


def param_action_scales(config: EnvConfig, ranges: GaitRanges, factors: dict[str, float]) -> dict[str, float]:
    """Each gait parameter's value per unit of its action entry: ``PARAM_DELTA_SCALES`` times the
    robot's factor per step (``param_action="delta"``), or half the parameter's range (``"offset"``:
    an entry of +-1 reaches half the range away from the nominal gait)."""
    if config.param_action == "offset":
        return {name: 0.5 * (getattr(ranges, name).max - getattr(ranges, name).min) for name in PARAM_DELTA_SCALES}
    return {name: PARAM_DELTA_SCALES[name] * factors[name] for name in PARAM_DELTA_SCALES}


def scaled_weights(w: RewardWeights, speed: float) -> RewardWeights:
    """``w`` for a robot whose speeds are ``speed`` times quadctl's: the forward and lateral terms
    per unit of scaled speed, the forward cap in scaled speed."""
    return replace(
        w,
        forward=w.forward / speed,
        lateral=w.lateral / speed,
        forward_cap=None if w.forward_cap is None else w.forward_cap * speed,
    )


def robot_scaling(config: EnvConfig, robot: Robot) -> EnvScaling:
    """The numbers of ``config``'s environment on ``robot`` (see the module docstring)."""
    s = robot.scale
    factors = {"step_height": s.height, "step_length": s.reach, "cycle_time": s.time, "body_height": s.height}
    ranges = GaitRanges.for_robot(robot)
    return EnvScaling(
        ranges=ranges,
        delta_scales=param_action_scales(config, ranges, factors),
        residual_scale=config.residual_scale * s.reach,
        residual_scale_z=config.residual_scale * s.reach
        if config.residual_scale_z is None
        else config.residual_scale_z * s.height,
        weights=scaled_weights(config.weights, s.speed),
        start_offset=START_OFFSET * s.reach,
        hip_height=robot.nominal_hip_height,
        kind_weights={
            kind: scaled_weights(config.weights_for_kind(kind), s.speed) for kind, _ in config.reward_weights_by_kind
        },
    )
