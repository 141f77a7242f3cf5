"""Environments on other robots (EnvConfig.robot): quadctl's numbers scaled by dynamic similarity
(quadctl.envs.scaling), levels relative to the robot's hip height, the batched environment and the
deploy runner the same as the single environment."""

from __future__ import annotations

import numpy as np
import pytest

from quadctl.envs import EnvConfig, QuadrupedWalkEnv, make_env, robot_scaling
from quadctl.envs.batched import BatchedWalkVecEnv
from quadctl.envs.config import TerrainConfig
from quadctl.envs.scaling import PARAM_DELTA_SCALES, START_OFFSET
from quadctl.errors import ConfigError, UnknownNameError
from quadctl.gait import GaitRanges
from quadctl.robot import load_robot
from quadctl.robots import RobotDataMissingError


def _go1():
    try:
        return load_robot("go1")
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")


def test_quadctls_own_robot_keeps_every_number_bitwise(robot):
    config = EnvConfig(reward="robust")
    s = robot_scaling(config, robot)
    assert s.ranges == GaitRanges()
    assert s.delta_scales == PARAM_DELTA_SCALES
    assert s.residual_scale == config.residual_scale and s.start_offset == START_OFFSET
    assert s.weights == config.weights and s.hip_height == 0.17


def test_another_robot_scales_by_dynamic_similarity():
    go1 = _go1()
    config = EnvConfig(robot="go1", reward="robust")
    s, k = robot_scaling(config, go1), go1.scale
    assert s.delta_scales["step_length"] == pytest.approx(PARAM_DELTA_SCALES["step_length"] * k.reach)
    assert s.delta_scales["cycle_time"] == pytest.approx(PARAM_DELTA_SCALES["cycle_time"] * k.time)
    assert s.weights.forward_cap == pytest.approx(config.weights.forward_cap * k.speed)
    assert s.weights.forward * k.speed == pytest.approx(config.weights.forward)
    assert s.hip_height == go1.nominal_hip_height
    assert config.hip_height == pytest.approx(go1.nominal_hip_height)


def test_go1_environment_walks_on_terrain_scaled_to_its_hip_height():
    _go1()
    config = EnvConfig(robot="go1", terrain=TerrainConfig(world=None, level=3, seeds=(20_000,)), episode_seconds=3.0)
    env = make_env(config)
    assert env.robot.spec.name == "go1"
    env.reset(seed=0)
    spec = env.terrain.spec
    assert spec.hip_height == pytest.approx(env.robot.nominal_hip_height)
    assert spec.bump_height == pytest.approx(config.terrain.spec(0).bump_height * env.robot.scale.height)
    x0 = env.sim.read().body_pos[0]
    for _ in range(100):
        _, _, terminated, _, info = env.step(np.zeros(16))
        assert not terminated and not info["diverged"]
    assert env.sim.read().body_pos[0] - x0 > 0.2  # the scaled default gait walks forward
    env.close()


@pytest.mark.parametrize("world", ["flat", "train"])
def test_named_worlds_are_built_for_another_robot(world):
    """quadctl's world files include its own robot.xml: for Go1 an environment on a named world
    gets it built for Go1 (flat ground, or the training terrain at Go1's scale)."""
    _go1()
    env = make_env(EnvConfig(robot="go1").for_trials(1.0, world=world))
    env.reset(seed=0)
    heights = env.sim.heightfield
    if world == "flat":
        assert heights is None or float(np.ptp(heights.heights)) == 0.0
    else:
        assert heights is not None and float(np.ptp(heights.heights)) > 0.0
    for _ in range(20):
        _, _, terminated, _, _ = env.step(np.zeros(16))
        assert not terminated
    env.close()


def test_robot_by_keyword_and_a_mismatched_robot_are_handled(robot):
    _go1()
    env = QuadrupedWalkEnv(robot="go1", terrain_seeds=[0], episode_seconds=1.0)
    assert env.config.robot == "go1" and env.robot.spec.name == "go1"
    env.close()
    with pytest.raises(ConfigError, match="robot"):
        make_env(EnvConfig(robot="go1"), robot=robot)  # quadctl's robot for a Go1 configuration
    with pytest.raises(UnknownNameError, match="robot"):
        EnvConfig(robot="spot")


def test_go1_batched_members_equal_single_environments():
    """The batched environment on Go1 (its own joint and foot names, scaled numbers) steps each
    member bitwise as a single environment."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    go1 = _go1()
    config = EnvConfig(robot="go1", terrain=TerrainConfig(world=None, level=2, seeds=(3, 4)), episode_seconds=2.0)
    batched = BatchedWalkVecEnv(config, 2, n_threads=2, robot=go1)
    single = DummyVecEnv([lambda: make_env(config, robot=go1) for _ in range(2)])
    for venv in (batched, single):
        venv.seed(7)
    np.testing.assert_array_equal(batched.reset(), single.reset())
    rng = np.random.default_rng(0)
    for _ in range(40):
        actions = rng.uniform(-1, 1, (2, 16)).astype(np.float32)
        ob, rb, db, _ = batched.step(actions)
        os_, rs, ds, _ = single.step(actions)
        np.testing.assert_array_equal(ob, os_)
        np.testing.assert_array_equal(rb, rs)
        np.testing.assert_array_equal(db, ds)
    batched.close()


def test_shipped_go1_policy_outwalks_its_tuned_gait_on_held_out_bumps():
    """policies/go1_adaptive on two held-out terrains (the README's 20-trial table measures it in
    full): no fall, and farther than Go1's tuned fixed gait on the same trials."""
    _go1()
    from conftest import REPO_ROOT

    from quadctl.evaluation import run_trial, zero_policy
    from quadctl.gait import load_gait
    from quadctl.training import load_policy

    trained = load_policy(REPO_ROOT / "policies" / "go1_adaptive")
    seeds = (20_000, 20_001)
    policy_env = make_env(trained.env.for_trials(8.0, seeds=seeds))
    tuned = trained.env.replace(
        gait=load_gait(REPO_ROOT / "gaits" / "search" / "go1" / "bumps_L4.yaml"), action="residual"
    )
    gait_env = make_env(tuned.for_trials(8.0, seeds=seeds))
    for i, s in enumerate(seeds):
        learned = run_trial(policy_env, trained.policy, seconds=8.0, seed=i, terrain_seed=s)
        fixed = run_trial(gait_env, zero_policy(gait_env), seconds=8.0, seed=i, terrain_seed=s)
        assert not learned.fell and not fixed.fell
        assert learned.distance > 1.1 * fixed.distance, (learned.distance, fixed.distance)
    policy_env.close()
    gait_env.close()
