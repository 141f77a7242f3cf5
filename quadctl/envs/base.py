"""Shared machinery of the quadctl Gymnasium environments.

The environment owns a :class:`~quadctl.sim.Simulation` and an
:class:`~quadctl.controller.AdaptiveController`; it knows nothing of how the IK works. One policy
step applies the action, then runs ``policy_dt / control_dt`` controller ticks, each of
``control_dt / physics_dt`` physics steps.

Rates (defaults chosen by measurement, see ``benchmarks/bench.py``): physics 2 ms (500 Hz),
controller and policy 20 ms (50 Hz). The controller at 50 Hz walks as well as at 100 Hz (same
speed and tilt over 17 s trials) and halves the IK cost. ``policy_dt = control_dt = physics_dt``
gives the reference's mode of one action per physics step.

Observation layouts (``observation=``):

``"reference"`` (default, the reference specification; 65-D, +4 gait parameters = 69-D):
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
    65:69  4    gait parameters normalised to [-1, 1] (AdaptiveGaitEnv only)
    ====== ==== ===================================================

``"local"`` (no world x, y, so a policy cannot memorise one terrain; 63-D, +4 = 67-D):
    body height above the terrain under it (1); quaternion (4); linear velocity in the body
    frame (3); angular velocity (3); joint positions (12) and velocities (12); foot positions
    relative to the body, body frame (12); foot velocities, body frame (12); contacts (4);
    gait parameters (4, AdaptiveGaitEnv only).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np

from quadctl import paths
from quadctl.controller import DEFAULT_RESIDUAL_SCALE, AdaptiveController
from quadctl.errors import ActionError, ConfigError, SimulationDivergedError, UnknownNameError
from quadctl.gait import PARAM_NAMES, GaitParams, GaitRanges, resolve_gait
from quadctl.robot import Robot, load_robot
from quadctl.sim import SensorReading, Simulation, rpy_from_quat
from quadctl.terrain import DEFAULT_LEVEL, TerrainSpec, generate_terrain
from quadctl.worlds import World, build_world, load_world, set_terrain

#: Per-policy-step scale of the four gait-parameter deltas (reference values) [m, m, s, m].
PARAM_DELTA_SCALES: dict[str, float] = {
    "step_height": 0.005,
    "step_length": 0.005,
    "cycle_time": 0.05,
    "body_height": 0.003,
}


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms.

    Attributes:
        forward: per m/s of forward (world x) trunk velocity, averaged over the policy step.
        lateral: per m/s of |lateral velocity| (negative: a penalty).
        contact_match: per leg whose contact matches its gait phase (swing without contact,
            stance with contact).
        contact_mismatch: per leg whose contact does not (negative).
        stability: per deg^2 of roll^2 + pitch^2 + yaw^2 (negative), as the reference computes it.
        alive: per step survived.
        forward_cap: forward velocity above which the forward term stops growing [m/s]; None for
            no cap (the reference).
        fall: added once on the step that ends the episode by a fall (tilt limit) (negative).
    """

    forward: float = 2000.0
    lateral: float = -2.0
    contact_match: float = 0.2
    contact_mismatch: float = -0.5
    stability: float = -2.0
    alive: float = 0.0
    forward_cap: float | None = None
    fall: float = 0.0

    def __post_init__(self) -> None:
        for name in ("forward", "lateral", "contact_match", "contact_mismatch", "stability", "alive", "fall"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ConfigError("RewardWeights", name, value, "a finite number")
        cap = self.forward_cap
        if cap is not None and not (isinstance(cap, (int, float)) and math.isfinite(cap) and cap > 0):
            raise ConfigError("RewardWeights", "forward_cap", cap, "None or > 0 m/s")


#: Episodes terminate when |roll| or |pitch| exceeds this [rad].
_TILT_LIMIT = float(np.radians(60.0))

REWARD_SETS: dict[str, RewardWeights] = {
    # The reference project's dense reward.
    "reference": RewardWeights(),
    # The same terms with the forward term scaled to the size of the others, tilt penalised less
    # harshly and a bonus for staying up: it rewards speed without drowning the balance terms.
    "balanced": RewardWeights(forward=20.0, lateral=-4.0, stability=-0.01, alive=1.0),
    # The reference terms with the forward term capped at 1 m/s (Froude 0.6 at the default hip
    # height) and a fall penalty of 25 steps at the cap: the reference reward grows without bound
    # with speed, and the policy trained on it ran at 1.7-1.9 m/s and fell on 5-20 % of unseen
    # terrains; this one asks for a speed that is enough and for never falling.
    "robust": RewardWeights(forward_cap=1.0, fall=-50_000.0),
}


def _world_for(model_path: str | Path | None, terrain_seeds: Sequence[int] | None, level: int) -> World:
    if terrain_seeds is not None:
        return build_world(seed=int(terrain_seeds[0]), level=level)
    return load_world(model_path if model_path is not None else paths.WORLD_TRAIN_PATH)


class QuadrupedWalkEnv(gym.Env):
    """Base class of :class:`~quadctl.envs.AdaptiveGaitEnv` and :class:`~quadctl.envs.ResidualWalkEnv`
    (see those for the action spaces).

    Arguments:

    ===================== ============================ ==================================================
    argument              default                      meaning
    ===================== ============================ ==================================================
    ``model_path``        ``models/world_train.xml``   world XML including ``models/robot.xml``
    ``gait_params``       robot defaults               nominal gait: GaitParams, dict or YAML path
    ``residual_scale``    0.01                         foot residual per unit action [m]
    ``max_episode_steps`` None                         episode length in policy steps (overrides seconds)
    ``episode_seconds``   30.0                         episode length in simulated seconds
    ``settle_steps``      250                          physics steps standing still after reset
    ``seed``              None                         seed (resets once at construction when given)
    ``terrain_seeds``     None                         a seed or pool of generated terrains, drawn per reset
    ``terrain_level``     4                            level of generated terrains (0 flat ... 5)
    ``policy_dt``         0.02                         policy period [s]
    ``control_dt``        0.02                         controller (gait + IK) period [s]
    ``physics_dt``        world file (0.002)           physics time step [s]
    ``reward``            ``"reference"``              named reward set (``REWARD_SETS``)
    ``reward_weights``    None                         per-term overrides of the reward set
    ``observation``       ``"reference"``              ``"reference"`` or ``"local"`` (see base module)
    ``randomize``         False                        perturb start x, y (+-0.2 m) and yaw (+-0.2 rad)
    ``render_mode``       None                         ``"rgb_array"`` (headless with MUJOCO_GL)
    ===================== ============================ ==================================================

    ``reset(options={"randomize": True})`` perturbs one episode; ``options={"terrain_seed": s}``
    picks a terrain. Episodes end ``terminated`` when |roll| or |pitch| exceeds 60 deg or the
    physics diverges (``info["diverged"]``), and ``truncated`` at the time limit.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}
    adaptive: ClassVar[bool] = False

    def __init__(
        self,
        model_path: str | Path | None = None,
        gait_params: GaitParams | dict[str, float] | str | Path | None = None,
        residual_scale: float = DEFAULT_RESIDUAL_SCALE,
        max_episode_steps: int | None = None,
        episode_seconds: float = 30.0,
        settle_steps: int = 250,
        seed: int | None = None,
        terrain_seeds: Sequence[int] | int | None = None,
        terrain_level: int = DEFAULT_LEVEL,
        policy_dt: float = 0.02,
        control_dt: float = 0.02,
        physics_dt: float | None = None,
        reward: str = "reference",
        reward_weights: dict[str, float] | None = None,
        observation: str = "reference",
        randomize: bool = False,
        render_mode: str | None = None,
        robot: Robot | None = None,
    ) -> None:
        super().__init__()
        if model_path is not None and terrain_seeds is not None:
            raise ConfigError(type(self).__name__, "terrain_seeds", terrain_seeds, "None when model_path is given")
        if isinstance(terrain_seeds, (int, np.integer)):
            terrain_seeds = [int(terrain_seeds)]
        if terrain_seeds is not None and len(terrain_seeds) == 0:
            raise ConfigError(type(self).__name__, "terrain_seeds", terrain_seeds, "a non-empty list of seeds")
        if reward not in REWARD_SETS:
            raise UnknownNameError("reward set", reward, REWARD_SETS)
        if observation not in ("reference", "local"):
            raise UnknownNameError("observation", observation, ("reference", "local"))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UnknownNameError("render mode", str(render_mode), self.metadata["render_modes"])
        if not (isinstance(settle_steps, int) and settle_steps >= 0):
            raise ConfigError(type(self).__name__, "settle_steps", settle_steps, "integer >= 0")
        self.robot = robot if robot is not None else load_robot()
        self.terrain_seeds = None if terrain_seeds is None else [int(s) for s in terrain_seeds]
        self.terrain_level = int(terrain_level)
        self.world = _world_for(model_path, self.terrain_seeds, self.terrain_level)
        model = self.world.model
        if physics_dt is not None:
            if not 0 < physics_dt <= 0.01:
                raise ConfigError(type(self).__name__, "physics_dt", physics_dt, "(0, 0.01] s")
            model.opt.timestep = physics_dt
        dt_phys = float(model.opt.timestep)
        substeps = control_dt / dt_phys
        ticks = policy_dt / control_dt
        if not (abs(substeps - round(substeps)) < 1e-9 and round(substeps) >= 1):
            raise ConfigError(type(self).__name__, "control_dt", control_dt, f"a multiple of physics_dt = {dt_phys} s")
        if not (abs(ticks - round(ticks)) < 1e-9 and round(ticks) >= 1):
            raise ConfigError(type(self).__name__, "policy_dt", policy_dt, f"a multiple of control_dt = {control_dt} s")
        self.sim = Simulation(model, self.robot, self.world.heightfield, round(substeps))
        self.control_ticks = round(ticks)
        self.dt_policy = self.control_ticks * self.sim.dt_control
        if max_episode_steps is not None:
            if not (isinstance(max_episode_steps, int) and max_episode_steps >= 1):
                raise ConfigError(type(self).__name__, "max_episode_steps", max_episode_steps, "integer >= 1")
            self.max_episode_steps = max_episode_steps
        else:
            if not episode_seconds > 0:
                raise ConfigError(type(self).__name__, "episode_seconds", episode_seconds, "> 0 s")
            self.max_episode_steps = round(episode_seconds / self.dt_policy)
        self.settle_steps = settle_steps
        gait_params = resolve_gait(gait_params)
        self.ranges = GaitRanges()
        self.controller = AdaptiveController(
            self.robot, params=gait_params, ranges=self.ranges, residual_scale=residual_scale
        )
        self.residual_scale = float(residual_scale)
        weights = REWARD_SETS[reward]
        if reward_weights:
            known = set(weights.__dataclass_fields__)
            for key in reward_weights:
                if key not in known:
                    raise UnknownNameError("reward weight", key, sorted(known))
            weights = RewardWeights(**{**weights.__dict__, **reward_weights})
        self.reward_name = reward
        self.weights = weights
        self.observation_kind = observation
        self.randomize_default = bool(randomize)
        self.render_mode = render_mode
        self._renderer: mujoco.Renderer | None = None
        self._delta_scale_list = [PARAM_DELTA_SCALES[n] for n in PARAM_NAMES]
        self._lo, self._hi = self.ranges.lows(), self.ranges.highs()
        self._lo_list, self._hi_list = self._lo.tolist(), self._hi.tolist()

        n_act = 16 if self.adaptive else 12
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(n_act,), dtype=np.float32)
        n_obs = (65 if observation == "reference" else 63) + (4 if self.adaptive else 0)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float64)
        self._steps = 0
        self._reading: SensorReading | None = None
        self._last_obs = np.zeros(n_obs)
        self._ik_failures = 0
        self._divergences = 0
        self.current_terrain_seed: int | None = None
        if seed is not None:
            self.reset(seed=seed)

    # ------------------------------------------------------------------ spaces and actions
    def _split_action(self, action: np.ndarray) -> tuple[list[float] | None, list[float]]:
        """Validate, clip and scale an action into (parameter deltas (4,), residuals (12,), leg-major)."""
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
        scale = self.residual_scale
        clipped = [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values]
        if self.adaptive:
            deltas = [v * s for v, s in zip(clipped[:4], self._delta_scale_list, strict=True)]
            return deltas, [v * scale for v in clipped[4:]]
        return None, [v * scale for v in clipped]

    # ------------------------------------------------------------------ observation
    def _observation(self, r: SensorReading) -> np.ndarray:
        if self.observation_kind == "reference":
            # The reference layout's first 65 entries are SensorReading.packed, in the same order.
            if not self.adaptive:
                return r.packed.copy()
            obs = np.empty(69)
            obs[:65] = r.packed
            p = self.controller.params
            values = (p.step_height, p.step_length, p.cycle_time, p.body_height)
            obs[65:] = [
                2.0 * (v - lo) / (hi - lo) - 1.0 for v, lo, hi in zip(values, self._lo_list, self._hi_list, strict=True)
            ]
            return obs
        rot = self.sim.body_rotation()
        ground = self.sim.terrain_height(r.body_pos[0], r.body_pos[1])
        parts = [
            np.array([r.body_pos[2] - ground]),
            r.body_quat,
            rot.T @ r.body_linvel,
            r.body_angvel,
            r.q,
            r.dq,
            ((r.foot_pos - r.body_pos) @ rot).ravel(),
            (r.foot_vel @ rot).ravel(),
            r.foot_contact,
        ]
        if self.adaptive:
            params = self.controller.params.as_array()
            parts.append(2.0 * (params - self._lo) / (self._hi - self._lo) - 1.0)
        return np.concatenate(parts)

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
        randomize = bool(options.get("randomize", self.randomize_default))
        if self.terrain_seeds is not None:
            if "terrain_seed" in options:
                tseed = int(options["terrain_seed"])
            else:
                # Drawn only when no terrain is asked for, so that a requested terrain's start
                # perturbation does not depend on the pool size.
                tseed = self.terrain_seeds[int(self.np_random.integers(len(self.terrain_seeds)))]
            if tseed != self.current_terrain_seed:
                hf = generate_terrain(TerrainSpec(seed=tseed, level=self.terrain_level))
                set_terrain(self.sim.model, hf)
                self.sim.heightfield = hf
            self.current_terrain_seed = tseed
        elif "terrain_seed" in options:
            raise ConfigError(
                type(self).__name__,
                "reset options['terrain_seed']",
                options["terrain_seed"],
                "none for an environment built on one world file (pass terrain_seeds to choose terrains)",
            )
        x, y, yaw = 0.0, 0.0, 0.0
        if randomize:
            x, y = self.np_random.uniform(-0.2, 0.2, size=2)
            yaw = float(self.np_random.uniform(-0.2, 0.2))
        c = self.controller
        c.reset()
        stand = c.standing_targets().q_target
        self.sim.reset(stand, x=float(x), y=float(y), yaw=yaw, body_height=c.params.body_height)
        c.reset(stand)
        self._steps = 0
        self._ik_failures = 0
        try:
            if self.settle_steps:
                self.sim.step(self.settle_steps)
        except SimulationDivergedError as exc:  # pragma: no cover - a settle on valid terrain is stable
            raise SimulationDivergedError(f"while settling after reset: {exc.reason}", exc.time) from exc
        self._reading = self.sim.read()
        self._last_obs = self._observation(self._reading)
        return self._last_obs.copy(), self._info(diverged=False, terms={})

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
            "terrain_seed": self.current_terrain_seed,
        }

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        deltas, residuals = self._split_action(action)
        c, sim = self.controller, self.sim
        c.apply_action(deltas, residuals)
        x_before = float(self._reading.body_pos[0])
        try:
            for _ in range(self.control_ticks):
                out = c.step(sim.dt_control, sim.body_rpy())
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
        terminated = abs(rpy[0]) > _TILT_LIMIT or abs(rpy[1]) > _TILT_LIMIT
        reward, terms = self._get_rew(r, rpy, x_before, out.swing, fell=terminated)
        truncated = (not terminated) and self._steps >= self.max_episode_steps
        return obs.copy(), reward, terminated, truncated, self._info(diverged=False, terms=terms)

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
