"""The runner: measurements in, joint targets out, one controller tick at a time.

Per tick (``dt_control``, 20 ms by default), as :class:`~quadctl.envs.walk.QuadrupedWalkEnv` does
per policy step and controller tick:

1. on a policy tick (every ``policy_dt / control_dt`` ticks): the state from the measurements
   (:class:`~quadctl.deploy.state.StateEstimate`), the observation of the policy's layout
   (:class:`~quadctl.envs.walk.ObservationLayout`, the environment's own code), the ONNX policy's
   action, clipped to [-1, 1] and scaled as the environment scales it (gait-parameter entries by
   :func:`~quadctl.envs.scaling.param_action_scales`: deltas or offsets as ``env.param_action``
   says, scaled to the robot; residuals by ``residual_scale``), applied to the controller;
2. the controller's tick (gait, residuals, attitude levelling and heading hold from the roll,
   pitch, yaw of the IMU's normalised quaternion, QP IK): 12 joint targets.

It needs NumPy, onnxruntime and quadctl's controller (Pinocchio); neither torch nor
stable-baselines3 is imported.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from quadctl.controller import AdaptiveController
from quadctl.deploy.measurement import RobotMeasurement
from quadctl.deploy.onnx_policy import OnnxPolicy
from quadctl.deploy.state import StateEstimate, unit_quaternion
from quadctl.envs.config import EnvConfig
from quadctl.envs.scaling import env_robot, robot_scaling
from quadctl.envs.walk import ObservationLayout
from quadctl.errors import ActionError, ConfigError
from quadctl.policy_format.directory import ENV_FILE, NETWORK_FILE, ONNX_FILE, REQUIRED_FILES, env_from_json
from quadctl.policy_format.errors import PolicyFormatError
from quadctl.policy_format.manifest import read_manifest, read_verified
from quadctl.policy_format.network import NetworkLayout
from quadctl.robot import Robot
from quadctl.sim import rpy_from_quat

Policy = Callable[[np.ndarray], np.ndarray]


class RunnerStep(NamedTuple):
    """One tick of the runner.

    Attributes:
        q_target: (12,) joint position targets [rad], :data:`quadctl.robot.JOINT_NAMES` order.
        action: (action_dim,) the policy's action in [-1, 1] on a policy tick, else None.
        observation: (observation_dim,) the observation the policy saw on a policy tick, else None.
        ik_failed: the IK found no solution this tick, so ``q_target`` holds the last good one.
    """

    q_target: np.ndarray
    action: np.ndarray | None
    observation: np.ndarray | None
    ik_failed: bool


class DeployRunner:
    """A trained policy and the controller it was trained with, driven by a robot's measurements.

    Args:
        policy: observation (observation_dim,) -> action (action_dim,); usually the ONNX policy
            (:meth:`from_directory`).
        env: the policy's environment configuration (its layout, action mode, gait, rates).
        robot: the robot (loaded when None).
        dt_control: controller period [s]; ``env.control_dt`` when None. It must divide
            ``env.policy_dt``, so that the policy acts at its training rate (every
            ``env.policy_dt / dt_control`` ticks, :attr:`control_ticks`).

    Raises:
        ConfigError: ``env`` is not an :class:`EnvConfig`, or reads a terrain map (height scan,
            footholds); ``dt_control`` is not > 0 or does not divide ``env.policy_dt``.

    Call :meth:`reset` before walking (it returns the standing targets to hold while the robot
    settles), then :meth:`step` once per controller tick.
    """

    def __init__(
        self, policy: Policy, env: EnvConfig, robot: Robot | None = None, dt_control: float | None = None
    ) -> None:
        if not isinstance(env, EnvConfig):
            raise ConfigError("DeployRunner", "env", env, "an EnvConfig")
        for name, what in (("height_scan", "scan"), ("footholds", "place the feet on")):
            value = getattr(env, name)
            if value is not None:  # both read a terrain map, which a robot's runner does not have here
                raise ConfigError(
                    "DeployRunner",
                    f"env.{name}",
                    value.to_dict(),
                    f"None: the runner has no elevation map to {what} (it runs in the environments only)",
                )
        self.env = env
        self.policy = policy
        self.robot = env_robot(env, robot, "DeployRunner")
        #: The robot-dependent numbers of the policy's environment (quadctl.envs.scaling).
        self.scaling = robot_scaling(env, self.robot)
        self.dt_control = float(env.control_dt if dt_control is None else dt_control)
        if not (math.isfinite(self.dt_control) and self.dt_control > 0):
            raise ConfigError("DeployRunner", "dt_control", dt_control, "> 0 s")
        ticks = env.policy_dt / self.dt_control
        if not (abs(ticks - round(ticks)) < 1e-9 and round(ticks) >= 1):
            raise ConfigError(
                "DeployRunner",
                "dt_control",
                dt_control,
                f"a divisor of the policy period env.policy_dt = {env.policy_dt} s (policy_dt / n, n an integer >= 1)",
            )
        #: Controller ticks per policy tick: ``env.policy_dt / dt_control``.
        self.control_ticks = round(ticks)
        ranges = self.scaling.ranges
        self.controller = AdaptiveController(
            self.robot,
            params=env.gait,
            ranges=ranges,
            residual_scale=self.scaling.residual_scale,
            residual_scale_z=self.scaling.residual_scale_z,
            command_config=None if env.commands is None else env.commands.command_config(),
            param_action=env.param_action,
        )
        self.observation_layout = ObservationLayout(env, ranges)
        self.state = StateEstimate(self.robot, env.observation)
        self._n_deltas = len(env.adapted_params)
        self._delta_scales = [self.scaling.delta_scales[n] for n in env.adapted_params]
        self._residual_bounds = self.scaling.residual_bounds.tolist()
        self._tick = 0
        #: The velocity command in force (policies trained with commands; zero until set).
        self.command: tuple[float, float, float] | None = (0.0, 0.0, 0.0) if env.commands is not None else None
        if self.command is not None:
            self.controller.set_command(*self.command)

    def set_command(self, vx: float, vy: float, yaw_rate: float) -> None:
        """The body-velocity command (vx, vy [m/s], yaw rate [rad/s]) of a command policy, from
        the next tick on (it enters the policy's observation and the gait).

        Raises:
            ConfigError: the policy was trained without commands.
            quadctl.commands.CommandError: a component outside the policy's command ranges.
        """
        if self.env.commands is None:
            raise ConfigError("DeployRunner", "commands", None, "a policy trained with commands to take them")
        self.command = tuple(self.env.commands.ranges.check(vx, vy, yaw_rate))
        self.controller.set_command(*self.command)

    @classmethod
    def from_directory(
        cls, directory: Path, robot: Robot | None = None, threads: int = 1, dt_control: float | None = None
    ) -> DeployRunner:
        """The runner of a policy directory's ``policy.onnx`` and ``env.json`` (every file of the
        directory verified against its manifest first; ``training/export.py`` writes the ONNX file).

        Raises:
            ManifestError, PolicyFormatError: naming the file at fault.
            ConfigError: ``dt_control`` does not divide the policy period (see :class:`DeployRunner`).
        """
        directory = Path(directory)
        if ONNX_FILE not in read_manifest(directory):
            raise PolicyFormatError(
                directory / ONNX_FILE, f"not in the policy directory; write it with: training/export.py {directory}"
            )
        files = read_verified(directory, (*REQUIRED_FILES, ONNX_FILE))
        env = env_from_json(files[ENV_FILE], directory / ENV_FILE)
        layout = NetworkLayout.from_json(files[NETWORK_FILE], directory / NETWORK_FILE)
        policy = OnnxPolicy(files[ONNX_FILE], directory / ONNX_FILE, threads=threads)
        sizes = {(env.observation_dim, env.action_dim), (layout.observation_dim, layout.action_dim)}
        if sizes != {(policy.observation_dim, policy.action_dim)}:
            raise PolicyFormatError(
                directory / ONNX_FILE,
                f"maps {policy.observation_dim} -> {policy.action_dim}; env.json and network.json say {sorted(sizes)}",
            )
        return cls(policy, env, robot, dt_control)

    def reset(self) -> np.ndarray:
        """Restart the gait; returns the (12,) standing joint targets [rad] to hold while the robot
        settles (the environment holds them for ``settle_steps`` physics steps)."""
        c = self.controller
        c.reset()
        stand = c.standing_targets().q_target
        c.reset(stand)
        self._tick = 0
        return stand.copy()

    def scale_action(self, action: np.ndarray) -> tuple[list[float] | None, list[float]]:
        """(gait-parameter deltas or None, 12 foot residuals [m]) of an action, as the environment
        scales it: clipped to [-1, 1], deltas times :data:`PARAM_DELTA_SCALES`, residuals times
        ``residual_scale``. :class:`ActionError` for a wrong shape or a non-finite value."""
        a = np.asarray(action, dtype=float)
        if a.shape != (self.env.action_dim,):
            raise ActionError(f"policy action has shape {a.shape}; expected ({self.env.action_dim},)")
        values = a.tolist()
        if not all(map(math.isfinite, values)):
            raise ActionError(f"policy action holds NaN or infinite values: {values!r}")
        clipped = [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values]
        n = self._n_deltas
        deltas = [v * s for v, s in zip(clipped[:n], self._delta_scales, strict=True)] if n else None
        return deltas, [v * s for v, s in zip(clipped[n:], self._residual_bounds, strict=True)]

    def observation(self, m: RobotMeasurement) -> np.ndarray:
        """The (observation_dim,) observation of a measurement, as the environment builds it."""
        reading, rot = self.state.reading(m)
        layout = self.observation_layout
        if layout.layout == "proprio":
            return layout.build(reading, self.controller.params, rot, command=self.command)
        if layout.needs_body_frame:
            return layout.build(reading, self.controller.params, rot, 0.0)
        return layout.build(reading, self.controller.params)

    def step(self, m: RobotMeasurement) -> RunnerStep:
        """One controller tick: on a policy tick the policy's action is applied first; returns the
        joint targets. Raises :class:`~quadctl.deploy.measurement.MeasurementError` for a missing
        or non-finite measurement and :class:`ActionError` for a bad policy output."""
        action = obs = None
        if self._tick % self.control_ticks == 0:
            obs = self.observation(m)
            action = np.asarray(self.policy(obs))
            self.controller.apply_action(*self.scale_action(action))
        out = self.controller.step(self.dt_control, rpy_from_quat(*unit_quaternion(m)))
        self._tick += 1
        return RunnerStep(out.q_target, action, obs, bool(out.ik_failed))
