"""BatchedWalkVecEnv: N walking environments of one :class:`~quadctl.envs.config.EnvConfig` in one
process, as a stable-baselines3 ``VecEnv``.

Each environment is the single :class:`~quadctl.envs.walk.QuadrupedWalkEnv` of the same
configuration: fed the same reset seeds and actions, its observations, rewards, terminations and
truncations are bitwise the single environment's (``tests/test_batched_env.py``). What differs is
how the work is done:

- the controllers' per-tick math (action split, gait, heading hold, levelling, closed-form IK and
  its leg kinematics) runs vectorised across environments and legs
  (:class:`quadctl.batched.BatchedAdaptiveController`); per environment stay the QPs with an
  active bound (each environment's own OSQP problem) and the IK's scalar tail;
- the physics of the N environments (``mj_step`` substeps, then the sensor read's
  ``mj_forward``) runs on a pool of threads, one contiguous chunk of environments each: MuJoCo's
  bindings release the GIL inside ``mj_step``, so the chunks run on separate cores;
- observations and rewards are computed on (N, .) arrays, in the single environment's operation
  order (a height scan per environment, with the single environment's function); the few
  transcendental functions (roll, pitch, yaw of each trunk) per environment with :mod:`math`, as
  the single environment does.

Episodes auto-reset as in ``DummyVecEnv``: the final observation goes to
``info["terminal_observation"]`` and a time-out is flagged ``info["TimeLimit.truncated"]``.
Rewards are float32, as ``DummyVecEnv`` stores them. Wrap it in ``VecMonitor`` for episode
statistics (there is no per-environment ``Monitor``).

``mujoco.rollout`` was measured as the alternative for the physics: it copies every state in
and out and cannot reuse the sensor read's forward pass, and was slower than the thread pool on
this workload (``benchmarks/bench.py`` reports the thread pool's scaling). Two worker processes
of one-thread batched environments, each half of the members, stepped up to 7 % faster alone
and trained slower inside PPO (README, Benchmarks); they are not used.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from quadctl.batched import BatchedAdaptiveController
from quadctl.envs.command_sampling import CommandSchedule
from quadctl.envs.config import EnvConfig
from quadctl.envs.height_scan import scan_geometry, scan_heights_of
from quadctl.envs.randomization import Perturbed
from quadctl.envs.rewards import stack_weights, tracking_terms
from quadctl.envs.scaling import env_robot, robot_scaling
from quadctl.envs.terrain_schedule import TerrainSchedule
from quadctl.envs.walk import PROPRIO_NOISE, TILT_LIMIT, build_env_world, draw_start, proprio_rows
from quadctl.errors import ActionError, ConfigError, SimulationDivergedError
from quadctl.footholds import FootholdPlanner
from quadctl.gait import PARAM_NAMES
from quadctl.robot import Robot
from quadctl.sim import Simulation, finish_packed, rpy_from_quat
from quadctl.terrain.stack import HeightfieldStack
from quadctl.validation import require_int


class BatchedWalkVecEnv(VecEnv):
    """``n_envs`` environments of ``config``, stepped together.

    Args:
        config: the environment of every member (the ``"reference"`` or ``"proprio"`` observation layout).
        n_envs: number of environments N.
        n_threads: physics threads (default: the CPU count, at most N); 1 steps them in the
            calling thread.
        robot: an already loaded robot (loaded when None).
    """

    def __init__(
        self,
        config: EnvConfig,
        n_envs: int,
        n_threads: int | None = None,
        robot: Robot | None = None,
    ) -> None:
        owner = "BatchedWalkVecEnv"
        if not isinstance(config, EnvConfig):
            raise ConfigError(owner, "config", config, "an EnvConfig")
        if config.observation not in ("reference", "proprio"):
            raise ConfigError(
                owner, "config.observation", config.observation, "'reference' or 'proprio' (the batched layouts)"
            )
        n = require_int(owner, "n_envs", n_envs, 1)
        threads = min(os.cpu_count() or 1, n) if n_threads is None else require_int(owner, "n_threads", n_threads, 1)
        self.config = config
        self.robot = env_robot(config, robot, owner)
        #: The robot-dependent numbers (quadctl.envs.scaling), as the single environment's.
        self.scaling = robot_scaling(config, self.robot)
        self.worlds = [build_env_world(config, self.robot) for _ in range(n)]
        self.sims: list[Simulation] = []
        for world in self.worlds:
            model = world.model
            if config.physics_dt is not None:
                model.opt.timestep = config.physics_dt
            substeps = config.control_dt / float(model.opt.timestep)
            if not (abs(substeps - round(substeps)) < 1e-9 and round(substeps) >= 1):
                raise ConfigError(
                    owner, "control_dt", config.control_dt, f"a multiple of physics_dt = {model.opt.timestep} s"
                )
            self.sims.append(Simulation(model, self.robot, world.heightfield, round(substeps)))
        sim0 = self.sims[0]
        self.control_ticks = round(config.policy_dt / config.control_dt)
        self.dt_control = sim0.dt_control
        self.dt_policy = self.control_ticks * sim0.dt_control
        self.max_episode_steps = (
            config.episode_steps if config.episode_steps is not None else round(config.episode_seconds / self.dt_policy)
        )
        self.ranges = self.scaling.ranges
        self.controller = BatchedAdaptiveController(
            self.robot,
            n,
            params=config.gait,
            ranges=self.ranges,
            residual_scale=self.scaling.residual_scale,
            residual_scale_z=self.scaling.residual_scale_z,
            command_config=None if config.commands is None else config.commands.command_config(),
            param_action=config.param_action,
        )
        self.weights = self.scaling.weights
        #: Each member's reward weights for its episode in progress (those of its terrain kind),
        #: stacked into (N,) arrays when they can differ (``reward_weights_by_kind``), else None.
        self.member_weights = [self.weights] * n
        self._stacked_weights = stack_weights(self.member_weights) if self.scaling.kind_weights else None
        adapted = config.adapted_params
        self._n_deltas = len(adapted)
        self._param_cols = [PARAM_NAMES.index(p) for p in adapted]
        self._delta_scales = np.array([self.scaling.delta_scales[p] for p in adapted])
        self._residual_bounds = self.scaling.residual_bounds
        self._param_lo = np.array([getattr(self.ranges, p).min for p in adapted])
        self._param_hi = np.array([getattr(self.ranges, p).max for p in adapted])
        observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(config.observation_dim,), dtype=np.float64)
        action_space = gym.spaces.Box(-1.0, 1.0, shape=(config.action_dim,), dtype=np.float32)
        super().__init__(n, observation_space, action_space)
        self.n_threads = threads
        self._pool = ThreadPoolExecutor(threads - 1) if threads > 1 else None
        self._rngs: list[np.random.Generator | None] = [None] * n
        # Each member's sensors as its physics thread read them (Simulation.read_raw), finished
        # (finish_packed) in one pass on the calling thread.
        self._raw = np.zeros((n, 65))
        self._obs = np.zeros((n, config.observation_dim))
        self._packed = np.zeros((n, 65))  # SensorReading.packed of each environment's last reading
        self._qpos_quats = [sim.qpos_quat for sim in self.sims]
        #: The foothold offsets' state (None without ``config.footholds``), and the controller's
        #: last (swing flags, leg phases) of every member.
        self.footholds = (
            None if config.footholds is None else FootholdPlanner(config.footholds, n, self.robot.scale.height)
        )
        self._last_gait = (np.zeros((n, 4), dtype=bool), np.zeros((n, 4)))
        self._steps = np.zeros(n, dtype=np.int64)
        self._ik_failures = np.zeros(n, dtype=np.int64)
        self._divergences = np.zeros(n, dtype=np.int64)
        #: Each member's terrain schedule (and curriculum state).
        # The controller's nominal gait (its default: the robot's ranges' defaults), as the single env's.
        speed = (config.gait if config.gait is not None else self.ranges.defaults()).nominal_speed()
        self.terrains = [
            TerrainSchedule(config, type(self).__name__, self.scaling.hip_height, nominal_speed=speed) for _ in range(n)
        ]
        self._x_start = np.zeros(n)
        self._started = np.zeros(n, dtype=bool)
        #: Each member's velocity command (None without commands) and randomisation (None without).
        self.commands = None if config.commands is None else [CommandSchedule(config.commands) for _ in range(n)]
        self.perturbed = (
            None if config.randomization is None else [Perturbed(sim, config.randomization) for sim in self.sims]
        )
        self._noise = config.randomization is not None and config.randomization.obs_noise > 0
        self._trunk = self.sims[0].trunk_id
        #: The members' terrain maps, looked up together (None without a height scan or footholds).
        self.maps = None if config.height_scan is None and config.footholds is None else HeightfieldStack(n)
        if self.maps is not None:
            for i, sim in enumerate(self.sims):
                self.maps.hold(i, sim.heightfield)
        self._scan_points, self._scan_reference = scan_geometry(
            config.height_scan, self.robot.scale.reach, self.scaling.hip_height, self.robot.foot_radius
        )
        self._actions: np.ndarray | None = None
        #: (N,) float64 rewards of the last step (``step`` returns them as float32, as DummyVecEnv).
        self.last_rewards = np.zeros(n)

    # ------------------------------------------------------------------ threads
    def _run_each(self, work, ids: list[int] | None = None) -> None:
        """``work(i)`` for every environment ``i`` of ``ids`` (all by default), on the thread pool and
        this thread: each thread takes the next environment from a shared iterator (``next`` is
        atomic under the GIL), so uneven environments still keep every thread busy."""
        todo = iter(range(self.num_envs) if ids is None else ids)

        def drain() -> None:
            for i in todo:
                work(i)

        if self._pool is None:
            drain()
            return
        futures = [self._pool.submit(drain) for _ in range(self.n_threads - 1)]
        try:
            drain()
        finally:
            for f in futures:
                f.result()

    # ------------------------------------------------------------------ per-environment pieces
    def _np_random(self, i: int) -> np.random.Generator:
        rng = self._rngs[i]
        if rng is None:  # as gymnasium.Env.np_random: unseeded until reset(seed=...)
            rng, _ = seeding.np_random()
            self._rngs[i] = rng
        return rng

    def _reset_envs(self, ids: list[int], seeds: list[int | None], options: list[dict]) -> None:
        """Reset environments ``ids`` as ``QuadrupedWalkEnv.reset(seed, options)`` does."""
        starts = {}
        for i, seed, opts in zip(ids, seeds, options, strict=True):
            if seed is not None:
                self._rngs[i], _ = seeding.np_random(seed)
            rng = self._np_random(i)
            opts = opts or {}
            randomize = bool(opts.get("randomize", self.config.randomize))
            walked = float(self._packed[i, 0]) - self._x_start[i] if self._started[i] else None
            schedule = self.terrains[i]
            spec = schedule.next_episode(rng, opts, walked)
            schedule.apply(self.sims[i], spec)
            self.member_weights[i] = self.scaling.weights_for(None if spec is None else spec.kind)
            if self.maps is not None:
                self.maps.hold(i, self.sims[i].heightfield)
            starts[i] = draw_start(rng, randomize, self.scaling.start_offset)
            if self.perturbed is not None:
                self.perturbed[i].reset(rng, (np.zeros(4) if self._n_deltas else None, np.zeros(12)), 0.0)
        if self._stacked_weights is not None:
            self._stacked_weights = stack_weights(self.member_weights)
        c = self.controller
        c.reset(ids)
        standing = c.standing_targets(ids)
        stand = standing.q_target
        if self.footholds is not None:
            self.footholds.reset(ids)
            for last, value in zip(self._last_gait, (standing.swing, standing.leg_phase), strict=True):
                last[ids] = value
        body_height = c.params[ids, 3]
        for k, i in enumerate(ids):
            x, y, yaw = starts[i]
            self.sims[i].reset(stand[k], x=x, y=y, yaw=yaw, body_height=float(body_height[k]))
        c.reset(ids, stand)
        self._steps[ids] = 0
        self._ik_failures[ids] = 0
        settle, raw = self.config.settle_steps, self._raw

        def settle_and_read(i: int) -> None:
            if settle:
                self.sims[i].step(settle)
            self.sims[i].read_raw(raw[i])

        self._run_each(settle_and_read, ids)
        rows = raw[ids]
        finish_packed(rows)
        self._packed[ids] = rows
        for i in ids:
            self._x_start[i] = self._packed[i, 0]
            self._started[i] = True
            if self.perturbed is not None:
                self.perturbed[i].start(self.sims[i].time)
        if self.commands is not None:
            cmds = np.array(
                [
                    self.commands[i].reset(self._np_random(i), opts or {}, self.sims[i].time)
                    for i, opts in zip(ids, options, strict=True)
                ]
            )
            c.set_command(cmds, env_ids=ids)
        obs, _ = self._observe(ids, self._packed[ids])
        self._obs[ids] = obs

    def _observe(self, ids: list[int], packed: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Observations of members ``ids`` from their readings' (n, 65) packed values, and (for the
        "proprio" layout) the noiseless 37 proprio entries the reward uses."""
        n = len(ids)
        params = self.controller.params[ids]
        norm = None
        if self._n_deltas:
            v = params[:, self._param_cols]
            norm = 2.0 * (v - self._param_lo) / (self._param_hi - self._param_lo) - 1.0
        scans = self._scans(ids, packed)
        if self.config.observation == "reference":
            obs = np.empty((n, self.config.observation_dim))
            obs[:, :65] = packed
            if norm is not None:
                obs[:, 65 : 65 + self._n_deltas] = norm
            if scans is not None:
                obs[:, 65 + self._n_deltas :] = scans
            return obs, None
        rot = np.array([self.sims[i].data.xmat[self._trunk] for i in ids]).reshape(n, 3, 3)
        core = proprio_rows(packed, rot)
        noisy = core
        if self._noise:
            noisy = core + np.array([self.perturbed[i].noise(self._np_random(i), PROPRIO_NOISE) for i in ids])
        parts = [noisy]
        if self.commands is not None:
            parts.append(np.array([self.commands[i].command for i in ids], dtype=float))
        if norm is not None:
            parts.append(norm)
        if scans is not None:
            parts.append(scans)
        return np.concatenate(parts, axis=1), core

    def _scans(self, ids: list[int], packed: np.ndarray) -> np.ndarray | None:
        """(n, scan size) height scans of members ``ids`` (None without ``config.height_scan``),
        each as the single environment computes its own."""
        scan = self.config.height_scan
        if scan is None:
            return None
        yaws = [rpy_from_quat(*q)[2] for q in packed[:, 3:7].tolist()]
        return scan_heights_of(self.maps, ids, self._scan_points, packed[:, 0:3], yaws, self._scan_reference, scan.clip)

    # ------------------------------------------------------------------ VecEnv API
    def reset(self) -> VecEnvObs:
        ids = list(range(self.num_envs))
        self._reset_envs(ids, list(self._seeds), [dict(o) for o in self._options])
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in ids]
        return self._obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def _split_actions(self, actions: Any) -> tuple[np.ndarray | None, np.ndarray]:
        n = self.num_envs
        try:
            a = np.asarray(actions, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ActionError(f"actions cannot be read as numbers: {exc}") from exc
        expected = (n, self.config.action_dim)
        if a.shape != expected:
            raise ActionError(f"actions have shape {a.shape}; expected {expected}")
        if not np.isfinite(a).all():
            bad = np.argwhere(~np.isfinite(a)).tolist()
            raise ActionError(f"actions hold NaN or infinite values at (env, index) {bad}")
        clipped = np.where(a < -1.0, -1.0, np.where(a > 1.0, 1.0, a))
        k = self._n_deltas
        deltas = None
        if k:
            deltas = np.zeros((n, 4))
            deltas[:, self._param_cols] = clipped[:, :k] * self._delta_scales
        return deltas, clipped[:, k:] * self._residual_bounds

    def _tick(self, diverged: np.ndarray, reasons: list[str | None], read: bool) -> np.ndarray:
        """One controller tick of every environment (the batched controller, then the physics on
        the pool); with ``read``, each environment's sensors are read after its physics. Returns
        the (N, 4) swing flags of the tick."""
        sims, raw = self.sims, self._raw
        # As Simulation.body_rpy, per environment with math (a diverged one's is not used).
        quats = self._qpos_quats
        rpy = np.array([(0.0, 0.0, 0.0) if d else rpy_from_quat(*quats[i].tolist()) for i, d in enumerate(diverged)])
        if self.footholds is not None:
            self.controller.set_foot_lift(self._foot_lift(rpy[:, 2].tolist(), diverged))
        out = self.controller.step(self.dt_control, rpy)
        if self.footholds is not None:
            self._last_gait = (out.swing, out.leg_phase)
        self._ik_failures += out.ik_failed & ~diverged
        q_target = out.q_target

        def physics(i: int) -> None:
            if diverged[i]:
                return
            sim = sims[i]
            sim.set_joint_targets(q_target[i])
            try:
                sim.step()
            except SimulationDivergedError as exc:
                diverged[i] = True
                reasons[i] = exc.reason
                return
            if read:
                sim.read_raw(raw[i])

        self._run_each(physics)
        return out.swing

    def _foot_lift(self, yaws: list[float], diverged: np.ndarray) -> np.ndarray:
        """This tick's (N, 4) foothold offsets [m], as each single environment computes its own
        (a diverged member's at the origin: it resets before its next step)."""
        swing, leg_phase = self._last_gait
        c = self.controller
        duty = c.duty_factor
        feet = np.array([np.zeros((4, 2)) if d else sim.feet_xy() for sim, d in zip(self.sims, diverged, strict=True)])
        xs, ys = self.footholds.points(
            feet, swing, leg_phase, c.params[:, 1], duty,
            np.array([math.cos(y) for y in yaws]), np.array([math.sin(y) for y in yaws]),
        )  # fmt: skip
        heights = self.maps.heights_at(np.arange(self.num_envs), xs, ys)
        return self.footholds.offsets(heights, swing, leg_phase, duty)

    def step_wait(self) -> VecEnvStepReturn:
        if not self._started.all():
            raise ActionError(f"{type(self).__name__}.step before reset: call reset() first")
        n = self.num_envs
        deltas, residuals = self._split_actions(self._actions)
        c = self.controller
        if self.perturbed is not None:
            for i, p in enumerate(self.perturbed):
                d, r = p.delayed((None if deltas is None else deltas[i].copy(), residuals[i].copy()))
                if deltas is not None:
                    deltas[i] = d
                residuals[i] = r
                p.push(self._np_random(i))
        if self.commands is not None:
            changed = [i for i, cs in enumerate(self.commands) if cs.update(self._np_random(i), self.sims[i].time)]
            if changed:
                c.set_command(np.array([self.commands[i].command for i in changed]), env_ids=changed)
        c.apply_action(deltas, residuals)
        x_before = self._packed[:, 0].copy()
        diverged = np.zeros(n, dtype=bool)
        reasons: list[str | None] = [None] * n
        for tick in range(self.control_ticks):
            swing = self._tick(diverged, reasons, read=tick == self.control_ticks - 1)
        ok = ~diverged
        self._steps[ok] += 1
        self._divergences[diverged] += 1
        # A member that diverged was not read: its row stays its last reading, as before the step.
        packed = self._packed.copy()
        rows = self._raw[ok]
        finish_packed(rows)
        packed[ok] = rows
        # Only the members still running are observed (and draw observation noise): the single
        # environment returns at a divergence of its physics before it builds an observation.
        fresh = np.zeros((n, self.config.observation_dim))
        core = None if self.config.observation == "reference" else np.zeros((n, len(PROPRIO_NOISE)))
        if ok.any():
            fresh_ok, core_ok = self._observe(np.flatnonzero(ok).tolist(), rows)
            fresh[ok] = fresh_ok
            if core is not None:
                core[ok] = core_ok
        # Kept even when its observation is non-finite, as the single environment keeps its reading
        # (the curriculum measures the episode's walk from it).
        self._packed[ok] = packed[ok]
        # Non-finite, or so large that its square overflows: diverged either way (as the single env).
        newly = ok & ~np.isfinite(np.einsum("ij,ij->i", fresh, fresh))
        self._divergences[newly] += 1
        diverged |= newly
        ok = ~diverged
        obs = self._obs
        obs[ok] = fresh[ok]
        rpy_end = np.array([rpy_from_quat(*q) for q in packed[:, 3:7].tolist()])
        fell = ok & ((np.abs(rpy_end[:, 0]) > TILT_LIMIT) | (np.abs(rpy_end[:, 1]) > TILT_LIMIT))
        rewards = np.where(ok, self._rewards(packed, rpy_end, x_before, swing, fell, core)[0], 0.0)
        terminated = diverged | fell
        truncated = ok & ~fell & (self._steps >= self.max_episode_steps)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(n)]
        for i in np.flatnonzero(diverged).tolist():
            infos[i]["diverged"] = True
            if reasons[i] is not None:
                infos[i]["divergence_reason"] = reasons[i]
        out_obs = obs.copy()
        done_ids = np.flatnonzero(dones).tolist()
        if done_ids:
            for i in done_ids:
                infos[i]["terminal_observation"] = out_obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            self._reset_envs(done_ids, [None] * len(done_ids), [{} for _ in done_ids])
            out_obs[done_ids] = self._obs[done_ids]
        self.last_rewards = rewards
        return out_obs, rewards.astype(np.float32), dones, infos

    def _rewards(
        self,
        packed: np.ndarray,
        rpy: np.ndarray,
        x_before: np.ndarray,
        swing: np.ndarray,
        fell: np.ndarray,
        core: np.ndarray | None,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Rewards and their terms, (N,) each: ``QuadrupedWalkEnv._get_rew`` on arrays, in its order."""
        w = self.weights if self._stacked_weights is None else self._stacked_weights
        if self.commands is not None:
            contact = packed[:, 61:65]
            n_match = ((contact == 1.0) != swing).sum(axis=1)
            commands = np.array([cs.command for cs in self.commands], dtype=float)
            terms = tracking_terms(
                w,
                commands,
                core[:, 6:9],
                core[:, 3:6],
                core[:, 0:3],
                n_match,
                fell,
                packed[:, 13:25],
                self.robot.q_standing,
            )
            total = np.zeros(len(fell))
            for t in terms.values():
                total = total + t
            return total, terms
        vx = (packed[:, 0] - x_before) / self.dt_policy
        if w.forward_cap is not None:
            vx = np.where(vx > w.forward_cap, w.forward_cap, vx)
        deg = np.degrees(rpy)
        roll, pitch, yaw = deg[:, 0], deg[:, 1], deg[:, 2]
        contact = packed[:, 61:65]
        n_match = ((contact == 1.0) != swing).sum(axis=1)
        terms = {
            "reward/forward": w.forward * vx,
            "reward/lateral": w.lateral * np.abs(packed[:, 8]),
            "reward/contact": (w.contact_match * n_match + w.contact_mismatch * (4 - n_match)).astype(float),
            "reward/stability": w.stability * (roll * roll + pitch * pitch + yaw * yaw),
            "reward/alive": np.full(len(vx), w.alive, dtype=float),
            "reward/fall": np.where(fell, w.fall, 0.0),
        }
        total = np.zeros(len(vx))
        for t in terms.values():
            total = total + t
        return total, terms

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    # ------------------------------------------------------------------ attribute access (VecEnv API)
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        ids = self._get_indices(indices)
        if attr_name == "render_mode":
            return [None for _ in ids]
        value = getattr(self, attr_name)
        return [value for _ in ids]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise ConfigError("BatchedWalkVecEnv", attr_name, value, "no attribute can be set per environment")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        raise ConfigError("BatchedWalkVecEnv", method_name, None, "no per-environment methods")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
