"""Performance figures of quadctl, printed and written as JSON.

Every figure is the median of ``--repeats`` runs, and the speeds are also given as ratios against
a reference measured in the same process (the closed-form IK, raw ``mj_step`` replaying the same
controls on the same world), because the machines are shared and noisy.

    python benchmarks/bench.py [--repeats 7] [--sections ik,env,training,suite,terrain,deploy]
                               [--json benchmarks/results/bench.json]

Figures:
    ik_us_per_tick            QP IK (default IKConfig: closed-form QP solutions where no bound is
                              active, persistent OSQP otherwise), all four legs, warm start, along
                              the baseline gait's foot trajectory at the controller rate (50 Hz)
    ik_osqp_us_per_tick       the same with every QP solved by OSQP (IKConfig(closed_form=False))
    ik_extrapolate_us_per_tick  the default with IKConfig(extrapolate=True), for comparison
    ik_qps_per_tick           mean Gauss-Newton QPs per tick of the default IK
    ik_backend_share          share of those QPs that had an active bound and went to OSQP
    ik_daqp_us_per_tick       every QP through qpsolvers/daqp, for comparison
    analytic_ik_us_per_tick   closed-form IK on the same targets (reference)
    ik_max_err_m              largest foot error of the QP IK on those reachable targets
    batched_kinematics_us     the batched IK's leg kinematics (quadctl.batched.BatchedLegKinematics)
                              of 128 configurations along the same trajectory in one NumPy pass
    pinocchio_kinematics_us   the same 128 from Pinocchio, one LegKinematics update and the copies
                              of its joint Jacobians and feet each, as the IK's fallback does
                              (reference; the same bits)
    ik_extrapolate_max_err_m  the same with IKConfig(extrapolate=True)
    raw_mj_sim_s_per_wall_s   raw mj_step on the rough training world, replaying the baseline's controls
    baseline_sim_s_per_wall_s baseline controller + physics on the same world
    env_sim_s_per_wall_s      AdaptiveGaitEnv, random actions, rough world, one process
    env_vs_raw_ratio          env_sim_s_per_wall_s / raw_mj_sim_s_per_wall_s
    env_us_per_step           wall time of one AdaptiveGaitEnv step (20 ms simulated)
    env_ik_us_per_step        of which spent in the QP IK
    env_ik_qps_per_step       Gauss-Newton QPs per env step (random residuals move the targets more)
    env_ik_backend_share      share of those QPs that went to OSQP
    raw_us_per_policy_step    raw mj_step for the same 20 ms of simulated time

Training throughput (section ``training``), side by side in one run (the four PPO runs take turns,
whole rollouts at a time, and the batched environment takes turns with its raw replay):
    ppo_steps_per_s_dummy     PPO (the adaptive preset: 8 environments, DummyVecEnv) env steps/s,
                              updates included
    ppo_steps_per_s_subproc   the same with SubprocVecEnv (8 processes)
    ppo_steps_per_s_batched   the adaptive_batched preset: BatchedWalkVecEnv (128 environments,
                              physics on every core), the same samples per update
    ppo_batched_speedup       ppo_steps_per_s_batched / ppo_steps_per_s_dummy
    ppo_steps_per_s_batched_fixed_threads  the batched preset with torch's update threads (every
                              CPU) kept while collecting too, instead of one (the reference)
    ppo_rollout_threads_gain  ppo_steps_per_s_batched / ppo_steps_per_s_batched_fixed_threads
    batched_sim_s_per_wall_s  BatchedWalkVecEnv (128 environments, 2 threads) under actions drawn
                              as PPO's initial policy draws them (N(0, 0.61), clipped), rough world
    batched_raw_sim_s_per_wall_s  raw mj_step on one core replaying the controls the batched
                              environments applied, from the same states, on the same models
    batched_vs_raw_ratio      batched_sim_s_per_wall_s / batched_raw_sim_s_per_wall_s
    batched_vs_raw_ratio_uniform, batched_vs_raw_ratio_zero  the same under uniform random actions
                              (the IK's worst case: many bounded QPs) and zero actions (the trot)
    batched_controller_share  share of the batched env's wall time (PPO's initial actions) in its
                              controller: gaits and IK in one thread while the physics threads wait
    batched_step_ms, batched_controller_ms  median wall time of one step of that batched env
                              (PPO's initial actions) and of its controller in it, stepped in turn
                              with a twin whose IK asks Pinocchio per environment for the leg
                              kinematics instead of the NumPy pass (the same seeds and actions:
                              the observations are checked equal at every step)
    batched_step_ms_pinocchio, batched_controller_ms_pinocchio  the twin's (the reference)
    batched_kinematics_step_gain  batched_step_ms_pinocchio / batched_step_ms

The suite's training environment (section ``suite``; ``--suite-config``, default the footholds
policy's recipe ``training/experiments/curriculum_perceptive_z_fall_footholds.yaml``: height scan,
footholds, the five-kind curriculum, 20 s episodes):
    suite_batched_sim_s_per_wall_s  BatchedWalkVecEnv of that environment (128 environments, 2
                              threads) under PPO's initial actions, curriculum resets included
    suite_batched_raw_sim_s_per_wall_s  raw mj_step on one core replaying its controls
    suite_batched_vs_raw_ratio  their ratio

Terrain generation (section ``terrain``): the time to generate one heightfield, uncached, median of
5 seeds per repeat (each repeat other seeds):
    terrain_ms_<kind>         each kind of the suite at level 3 on the rough world's extent (14 m x
                              3 m, 121 x 561 points)
    suite_terrain_ms_<kind>   the same on the suite's course (36 m x 5 m, 201 x 1441 points)

The robot runner (section ``deploy``; ``benchmarks/deploy_bench.py`` measures the same for any
policy, with its import of torch checked):
    deploy_us_per_step        one 50 Hz step of quadctl.deploy's runner with the shipped deployable
                              policy (``--deploy-policy``): measurement -> observation -> ONNX
                              policy -> controller -> joint targets, over a recorded walk
    deploy_policy_us_per_step, deploy_controller_us_per_step  its ONNX policy, and the controller
                              alone on the same ticks (reference)
"""

from __future__ import annotations

import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

import mujoco
import numpy as np

from quadctl import paths
from quadctl.analytic_ik import analytic_ik
from quadctl.cli import ArgumentParser, command, output_path, positive_float, positive_int
from quadctl.controller import BaselineController
from quadctl.envs import AdaptiveGaitEnv, EnvConfig, TerrainConfig
from quadctl.fileio import write_json_atomic
from quadctl.gait import GaitParams, TrotGait
from quadctl.ik import IKConfig, WholeLegIK
from quadctl.kinematics import LegKinematics, forward_kinematics
from quadctl.robot import load_robot
from quadctl.sim import Simulation
from quadctl.worlds import load_world

CONTROL_DT = 0.02


def gait_targets(robot, ticks: int) -> np.ndarray:
    gait = TrotGait(robot)
    params = GaitParams()
    out = np.empty((ticks, 4, 3))
    for i in range(ticks):
        gait.advance(CONTROL_DT, params)
        out[i] = gait.foot_targets(params).p_feet
    return out


def time_ik(robot, targets: np.ndarray, config: IKConfig) -> tuple[float, float, float, float]:
    """(median us per tick, worst foot error [m], mean QPs per tick, share of the QPs solved by the
    backend rather than in closed form), the first 20 ticks excluded."""
    ik = WholeLegIK(robot, config)
    times, qps, backend, solutions = [], [], [], []
    for target in targets:
        t = time.perf_counter()
        res = ik.solve(target)
        times.append(time.perf_counter() - t)
        qps.append(res.iterations)
        backend.append(res.backend_solves)
        solutions.append(res.q)
    # Checked after the timed loop, so that the check's own allocations do not disturb the timing.
    worst = max(float(np.abs(forward_kinematics(robot, q) - t).max()) for q, t in zip(solutions, targets, strict=True))
    share = sum(backend[20:]) / max(sum(qps[20:]), 1)
    return statistics.median(times[20:]) * 1e6, worst, float(np.mean(qps[20:])), share


def time_analytic(robot, targets: np.ndarray) -> float:
    times = []
    for target in targets:
        t = time.perf_counter()
        analytic_ik(robot, target)
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e6


def time_kinematics(robot, targets: np.ndarray, n: int = 128, rounds: int = 200) -> tuple[float, float]:
    """(NumPy pass, Pinocchio per configuration) in us for the leg kinematics of ``n``
    configurations: the QP IK's solutions along ``targets``, medians over ``rounds``."""
    from quadctl.batched.kinematics import BatchedLegKinematics

    batched = BatchedLegKinematics.for_robot(robot)
    if batched is None:  # not Pinocchio's to the bit here: the IK uses Pinocchio, nothing to time
        return math.nan, math.nan
    ik = WholeLegIK(robot, IKConfig())
    q = np.array([ik.solve(t).q for t in targets[:n]])
    q_cols = np.ascontiguousarray(q.T)
    kin = LegKinematics(robot)
    jac, feet = np.empty((6, 12, n)), np.empty((12, n))
    numpy_times, pin_times = [], []
    for _ in range(rounds):
        t = time.perf_counter()
        batched.compute(q_cols)
        numpy_times.append(time.perf_counter() - t)
        t = time.perf_counter()
        for e in range(n):
            kin.update(q[e])
            jac[:, :, e] = kin.joint_jacobians
            feet[:, e] = kin.foot_positions().reshape(12)
        pin_times.append(time.perf_counter() - t)
    return statistics.median(numpy_times) * 1e6, statistics.median(pin_times) * 1e6


def baseline_and_raw(robot, seconds: float) -> tuple[float, float]:
    """(baseline controller + physics, raw mj_step replaying its controls) in sim-s per wall-s."""
    world = load_world(paths.WORLD_TRAIN_PATH)
    sim = Simulation(
        world.model,
        robot,
        world.heightfield,
        substeps_per_control=round(CONTROL_DT / world.model.opt.timestep),
    )
    c = BaselineController(robot)
    q0 = c.standing_targets().q_target
    sim.reset(q0)
    c.reset(q0)
    ticks = round(seconds / CONTROL_DT)
    ctrls = np.empty((ticks, 12))
    t = time.perf_counter()
    for i in range(ticks):
        out = c.step(sim.dt_control, sim.body_rpy())
        sim.set_joint_targets(out.q_target)
        sim.step()
        sim.read()
        ctrls[i] = out.q_target
    baseline = seconds / (time.perf_counter() - t)
    sim.reset(q0)
    model, data = sim.model, sim.data
    t = time.perf_counter()
    for q in ctrls:
        data.ctrl[:] = q
        mujoco.mj_step(model, data, nstep=sim.substeps)
    raw = seconds / (time.perf_counter() - t)
    return baseline, raw


def env_speed(steps: int, seed: int) -> tuple[float, float, float, float, float]:
    """(sim-s per wall-s, wall us per policy step, of which us in the IK, IK QPs per step, share
    of them solved by the backend) of AdaptiveGaitEnv."""
    env = AdaptiveGaitEnv(terrain_world="train")
    env.reset(seed=seed)
    ik = env.controller.ik
    solve = ik.solve
    ik_time = [0.0]
    counts = [0, 0]

    def timed_solve(*args, **kwargs):
        t0 = time.perf_counter()
        out = solve(*args, **kwargs)
        ik_time[0] += time.perf_counter() - t0
        counts[0] += out.iterations
        counts[1] += out.backend_solves
        return out

    ik.solve = timed_solve
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, size=(steps, 16)).astype(np.float32)
    sim_time = 0.0
    t = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        sim_time += env.dt_policy
        if terminated or truncated:
            env.reset()
    wall = time.perf_counter() - t
    env.close()
    qps, share = counts[0] / steps, counts[1] / max(counts[0], 1)
    return sim_time / wall, wall / steps * 1e6, ik_time[0] / steps * 1e6, qps, share


def batched_vs_raw(
    n_envs: int, actions: str, steps: int = 100, seed: int = 0, config: EnvConfig | None = None, chunk: int = 10
) -> tuple[float, float, float]:
    """(batched env, raw mj_step replay on one core) in simulated seconds per wall second, and the
    share of the batched env's wall time spent in its controller (the gaits and the IK, in the
    calling thread while the physics threads wait).

    ``n_envs`` environments of ``config`` (default: the rough training world, 60 s episodes) step
    ``steps`` policy steps (after 20 not timed) under ``actions``: ``"ppo"`` (N(0, 0.61) clipped:
    PPO's initial policy), ``"uniform"`` (U(-1, 1)) or ``"zero"``. The controls they applied are
    replayed with plain ``mj_step`` in one thread, from the same states on the same models: the
    same physics, no controller, no sensors. The two take turns, ``chunk`` policy steps each (the
    batched env's chunk, then the replay of its controls), so that a change in this shared
    machine's load falls on both alike. (An environment that falls in the window resets, and its
    settling steps count against the batched figure only; its replay goes on stepping the controls
    from the fallen state.) Where the replay is exact (one controller tick per policy step, no
    randomisation's pushes), every environment that did not reset ends the window in its replay's
    state, bit for bit (checked; a ``RuntimeError`` otherwise); elsewhere the replay approximates.
    """
    from quadctl.envs.batched import BatchedWalkVecEnv

    if config is None:
        config = EnvConfig(terrain=TerrainConfig(world="train"), episode_seconds=60.0)
    venv = BatchedWalkVecEnv(config, n_envs)
    venv.seed(seed)
    venv.reset()
    rng = np.random.default_rng(seed)
    shape = (steps + 20, n_envs, venv.config.action_dim)
    if actions == "ppo":
        acts = np.clip(rng.normal(0.0, float(np.exp(-0.5)), shape), -1, 1)
    elif actions == "uniform":
        acts = rng.uniform(-1, 1, shape)
    else:
        acts = np.zeros(shape)
    acts = acts.astype(np.float32)
    for a in acts[:20]:
        venv.step(a)
    replay = []
    for sim in venv.sims:
        d = mujoco.MjData(sim.model)
        mujoco.mj_copyData(d, sim.model, sim.data)  # the solver's warm start too: the same bits
        replay.append((sim.model, d))
    ctrls = np.empty((chunk, n_envs, venv.sims[0].data.ctrl.size))
    substeps = venv.sims[0].substeps
    in_controller = [0.0]
    controller_step = venv.controller.step

    def timed_step(*args, **kwargs):
        t = time.perf_counter()
        out = controller_step(*args, **kwargs)
        in_controller[0] += time.perf_counter() - t
        return out

    venv.controller.step = timed_step
    wall = wall_raw = 0.0
    reset = np.zeros(n_envs, dtype=bool)
    for start in range(20, steps + 20, chunk):
        block = acts[start : min(start + chunk, steps + 20)]
        t = time.perf_counter()
        for k, a in enumerate(block):
            reset |= venv.step(a)[2]
            ctrls[k] = [sim.data.ctrl for sim in venv.sims]
        wall += time.perf_counter() - t
        t = time.perf_counter()
        for k in range(len(block)):
            for i, (m, d) in enumerate(replay):
                d.ctrl[:] = ctrls[k, i]
                mujoco.mj_step(m, d, nstep=substeps)
        wall_raw += time.perf_counter() - t
    venv.close()
    exact = venv.control_ticks == 1 and venv.config.randomization is None
    for i in np.flatnonzero(~reset).tolist() if exact else []:
        live, (_, d) = venv.sims[i].data, replay[i]
        if not (np.array_equal(live.qpos, d.qpos) and np.array_equal(live.qvel, d.qvel)):
            raise RuntimeError(f"environment {i}'s replay left its trajectory: the figures compare other physics")
    batched = steps * n_envs * venv.dt_policy / wall
    raw = steps * n_envs * substeps * float(replay[0][0].opt.timestep) / wall_raw
    return batched, raw, in_controller[0] / wall


def kinematics_twins(n_envs: int = 128, steps: int = 200, seed: int = 0) -> dict[str, float]:
    """Median milliseconds per step, and in its controller, of a batched environment (rough
    training world, PPO's initial actions) and of its twin whose IK asks Pinocchio per environment
    for the leg kinematics; the two take turns step by step (which one first alternates), with
    the same seeds and actions, so that the machine's load falls on both alike. The first 20
    steps are not timed. Raises RuntimeError if their observations ever differ."""
    from quadctl.envs.batched import BatchedWalkVecEnv

    config = EnvConfig(terrain=TerrainConfig(world="train"), episode_seconds=60.0)
    twins = {"": BatchedWalkVecEnv(config, n_envs), "_pinocchio": BatchedWalkVecEnv(config, n_envs)}
    twins["_pinocchio"].controller.ik.batched_kinematics = None
    step_s = {k: [] for k in twins}
    controller_s = {k: [] for k in twins}
    for key, venv in twins.items():
        venv.seed(seed)
        venv.reset()
        controller_step = venv.controller.step

        def timed_step(*args, _step=controller_step, _key=key, **kwargs):
            t0 = time.perf_counter()
            out = _step(*args, **kwargs)
            controller_s[_key][-1] += time.perf_counter() - t0
            return out

        venv.controller.step = timed_step
    rng = np.random.default_rng(seed)
    acts = np.clip(rng.normal(0.0, float(np.exp(-0.5)), (steps + 20, n_envs, config.action_dim)), -1, 1)
    for k, a in enumerate(acts.astype(np.float32)):
        obs = {}
        for key in ("", "_pinocchio") if k % 2 else ("_pinocchio", ""):
            controller_s[key].append(0.0)
            t = time.perf_counter()
            obs[key] = twins[key].step(a)[0]
            step_s[key].append(time.perf_counter() - t)
        if not np.array_equal(obs[""], obs["_pinocchio"]):
            raise RuntimeError(f"the twins' observations differ at step {k}")
    for venv in twins.values():
        venv.close()
    out = {}
    for key in twins:
        out[f"batched_step_ms{key}"] = 1e3 * statistics.median(step_s[key][20:])
        out[f"batched_controller_ms{key}"] = 1e3 * statistics.median(controller_s[key][20:])
    out["batched_kinematics_step_gain"] = out["batched_step_ms_pinocchio"] / out["batched_step_ms"]
    return out


def terrain_speed(repeat: int, fields: int = 5) -> dict[str, float]:
    """Milliseconds to generate one field of each kind (level 3), uncached, on the rough world's
    extent and on the suite's course: the median of ``fields`` seeds, other seeds each repeat."""
    from quadctl.suite import suite_terrain
    from quadctl.terrain import KINDS, TerrainSpec, generate_terrain

    generate = generate_terrain.__wrapped__  # not the cache
    seeds = range(repeat * fields, (repeat + 1) * fields)
    out = {}
    for kind in KINDS:
        specs = {
            f"terrain_ms_{kind}": [TerrainSpec(kind=kind, level=3, seed=seed) for seed in seeds],
            f"suite_terrain_ms_{kind}": [suite_terrain(kind, 3, (seed,)).spec(seed) for seed in seeds],
        }
        for key, of_key in specs.items():
            times = []
            for spec in of_key:
                t = time.perf_counter()
                generate(spec)
                times.append(time.perf_counter() - t)
            out[key] = 1e3 * statistics.median(times)
    return out


class PPORun(NamedTuple):
    """One PPO run of :func:`ppo_speeds`: a training preset with overrides, its timed steps, and
    whether torch keeps the update's threads while collecting too."""

    preset: str
    steps: int
    fixed_threads: bool = False
    overrides: tuple[tuple[str, Any], ...] = ()


def ppo_speeds(runs: list[PPORun], rounds: int | None = None) -> list[float]:
    """PPO environment steps per second of each run (updates included), after one rollout and
    update each that are not timed; torch's threads per phase as a training run sets them
    (``quadctl.training.loop.torch_threads``), or with ``fixed_threads`` the update's threads
    throughout (the reference of ``ppo_steps_per_s_batched_fixed_threads``).

    The runs take turns: ``rounds`` rounds (default: as many as the run with the fewest rollouts
    has rollouts), each run training ``steps / rounds`` steps per round (rounded down to whole
    rollouts, at least one), the order rotating from round to round (each run in each place
    equally often when ``rounds`` is a multiple of the number of runs), so that a change in this
    shared machine's load falls on every run alike."""
    import tempfile

    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from quadctl.training import load_config
    from quadctl.training.loop import build_vec_env, new_model, ppo_callbacks, torch_threads

    configs = [load_config(run.preset).with_overrides(**dict(run.overrides)) for run in runs]
    per_rollout = [config.n_envs * config.n_steps for config in configs]
    if rounds is None:
        rounds = max(1, min(run.steps // n for run, n in zip(runs, per_rollout, strict=True)))
    trainers = []
    with tempfile.TemporaryDirectory() as tmp:
        for run, config, n in zip(runs, configs, per_rollout, strict=True):
            threads = torch_threads(config)[1]  # as train(): the model is built on the update's threads
            torch.set_num_threads(threads)
            venv = VecNormalize(build_vec_env(config), gamma=config.gamma, clip_obs=10.0)
            model = new_model(config, venv, Path(tmp))
            model.tensorboard_log = None
            callback = None if run.fixed_threads else ppo_callbacks(config)
            model.learn(n, callback=callback)
            chunk = max(1, run.steps // rounds // n) * n
            trainers.append(_Trainer(model, venv, callback, threads, chunk, model.num_timesteps))
        walls = [0.0] * len(trainers)
        for r in range(rounds):
            for k in range(len(trainers)):
                j = (k + r) % len(trainers)
                trainer = trainers[j]
                torch.set_num_threads(trainer.threads)
                t = time.perf_counter()
                trainer.model.learn(trainer.chunk, reset_num_timesteps=False, callback=trainer.callback)
                walls[j] += time.perf_counter() - t
        for trainer in trainers:
            trainer.venv.close()
    return [(t.model.num_timesteps - t.start) / wall for t, wall in zip(trainers, walls, strict=True)]


class _Trainer(NamedTuple):
    """A PPO model of :func:`ppo_speeds` between its turns."""

    model: Any
    venv: Any
    callback: Any
    threads: int
    chunk: int
    start: int


SECTIONS = ("ik", "env", "training", "suite", "terrain", "deploy")
#: The environment of the suite section: the footholds policy's training recipe.
SUITE_CONFIG = Path("training/experiments/curriculum_perceptive_z_fall_footholds.yaml")
REPO = Path(__file__).resolve().parent.parent


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--repeats", type=positive_int, default=7, help="runs per figure (the figure is their median)")
    p.add_argument("--ticks", type=positive_int, default=2000, help="IK ticks per repeat")
    p.add_argument("--seconds", type=positive_float, default=20.0, help="simulated seconds per speed repeat")
    p.add_argument("--ppo-steps", type=positive_int, default=16_384, help="timed PPO environment steps per repeat")
    p.add_argument("--sections", default=",".join(SECTIONS), help=f"comma-separated subset of {', '.join(SECTIONS)}")
    p.add_argument(
        "--deploy-policy",
        type=Path,
        default=REPO / "policies" / "deployable" / "policy",
        help="policy directory (with policy.onnx) of the deploy section",
    )
    p.add_argument(
        "--suite-config",
        type=Path,
        default=REPO / SUITE_CONFIG,
        help="training config whose environment the suite section steps",
    )
    p.add_argument(
        "--json", type=output_path, default=Path("benchmarks/results/bench.json"), help="where to write the figures"
    )
    args = p.parse_args(argv)
    sections = [x.strip() for x in args.sections.split(",") if x.strip()]
    unknown = sorted(set(sections) - set(SECTIONS))
    if unknown:
        p.error(f"unknown sections {unknown}; valid: {', '.join(SECTIONS)}")

    robot = load_robot()
    targets = gait_targets(robot, args.ticks)
    runs: dict[str, list[float]] = {}

    def record(**values: float) -> None:
        for k, v in values.items():
            runs.setdefault(k, []).append(v)

    suite_env = None
    if "suite" in sections:  # read once: every repeat steps the same environment configuration
        from quadctl.training import load_config

        suite_env = load_config(args.suite_config).env
    for r in range(args.repeats):
        if "ik" in sections:
            ik_us, err, qps, share = time_ik(robot, targets, IKConfig())
            osqp_us, _, _, _ = time_ik(robot, targets, IKConfig(closed_form=False))
            ex_us, ex_err, _, _ = time_ik(robot, targets, IKConfig(extrapolate=True))
            daqp_us, _, _, _ = time_ik(robot, targets, IKConfig(solver="daqp", closed_form=False))
            an_us = time_analytic(robot, targets)
            kin_numpy_us, kin_pin_us = time_kinematics(robot, targets)
            record(
                ik_us_per_tick=ik_us,
                ik_osqp_us_per_tick=osqp_us,
                ik_extrapolate_us_per_tick=ex_us,
                ik_qps_per_tick=qps,
                ik_backend_share=share,
                ik_daqp_us_per_tick=daqp_us,
                analytic_ik_us_per_tick=an_us,
                ik_max_err_m=err,
                ik_extrapolate_max_err_m=ex_err,
                ik_vs_analytic_ratio=ik_us / an_us,
                batched_kinematics_us=kin_numpy_us,
                pinocchio_kinematics_us=kin_pin_us,
            )
        if "env" in sections:
            baseline, raw = baseline_and_raw(robot, args.seconds)
            env, env_us, env_ik_us, env_qps, env_share = env_speed(round(args.seconds / CONTROL_DT), seed=r)
            record(
                raw_mj_sim_s_per_wall_s=raw,
                baseline_sim_s_per_wall_s=baseline,
                env_sim_s_per_wall_s=env,
                env_vs_raw_ratio=env / raw,
                env_us_per_step=env_us,
                env_ik_us_per_step=env_ik_us,
                env_ik_qps_per_step=env_qps,
                env_ik_backend_share=env_share,
                raw_us_per_policy_step=CONTROL_DT / raw * 1e6,
            )
        if "training" in sections:
            dummy, subproc, batched, batched_fixed = ppo_speeds(
                [
                    PPORun("adaptive", args.ppo_steps, overrides=(("vec_env", "dummy"),)),
                    PPORun("adaptive", args.ppo_steps, overrides=(("vec_env", "subproc"),)),
                    PPORun("adaptive_batched", args.ppo_steps * 2),
                    PPORun("adaptive_batched", args.ppo_steps * 2, fixed_threads=True),
                ]
            )
            ratios = {}
            for actions in ("ppo", "uniform", "zero"):
                ratios[actions] = batched_vs_raw(128, actions, seed=r)
            record(
                ppo_steps_per_s_dummy=dummy,
                ppo_steps_per_s_subproc=subproc,
                ppo_steps_per_s_batched=batched,
                ppo_batched_speedup=batched / dummy,
                ppo_steps_per_s_batched_fixed_threads=batched_fixed,
                ppo_rollout_threads_gain=batched / batched_fixed,
                batched_sim_s_per_wall_s=ratios["ppo"][0],
                batched_raw_sim_s_per_wall_s=ratios["ppo"][1],
                batched_vs_raw_ratio=ratios["ppo"][0] / ratios["ppo"][1],
                batched_vs_raw_ratio_uniform=ratios["uniform"][0] / ratios["uniform"][1],
                batched_vs_raw_ratio_zero=ratios["zero"][0] / ratios["zero"][1],
                batched_controller_share=ratios["ppo"][2],
            )
            record(**kinematics_twins(seed=r))
        if "suite" in sections:
            b, raw_b, _ = batched_vs_raw(128, "ppo", seed=r, config=suite_env)
            record(
                suite_batched_sim_s_per_wall_s=b,
                suite_batched_raw_sim_s_per_wall_s=raw_b,
                suite_batched_vs_raw_ratio=b / raw_b,
            )
        if "terrain" in sections:
            record(**terrain_speed(r))
        print(
            f"repeat {r + 1}/{args.repeats}: " + ", ".join(f"{k}={v[-1]:.4g}" for k, v in runs.items()),
            flush=True,
        )
    result: dict = {k: (max(v) if k.endswith("max_err_m") else statistics.median(v)) for k, v in runs.items()}
    if "deploy" in sections:  # its own medians of --repeats runs of 400 recorded steps
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from deploy_bench import deploy_figures

        deploy = deploy_figures(args.deploy_policy, args.repeats, 400)
        deploy_runs = deploy.pop("runs")
        result.update(deploy, deploy_policy=str(args.deploy_policy), deploy_runs=deploy_runs)
        print("deploy: " + ", ".join(f"{k}={v:.4g}" for k, v in deploy.items()), flush=True)
    result["repeats"] = args.repeats
    result["sections"] = sections
    result["runs"] = runs
    result["machine"] = {
        "platform": platform.platform(),
        "processor": platform.processor(),
        "cpus": os.cpu_count(),
        "mujoco": mujoco.__version__,
    }
    targets_met = {}
    checks = {
        "ik_us_per_tick <= 100": ("ik_us_per_tick", lambda v: v <= 100),
        "ik_max_err_m <= 1e-4": ("ik_max_err_m", lambda v: v <= 1e-4),
        "env_sim_s_per_wall_s >= 30": ("env_sim_s_per_wall_s", lambda v: v >= 30),
        "env_vs_raw_ratio >= 0.5": ("env_vs_raw_ratio", lambda v: v >= 0.5),
        "ppo_batched_speedup >= 2.5": ("ppo_batched_speedup", lambda v: v >= 2.5),
        "batched_vs_raw_ratio >= 1.4": ("batched_vs_raw_ratio", lambda v: v >= 1.4),
    }
    for name, (key, ok) in checks.items():
        if key in result:
            targets_met[name] = bool(ok(result[key]))
    result["targets_met"] = targets_met
    write_json_atomic(args.json, result)
    print(json.dumps({k: v for k, v in result.items() if k != "runs"}, indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
