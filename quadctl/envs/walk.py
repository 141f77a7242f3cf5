"""QuadrupedWalkEnv: the one implementation of quadctl's walking environments.

An environment is defined by one :class:`~quadctl.envs.config.EnvConfig`. It owns a
:class:`~quadctl.sim.Simulation` and an :class:`~quadctl.controller.AdaptiveController`; it
knows nothing of how the IK works. One policy step applies the action, then runs
``policy_dt / control_dt`` controller ticks, each of ``control_dt / physics_dt`` physics steps.

Rates (defaults chosen by measurement, see ``benchmarks/bench.py``): physics 2 ms (500 Hz),
controller and policy 20 ms (50 Hz). The controller at 50 Hz walks as well as at 100 Hz (same
speed and tilt over 17 s trials) at half the IK cost. ``policy_dt = control_dt = physics_dt``
gives the reference's mode of one action per physics step.

Action (``action_dim``), in [-1, 1], clipped: the entries of the adapted gait parameters
(``EnvConfig.adapted_params``: all four for ``action="adaptive"``, none for ``"residual"``):
with ``param_action="delta"`` (the reference design) deltas scaled per policy step by
:data:`PARAM_DELTA_SCALES`, accumulated and clamped to the robot's ranges; with ``"offset"`` the
parameters' offsets from the nominal gait, +-1 being half of each range, clamped to it (nothing
accumulates); then 12 foot offsets (legs FL, FR, RL, RR; x, y, z in the body frame) scaled by
``residual_scale``.

Observation layouts (``observation``):

``"reference"`` (the reference specification; 65-D, + the adapted parameters):
    ====== ==== ===================================================
    slice  size content
    ====== ==== ===================================================
    0:3    3    body position, world [m]
    3:7    4    body orientation quaternion [w, x, y, z], normalised
    7:10   3    body linear velocity, world [m/s]
    10:13  3    body angular velocity, body frame [rad/s]
    13:25  12   joint positions [rad]
    25:37  12   joint velocities [rad/s]
    37:49  12   foot positions, world [m] (legs FL, FR, RL, RR)
    49:61  12   foot velocities, world [m/s]
    61:65  4    foot contacts, 0.0 or 1.0
    65:69  4    gait parameters normalised to [-1, 1] (adaptive action only)
    ====== ==== ===================================================

``"local"`` (no world x, y, so a policy cannot memorise one terrain; 63-D, + the adapted parameters):
    body height above the terrain under it (1); quaternion (4); linear velocity in the body
    frame (3); angular velocity (3); joint positions (12) and velocities (12); foot positions
    relative to the body, body frame (12); foot velocities, body frame (12); contacts (4);
    gait parameters (adaptive action only).

Height scan (``EnvConfig.height_scan``, any layout): terrain heights on a grid around the trunk in
its heading frame, relative to the ground under a trunk standing at the nominal height, end the
observation (:mod:`quadctl.envs.height_scan`; generated terrain or the flat world).

Episodes end ``terminated`` when |roll| or |pitch| exceeds 60 deg or the physics diverges
(``info["diverged"]``), and ``truncated`` at the time limit.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np

from quadctl.controller import AdaptiveController
from quadctl.envs.command_sampling import CommandSchedule
from quadctl.envs.config import EnvConfig
from quadctl.envs.height_scan import scan_geometry, scan_heights
from quadctl.envs.randomization import NOISE_SCALES, Perturbed
from quadctl.envs.rewards import tracking_terms
from quadctl.envs.scaling import START_OFFSET, env_robot, robot_scaling
from quadctl.envs.terrain_schedule import TerrainSchedule
from quadctl.errors import ActionError, ConfigError, SimulationDivergedError, UnknownNameError
from quadctl.footholds import FootholdPlanner, lookup
from quadctl.gait import GaitParams, GaitRanges
from quadctl.robot import Robot
from quadctl.sim import SensorReading, Simulation, rpy_from_quat
from quadctl.worlds import World, build_world, world_for_robot

#: Episodes terminate when |roll| or |pitch| exceeds this [rad].
TILT_LIMIT = float(np.radians(60.0))


def draw_start(
    np_random: np.random.Generator, randomize: bool, offset: float = START_OFFSET
) -> tuple[float, float, float]:
    """Start x, y [m] and yaw [rad]: perturbed by +-``offset`` m and +-0.2 rad when ``randomize``."""
    if not randomize:
        return 0.0, 0.0, 0.0
    x, y = np_random.uniform(-offset, offset, size=2)
    return float(x), float(y), float(np_random.uniform(-0.2, 0.2))


def build_env_world(config: EnvConfig, robot: Robot | None = None) -> World:
    """The compiled world of a configuration for ``robot`` (None: quadctl's): its world file, or
    its first generated terrain (in a heightfield tall enough for every terrain the
    configuration's episodes can get), levels relative to the robot's hip height."""
    terrain = config.terrain
    h = GaitParams.body_height if robot is None else robot.nominal_hip_height
    if terrain.generated:
        return build_world(
            spec=terrain.spec(terrain.seeds[0], hip_height=h), elevation=terrain.elevation_for(h), robot=robot
        )
    return world_for_robot(terrain.world, robot)


#: Noise scales of the "proprio" layout's 37 entries (gravity, gyro, body velocity, q, dq, contacts).
PROPRIO_NOISE = np.array(
    [NOISE_SCALES["gravity"]] * 3
    + [NOISE_SCALES["gyro"]] * 3
    + [NOISE_SCALES["velocity"]] * 3
    + [NOISE_SCALES["q"]] * 12
    + [NOISE_SCALES["dq"]] * 12
    + [0.0] * 4
)


def proprio_rows(packed: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The "proprio" layout's first 37 entries for n readings: (n, 37) from (n, 65) packed readings
    and (n, 3, 3) body-to-world rotations: gravity direction in the body frame (3), gyro (3), the
    trunk's linear velocity in the body frame (3, a robot's estimate), joint positions (12) and
    velocities (12), foot contacts (4). Elementwise, so n = 1 and n = N give the same rows."""
    n = packed.shape[0]
    out = np.empty((n, 37))
    out[:, 0:3] = -rotation[:, 2, :]
    out[:, 3:6] = packed[:, 10:13]
    v = packed[:, 7:10]
    for i in range(3):
        out[:, 6 + i] = rotation[:, 0, i] * v[:, 0] + rotation[:, 1, i] * v[:, 1] + rotation[:, 2, i] * v[:, 2]
    out[:, 9:21] = packed[:, 13:25]
    out[:, 21:33] = packed[:, 25:37]
    out[:, 33:37] = packed[:, 61:65]
    return out


def proprio_row(packed: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """One reading's row of :func:`proprio_rows`: (37,) from its (65,) packed values and (3, 3)
    body-to-world rotation (float64 both), with the same operations in the same order (so bitwise
    the same row), on Python floats: for one reading several times faster than (1, .) arrays."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
    v0, v1, v2 = packed[7:10].tolist()
    out = np.empty(37)
    out[0:3] = (-r20, -r21, -r22)
    out[3:6] = packed[10:13]
    out[6:9] = (r00 * v0 + r10 * v1 + r20 * v2, r01 * v0 + r11 * v1 + r21 * v2, r02 * v0 + r12 * v1 + r22 * v2)
    out[9:33] = packed[13:37]
    out[33:37] = packed[61:65]
    return out


class ObservationLayout:
    """The observation vector of an :class:`EnvConfig`'s layout (``config.observation``, see the
    module docstring), from a sensor reading and the gait parameters in force.

    :class:`QuadrupedWalkEnv` builds its observations with it, and so does a robot's runner
    (:mod:`quadctl.deploy`) from measured and estimated values, so the two cannot drift apart.

    Args:
        config: the environment; its ``observation`` layout and ``adapted_params`` are used.
        ranges: the gait-parameter ranges the adapted parameters are normalised over.
    """

    def __init__(self, config: EnvConfig, ranges: GaitRanges) -> None:
        self.layout = config.observation
        self.dim = config.observation_dim
        self.adapted = config.adapted_params
        self.has_command = config.commands is not None
        #: Entries of the height scan that end the observation (0 without one).
        self.scan_size = 0 if config.height_scan is None else config.height_scan.size
        self._param_lo = [getattr(ranges, n).min for n in self.adapted]
        self._param_hi = [getattr(ranges, n).max for n in self.adapted]

    @property
    def needs_body_frame(self) -> bool:
        """True when :meth:`build` needs the body rotation (the ``"local"`` and ``"proprio"``
        layouts; ``"local"`` also the terrain height under the body)."""
        return self.layout in ("local", "proprio")

    def normalised_params(self, params: GaitParams) -> list[float]:
        """The adapted gait parameters, normalised to [-1, 1] over their ranges."""
        return [
            2.0 * (getattr(params, name) - lo) / (hi - lo) - 1.0
            for name, lo, hi in zip(self.adapted, self._param_lo, self._param_hi, strict=True)
        ]

    def build(
        self,
        r: SensorReading,
        params: GaitParams,
        body_rotation: np.ndarray | None = None,
        ground_height: float | None = None,
        command: tuple[float, float, float] | None = None,
        noise: np.ndarray | None = None,
        height_scan: np.ndarray | None = None,
    ) -> np.ndarray:
        """The (``dim``,) observation.

        Args:
            r: the reading (every field as :class:`~quadctl.sim.SensorReading` documents it;
                ``packed`` must hold the other fields in order).
            params: the gait parameters in force (their adapted ones end the observation).
            body_rotation: (3, 3) body-to-world rotation (``"local"`` and ``"proprio"`` layouts).
            ground_height: terrain height under the body [m], world z (``"local"`` layout only).
            command: the velocity command in force (vx, vy, yaw rate), with commands.
            noise: (37,) observation noise added to the ``"proprio"`` entries, or None.
            height_scan: the (``scan_size``,) height scan
                (:func:`quadctl.envs.height_scan.scan_heights`), given exactly when the
                configuration has one.
        """
        if (height_scan is None) != (self.scan_size == 0) or (
            height_scan is not None and np.shape(height_scan) != (self.scan_size,)
        ):
            raise ConfigError(
                "ObservationLayout.build",
                "height_scan",
                None if height_scan is None else np.shape(height_scan),
                f"a ({self.scan_size},) scan" if self.scan_size else "None (the configuration has no height scan)",
            )
        n = len(self.adapted)
        if self.layout == "proprio":
            if body_rotation is None or (self.has_command and command is None):
                raise ConfigError(
                    "ObservationLayout.build", "body_rotation, command", None, "given for the 'proprio' layout"
                )
            core = proprio_row(r.packed, np.asarray(body_rotation))
            if noise is not None:
                core = core + noise
            obs = np.empty(self.dim)
            obs[:37] = core
            k = 37
            if self.has_command:
                obs[37:40] = command
                k = 40
            if n:
                obs[k : k + n] = self.normalised_params(params)
            if height_scan is not None:
                obs[k + n :] = height_scan
            return obs
        if self.layout == "reference":
            # The reference layout's first 65 entries are SensorReading.packed, in the same order.
            obs = np.empty(self.dim)
            obs[:65] = r.packed
            if n:
                obs[65 : 65 + n] = self.normalised_params(params)
            if height_scan is not None:
                obs[65 + n :] = height_scan
            return obs
        if body_rotation is None or ground_height is None:
            raise ConfigError(
                "ObservationLayout.build", "body_rotation, ground_height", None, "both given for the 'local' layout"
            )
        rot = body_rotation
        parts = [
            np.array([r.body_pos[2] - ground_height]),
            r.body_quat,
            rot.T @ r.body_linvel,
            r.body_angvel,
            r.q,
            r.dq,
            ((r.foot_pos - r.body_pos) @ rot).ravel(),
            (r.foot_vel @ rot).ravel(),
            r.foot_contact,
        ]
        if n:
            values = np.array([getattr(params, name) for name in self.adapted])
            lo, hi = np.array(self._param_lo), np.array(self._param_hi)
            parts.append(2.0 * (values - lo) / (hi - lo) - 1.0)
        if height_scan is not None:
            parts.append(height_scan)
        return np.concatenate(parts)


class QuadrupedWalkEnv(gym.Env):
    """The walking environment of an :class:`~quadctl.envs.config.EnvConfig` (see the module
    docstring for the action, observation and episode rules).

    Args:
        config: the environment; the class's ``default_config`` when None.
        render_mode: None or ``"rgb_array"`` (headless with ``MUJOCO_GL=egl`` or ``osmesa``).
        seed: when given, the environment resets once with it at construction.
        robot: an already loaded robot to share between environments (it must be the one
            ``config.robot`` names; loaded when None), or a built-in robot's name, which sets the
            configuration's ``robot`` field (as ``gymnasium.make(..., robot="go1")`` does).
        **fields: :class:`EnvConfig` fields overriding ``config``'s, the terrain's as
            ``terrain_<name>`` (see :meth:`EnvConfig.from_kwargs`); this is how
            ``gymnasium.make`` passes them.

    ``reset(options={"randomize": True})`` perturbs one episode; ``options={"terrain_seed": s}``
    picks a generated terrain.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}
    #: The configuration of ``QuadrupedWalkEnv()`` without arguments.
    default_config: ClassVar[EnvConfig] = EnvConfig()

    def __init__(
        self,
        config: EnvConfig | None = None,
        *,
        render_mode: str | None = None,
        seed: int | None = None,
        robot: Robot | str | None = None,
        **fields: Any,
    ) -> None:
        super().__init__()
        if isinstance(robot, str):  # the configuration's robot field, by keyword (gymnasium.make)
            fields["robot"], robot = robot, None
        if config is not None and not isinstance(config, EnvConfig):
            raise ConfigError(type(self).__name__, "config", config, "an EnvConfig or None")
        config = EnvConfig.from_kwargs(config if config is not None else self.default_config, **fields)
        expected = type(self).default_config.action
        if type(self) is not QuadrupedWalkEnv and config.action != expected:
            raise ConfigError(
                type(self).__name__, "action", config.action, f"{expected!r} (use QuadrupedWalkEnv for other actions)"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UnknownNameError("render mode", str(render_mode), self.metadata["render_modes"])
        self.config = config
        self.robot = env_robot(config, robot, type(self).__name__)
        #: The robot-dependent numbers (quadctl's own for its robot; see quadctl.envs.scaling).
        self.scaling = robot_scaling(config, self.robot)
        self.world = build_env_world(config, self.robot)
        model = self.world.model
        if config.physics_dt is not None:
            model.opt.timestep = config.physics_dt
        dt_phys = float(model.opt.timestep)
        substeps = config.control_dt / dt_phys
        if not (abs(substeps - round(substeps)) < 1e-9 and round(substeps) >= 1):
            raise ConfigError(
                type(self).__name__, "control_dt", config.control_dt, f"a multiple of physics_dt = {dt_phys} s"
            )
        self.sim = Simulation(model, self.robot, self.world.heightfield, round(substeps))
        self.control_ticks = round(config.policy_dt / config.control_dt)
        self.dt_policy = self.control_ticks * self.sim.dt_control
        if config.episode_steps is not None:
            self.max_episode_steps = config.episode_steps
        else:
            self.max_episode_steps = round(config.episode_seconds / self.dt_policy)
        self.ranges = self.scaling.ranges
        self.controller = AdaptiveController(
            self.robot,
            params=config.gait,
            ranges=self.ranges,
            residual_scale=self.scaling.residual_scale,
            residual_scale_z=self.scaling.residual_scale_z,
            command_config=None if config.commands is None else config.commands.command_config(),
            param_action=config.param_action,
        )
        #: The reward weights of the episode in progress (those of its terrain kind).
        self.weights = self.scaling.weights
        self.render_mode = render_mode
        self._renderer: mujoco.Renderer | None = None
        adapted = config.adapted_params
        self._n_deltas = len(adapted)
        self._delta_scale_list = [self.scaling.delta_scales[n] for n in adapted]
        self._residual_bound_list = self.scaling.residual_bounds.tolist()
        #: Builds the observation of ``config.observation`` (shared with :mod:`quadctl.deploy`).
        self.observation_layout = ObservationLayout(config, self.ranges)
        self._scan_points, self._scan_reference = scan_geometry(
            config.height_scan, self.robot.scale.reach, self.scaling.hip_height, self.robot.foot_radius
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(config.action_dim,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(config.observation_dim,), dtype=np.float64)
        self._steps = 0
        self._reading: SensorReading | None = None
        self._last_obs = np.zeros(config.observation_dim)
        self._ik_failures = 0
        self._divergences = 0
        #: The terrain of each episode (and the curriculum's state).
        self.terrain = TerrainSchedule(
            config,
            type(self).__name__,
            self.scaling.hip_height,
            nominal_speed=self.controller.nominal_params.nominal_speed(),
        )
        self._x_start = 0.0
        #: The velocity command in force (None without commands).
        self.commands = None if config.commands is None else CommandSchedule(config.commands)
        #: The randomisation's state (None without randomisation).
        self.perturbed = None if config.randomization is None else Perturbed(self.sim, config.randomization)
        self._zero_split = self._split_action(np.zeros(config.action_dim))
        #: The foothold offsets' state (None without ``config.footholds``), and the controller's
        #: last (swing flags, leg phases) it plans from.
        self.footholds = (
            None if config.footholds is None else FootholdPlanner(config.footholds, 1, self.robot.scale.height)
        )
        self._last_gait: tuple[np.ndarray, np.ndarray] | None = None
        if seed is not None:
            self.reset(seed=seed)

    @property
    def current_terrain_seed(self) -> int | None:
        """The terrain seed of the episode in progress (None on a world file)."""
        return self.terrain.seed

    @property
    def steps(self) -> int:
        """Policy steps taken in the current episode."""
        return self._steps

    @property
    def residual_scale(self) -> float:
        """Foot residual per unit action [m] (``config.residual_scale`` scaled to the robot)."""
        return self.scaling.residual_scale

    # ------------------------------------------------------------------ actions
    def _split_action(self, action: np.ndarray) -> tuple[list[float] | None, list[float]]:
        """Validate, clip and scale an action into (parameter deltas, 12 residuals, leg-major)."""
        try:
            a = np.asarray(action, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ActionError(f"action cannot be read as numbers: {exc}") from exc
        expected = self.action_space.shape
        if a.shape != expected and a.shape != (1, *expected):
            raise ActionError(f"action has shape {a.shape}; expected {expected}")
        values = a.ravel().tolist()
        # One sum on the hot path; only a non-finite sum (NaN, inf, or an overflow) gets the full check.
        if not math.isfinite(sum(values)) and not np.isfinite(a).all():
            bad = np.flatnonzero(~np.isfinite(a.ravel())).tolist()
            raise ActionError(f"action holds NaN or infinite values at indices {bad}")
        clipped = [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values]
        n = self._n_deltas
        deltas = [v * s for v, s in zip(clipped[:n], self._delta_scale_list, strict=True)] if n else None
        return deltas, [v * s for v, s in zip(clipped[n:], self._residual_bound_list, strict=True)]

    # ------------------------------------------------------------------ observation
    def height_scan(self, r: SensorReading) -> np.ndarray | None:
        """The height scan of reading ``r`` (``config.height_scan``; None without one)."""
        scan = self.config.height_scan
        if scan is None:
            return None
        yaw = rpy_from_quat(*r.body_quat.tolist())[2]
        return scan_heights(self.sim.heightfield, self._scan_points, r.body_pos, yaw, self._scan_reference, scan.clip)

    def _observation(self, r: SensorReading) -> np.ndarray:
        layout = self.observation_layout
        scan = self.height_scan(r)
        if layout.layout == "proprio":
            p = self.perturbed
            noise = p.noise(self.np_random, PROPRIO_NOISE) if p is not None and p.config.obs_noise > 0 else None
            command = None if self.commands is None else tuple(self.commands.command)
            return layout.build(
                r, self.controller.params, self.sim.body_rotation(), command=command, noise=noise, height_scan=scan
            )
        if layout.needs_body_frame:
            ground = self.sim.terrain_height(r.body_pos[0], r.body_pos[1])
            return layout.build(r, self.controller.params, self.sim.body_rotation(), ground, height_scan=scan)
        return layout.build(r, self.controller.params, height_scan=scan)

    # ------------------------------------------------------------------ reward
    def _get_rew(
        self, r: SensorReading, rpy: tuple[float, float, float], x_before: float, swing: np.ndarray, fell: bool = False
    ) -> tuple[float, dict[str, float]]:
        """Reward and its terms (``info["reward/<term>"]``); they sum to the reward.

        Args:
            r: the reading at the end of the step.
            rpy: body roll, pitch, yaw at the end of the step [rad].
            x_before: body x at the start of the step [m].
            swing: (4,) swing flags of the gait's last tick.
            fell: the step ends the episode by a fall.
        """
        w = self.weights
        if self.commands is not None:
            rot = self.sim.body_rotation()
            core = proprio_row(r.packed, rot)[None]  # bitwise the batched rows (tests/test_properties.py)
            n_match = sum((c == 1.0) != s for c, s in zip(r.foot_contact.tolist(), swing.tolist(), strict=True))
            arrays = tracking_terms(
                w,
                np.array([self.commands.command]),
                core[:, 6:9],
                core[:, 3:6],
                core[:, 0:3],
                np.array([n_match]),
                np.array([fell]),
                r.q[None],
                self.robot.q_standing,
            )
            total = np.zeros(1)
            for t in arrays.values():
                total = total + t
            return float(total[0]), {k: float(v[0]) for k, v in arrays.items()}
        vx = (float(r.body_pos[0]) - x_before) / self.dt_policy
        if w.forward_cap is not None:
            vx = min(vx, w.forward_cap)
        roll, pitch, yaw = (math.degrees(v) for v in rpy)
        # A leg matches its phase when it is in contact exactly when it is in stance.
        n_match = sum((c == 1.0) != s for c, s in zip(r.foot_contact.tolist(), swing.tolist(), strict=True))
        terms = {
            "reward/forward": w.forward * vx,
            "reward/lateral": w.lateral * abs(float(r.body_linvel[1])),
            "reward/contact": float(w.contact_match * n_match + w.contact_mismatch * (4 - n_match)),
            "reward/stability": w.stability * (roll * roll + pitch * pitch + yaw * yaw),
            "reward/alive": float(w.alive),
            "reward/fall": float(w.fall) if fell else 0.0,
        }
        return float(sum(terms.values())), terms

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        options = options or {}
        randomize = bool(options.get("randomize", self.config.randomize))
        walked = None if self._reading is None else float(self._reading.body_pos[0]) - self._x_start
        spec = self.terrain.next_episode(self.np_random, options, walked)
        self.terrain.apply(self.sim, spec)
        self.weights = self.scaling.weights_for(None if spec is None else spec.kind)
        x, y, yaw = draw_start(self.np_random, randomize, self.scaling.start_offset)
        if self.perturbed is not None:
            self.perturbed.reset(self.np_random, self._zero_split, 0.0)
        c = self.controller
        c.reset()
        standing = c.standing_targets()
        stand = standing.q_target
        if self.footholds is not None:
            self.footholds.reset([0])
            self._last_gait = (standing.swing[None], standing.leg_phase[None])
        self.sim.reset(stand, x=x, y=y, yaw=yaw, body_height=c.params.body_height)
        c.reset(stand)
        self._steps = 0
        self._ik_failures = 0
        try:
            if self.config.settle_steps:
                self.sim.step(self.config.settle_steps)
        except SimulationDivergedError as exc:  # pragma: no cover - a settle on valid terrain is stable
            raise SimulationDivergedError(f"while settling after reset: {exc.reason}", exc.time) from exc
        self._reading = self.sim.read()
        self._x_start = float(self._reading.body_pos[0])
        if self.perturbed is not None:
            self.perturbed.start(self.sim.time)
        if self.commands is not None:
            c.set_command(*self.commands.reset(self.np_random, options, self.sim.time))
        self._last_obs = self._observation(self._reading)
        return self._last_obs.copy(), self._info(diverged=False, terms={})

    def set_command(self, vx: float, vy: float, yaw_rate: float) -> np.ndarray:
        """Fix the velocity command ``(vx, vy, yaw_rate)`` [m/s, m/s, rad/s] from now to the end of
        the episode (no resampling; an outer loop such as a path follower calls this every step).

        Returns:
            the current observation with the new command in it (give it to the policy instead of
            the one the last step returned).

        Raises:
            quadctl.errors.ConfigError: the environment has no commands.
            quadctl.commands.CommandError: a component is outside the command ranges (nothing changes).
            quadctl.errors.ActionError: called before :meth:`reset`.
        """
        if self.commands is None:
            raise ConfigError(type(self).__name__, "commands", None, "a CommandSampling to take commands")
        if self._reading is None:
            raise ActionError(f"{type(self).__name__}.set_command before reset: call reset() first")
        self.controller.set_command(*self.commands.fix(vx, vy, yaw_rate))
        self._last_obs = self._observation(self._reading)
        return self._last_obs.copy()

    def _info(self, diverged: bool, terms: dict[str, float]) -> dict[str, Any]:
        r = self._reading
        return {
            **terms,
            "time": self.sim.time,
            "x": float(r.body_pos[0]) if r is not None else 0.0,
            "y": float(r.body_pos[1]) if r is not None else 0.0,
            "gait_params": self.controller.params.to_dict(),
            "ik_failures": self._ik_failures,
            "diverged": diverged,
            "divergences": self._divergences,
            "terrain_seed": self.terrain.seed,
            "terrain_kind": None if self.terrain.spec is None else self.terrain.spec.kind,
            "terrain_level": None if self.terrain.spec is None else self.terrain.spec.level,
            "command": None if self.commands is None else tuple(self.commands.command),
        }

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._reading is None:
            raise ActionError(f"{type(self).__name__}.step before reset: call reset() first")
        deltas, residuals = self._split_action(action)
        c, sim = self.controller, self.sim
        if self.perturbed is not None:
            deltas, residuals = self.perturbed.delayed((deltas, residuals))
            self.perturbed.push(self.np_random)
        if self.commands is not None and self.commands.update(self.np_random, sim.time):
            c.set_command(*self.commands.command)
        c.apply_action(deltas, residuals)
        x_before = float(self._reading.body_pos[0])
        try:
            for _ in range(self.control_ticks):
                rpy = sim.body_rpy()
                if self.footholds is not None:
                    c.set_foot_lift(self._foot_lift(float(rpy[2])))
                out = c.step(sim.dt_control, rpy)
                if self.footholds is not None:
                    self._last_gait = (out.swing[None], out.leg_phase[None])
                self._ik_failures += out.ik_failed
                sim.set_joint_targets(out.q_target)
                sim.step()
        except SimulationDivergedError as exc:
            self._divergences += 1
            info = self._info(diverged=True, terms={})
            info["divergence_reason"] = exc.reason
            return self._last_obs.copy(), 0.0, True, False, info
        self._steps += 1
        r = sim.read()
        self._reading = r
        obs = self._observation(r)
        # Non-finite, or so large that its square overflows: diverged either way.
        if not math.isfinite(obs @ obs):  # pragma: no cover - guarded by the divergence checks
            self._divergences += 1
            return self._last_obs.copy(), 0.0, True, False, self._info(diverged=True, terms={})
        self._last_obs = obs
        rpy = rpy_from_quat(*r.body_quat.tolist())
        terminated = abs(rpy[0]) > TILT_LIMIT or abs(rpy[1]) > TILT_LIMIT
        reward, terms = self._get_rew(r, rpy, x_before, out.swing, fell=terminated)
        truncated = (not terminated) and self._steps >= self.max_episode_steps
        return obs.copy(), reward, terminated, truncated, self._info(diverged=False, terms=terms)

    def _foot_lift(self, yaw: float) -> np.ndarray:
        """This tick's (4,) foothold offsets [m] (:mod:`quadctl.footholds`), from the feet's
        measured positions, the trunk's heading ``yaw`` [rad] and the controller's last tick."""
        swing, leg_phase = self._last_gait
        params = self.controller.params
        duty = np.array([params.duty_factor])
        xs, ys = self.footholds.points(
            self.sim.feet_xy()[None], swing, leg_phase, np.array([params.step_length]), duty,
            np.array([math.cos(yaw)]), np.array([math.sin(yaw)]),
        )  # fmt: skip
        heights = lookup(self.sim.heightfield, xs[0], ys[0])[None]
        return self.footholds.offsets(heights, swing, leg_phase, duty)[0]

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.sim.model, height=480, width=640)
            self._camera = mujoco.MjvCamera()
            self._camera.distance, self._camera.elevation, self._camera.azimuth = 1.2, -20.0, 120.0
        self._camera.lookat[:] = self.sim.data.xpos[self.sim.trunk_id]
        self._renderer.update_scene(self.sim.data, self._camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()


def make_env(config: EnvConfig, render_mode: str | None = None, robot: Robot | None = None) -> QuadrupedWalkEnv:
    """The environment of ``config``."""
    return QuadrupedWalkEnv(config, render_mode=render_mode, robot=robot)
