"""Gymnasium environments: API conformance, observation layout, reward, determinism, safety."""

from __future__ import annotations

import dataclasses
import os

import gymnasium as gym
import numpy as np
import pytest
from conftest import FailingBackend
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from quadctl.envs import PARAM_DELTA_SCALES, AdaptiveGaitEnv, ResidualWalkEnv
from quadctl.errors import ConfigError, UnknownNameError
from quadctl.gait import PARAM_NAMES, GaitParams, GaitRanges
from quadctl.sim import quat_to_rpy


@pytest.fixture(scope="module")
def adaptive():
    env = AdaptiveGaitEnv(terrain_seeds=[7, 8])
    yield env
    env.close()


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("cls", [AdaptiveGaitEnv, ResidualWalkEnv])
def test_gymnasium_and_sb3_env_checkers_pass(cls):
    env = cls(terrain_seeds=[3])
    check_env(env, skip_render_check=True)
    sb3_check_env(cls(terrain_seeds=[3]), warn=False)
    env.close()


def test_spaces_match_the_specification():
    a, r = AdaptiveGaitEnv(terrain_seeds=[1]), ResidualWalkEnv(terrain_seeds=[1])
    assert a.action_space.shape == (16,) and r.action_space.shape == (12,)
    assert a.observation_space.shape == (69,) and r.observation_space.shape == (65,)
    assert np.all(a.action_space.low == -1) and np.all(a.action_space.high == 1)
    local = AdaptiveGaitEnv(terrain_seeds=[1], observation="local")
    assert local.observation_space.shape == (67,)


def test_observation_slices_hold_the_simulator_state(adaptive):
    obs, _ = adaptive.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        obs, *_ = adaptive.step(rng.uniform(-1, 1, 16))
    sim = adaptive.sim
    d = sim.data
    trunk = sim.trunk_id
    np.testing.assert_allclose(obs[0:3], d.xpos[trunk], atol=1e-9)
    np.testing.assert_allclose(obs[3:7], d.qpos[3:7] / np.linalg.norm(d.qpos[3:7]), atol=1e-9)
    assert np.linalg.norm(obs[3:7]) == pytest.approx(1.0)
    np.testing.assert_allclose(obs[7:10], d.qvel[0:3], atol=1e-9)  # free joint: world linear velocity
    np.testing.assert_allclose(obs[10:13], d.qvel[3:6], atol=1e-9)  # free joint: body angular velocity
    np.testing.assert_allclose(obs[13:25], d.qpos[7:19], atol=1e-12)
    np.testing.assert_allclose(obs[25:37], d.qvel[6:18], atol=1e-12)
    sites = [sim.model.site(f"{leg}_foot").id for leg in ("FL", "FR", "RL", "RR")]
    np.testing.assert_allclose(obs[37:49], d.site_xpos[sites].ravel(), atol=1e-12)
    assert set(np.unique(obs[61:65])) <= {0.0, 1.0}
    ranges = GaitRanges()
    params = adaptive.controller.params.as_array()
    expected = 2 * (params - ranges.lows()) / (ranges.highs() - ranges.lows()) - 1
    np.testing.assert_allclose(obs[65:69], expected, atol=1e-12)
    assert np.all(np.abs(obs[65:69]) <= 1.0)


def test_foot_velocities_match_finite_differences(adaptive):
    adaptive.reset(seed=1)
    prev, *_ = adaptive.step(np.zeros(16))
    sim = adaptive.sim
    sim.step(1)
    r = sim.read()
    now_pos = r.foot_pos.ravel()
    before = prev[37:49]
    # One physics step after the observation: compare the velocity with the displacement.
    np.testing.assert_allclose(r.foot_vel.ravel(), (now_pos - before) / sim.dt_physics, atol=0.05)


def test_reward_equals_the_sum_of_its_terms(adaptive):
    adaptive.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(50):
        _, reward, terminated, truncated, info = adaptive.step(rng.uniform(-1, 1, 16))
        terms = {k: v for k, v in info.items() if k.startswith("reward/")}
        assert set(terms) == {
            "reward/forward",
            "reward/lateral",
            "reward/contact",
            "reward/stability",
            "reward/alive",
            "reward/fall",
        }
        assert reward == pytest.approx(sum(terms.values()), rel=1e-12, abs=1e-12)
        if terminated or truncated:
            adaptive.reset()


def test_reference_reward_terms(adaptive):
    adaptive.reset(seed=2)
    x_before = adaptive.sim.read().body_pos[0]
    _, _, _, _, info = adaptive.step(np.zeros(16))
    r = adaptive.sim.read()
    vx = (r.body_pos[0] - x_before) / adaptive.dt_policy
    assert info["reward/forward"] == pytest.approx(2000.0 * vx)
    assert info["reward/lateral"] == pytest.approx(-2.0 * abs(r.body_linvel[1]))
    rpy = np.degrees(quat_to_rpy(r.body_quat))
    assert info["reward/stability"] == pytest.approx(-2.0 * float(rpy @ rpy))
    assert info["reward/fall"] == 0.0


def test_reference_contact_term_counts_the_legs_whose_contact_matches_their_phase():
    """+0.2 per leg in contact exactly when its gait phase is stance, -0.5 per other leg, by the
    swing flags of the step's last controller tick (caught on the way out of the controller)."""
    env = AdaptiveGaitEnv(terrain_seeds=[7])
    env.reset(seed=2)
    controller_step = env.controller.step
    last = []

    def spy(*args, **kwargs):
        out = controller_step(*args, **kwargs)
        last.append(out.swing.copy())
        return out

    env.controller.step = spy
    seen = set()
    for _ in range(60):
        _, _, terminated, _, info = env.step(np.zeros(16))
        assert not terminated
        contact = env.sim.read().foot_contact == 1.0
        k = int((contact != last[-1]).sum())
        seen.add(k)
        assert info["reward/contact"] == pytest.approx(0.2 * k - 0.5 * (4 - k))
    env.close()
    assert len(seen) >= 2  # the walk had steps with and without mismatched legs


def test_robust_reward_caps_speed_and_penalises_the_fall():
    env = AdaptiveGaitEnv(terrain_seeds=[3], reward="robust", reward_weights={"forward_cap": 0.05})
    env.reset(seed=0)
    forwards = []
    for _ in range(100):
        x_before = env.sim.read().body_pos[0]
        _, reward, terminated, _, info = env.step(np.zeros(16, dtype=np.float32))
        vx = (env.sim.read().body_pos[0] - x_before) / env.dt_policy
        assert info["reward/forward"] == pytest.approx(2000.0 * min(vx, 0.05))
        forwards.append(info["reward/forward"])
        assert info["reward/fall"] == 0.0 and not terminated
    assert max(forwards) == pytest.approx(2000.0 * 0.05)  # the baseline walks faster than 5 cm/s
    # Tip the trunk past the tilt limit: the step that ends the episode carries the penalty.
    sim = env.sim
    sim.data.qpos[3:7] = (np.cos(0.6), np.sin(0.6), 0.0, 0.0)  # 69 deg of roll
    sim.data.qvel[:] = 0.0
    _, reward, terminated, truncated, info = env.step(np.zeros(16, dtype=np.float32))
    assert terminated and not truncated
    assert info["reward/fall"] == -50_000.0
    assert reward == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward/")))


def test_same_seed_gives_identical_1000_step_trajectory():
    def rollout(seed=123):
        env = AdaptiveGaitEnv(terrain_seeds=[1, 2, 3])
        obs, _ = env.reset(seed=seed, options={"randomize": True})
        rng = np.random.default_rng(5)
        out = [obs]
        for _ in range(1000):
            obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 16))
            out.append(np.append(obs, reward))
            if terminated or truncated:
                obs, _ = env.reset()
        return np.concatenate(out)

    first = rollout()
    np.testing.assert_array_equal(first, rollout())
    # ... and the seed is what fixes it: another seed starts elsewhere
    assert not np.array_equal(first, rollout(124))


@pytest.mark.parametrize(
    ("action", "match"),
    [
        (np.full(16, np.nan), "NaN or infinite"),
        (np.r_[np.zeros(15), np.inf], r"indices \[15\]"),
        (np.zeros(12), r"shape \(12,\); expected \(16,\)"),
        ("go", "cannot be read"),
    ],
)
def test_bad_actions_raise_value_error(adaptive, action, match):
    adaptive.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        adaptive.step(action)


def test_out_of_range_actions_are_clipped(adaptive):
    adaptive.reset(seed=0)
    before = adaptive.controller.params.as_array()
    adaptive.step(np.full(16, 50.0))
    after = adaptive.controller.params.as_array()
    scales = np.array([PARAM_DELTA_SCALES[n] for n in PARAM_NAMES])
    np.testing.assert_allclose(after, np.minimum(before + scales, GaitRanges().highs()))
    np.testing.assert_allclose(adaptive.controller.residuals, np.full((4, 3), adaptive.residual_scale))


def test_forced_divergence_ends_the_episode_cleanly(adaptive):
    obs0, _ = adaptive.reset(seed=0)
    adaptive.sim.data.qvel[:] = 1e12
    obs, reward, terminated, truncated, info = adaptive.step(np.zeros(16))
    assert terminated and not truncated
    assert info["diverged"] is True and info["divergences"] >= 1
    assert np.isfinite(obs).all() and np.isfinite(reward)
    obs, _ = adaptive.reset(seed=0)  # and the environment recovers
    np.testing.assert_array_equal(obs, obs0)


def test_time_limit_is_truncation_not_termination():
    env = AdaptiveGaitEnv(terrain_world="flat", episode_seconds=1.0)
    env.reset(seed=0)
    steps = 0
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(np.zeros(16))
        steps += 1
        assert not terminated
        if truncated:
            break
    assert truncated and steps == 50
    assert info["time"] == pytest.approx(env.config.settle_steps * env.sim.dt_physics + 1.0)


def test_tipping_over_terminates():
    env = AdaptiveGaitEnv(terrain_world="flat")
    env.reset(seed=0)
    qpos = env.sim.data.qpos
    qpos[3:7] = [np.cos(0.6), np.sin(0.6), 0.0, 0.0]  # roll 69 deg
    qpos[2] += 0.1
    _, _, terminated, truncated, _ = env.step(np.zeros(16))
    assert terminated and not truncated


def test_ik_failures_hold_targets_and_are_counted():
    env = AdaptiveGaitEnv(terrain_seeds=[1])
    env.reset(seed=0)
    targets = env.sim.data.ctrl.copy()
    ik = env.controller.ik
    ik.config = dataclasses.replace(ik.config, closed_form=False)  # every QP reaches the backend
    ik.backend = FailingBackend()
    env.controller.ik.reset()
    _, _, _, _, info = env.step(np.zeros(16))
    assert info["ik_failures"] == 1
    np.testing.assert_array_equal(env.sim.data.ctrl, targets)


def test_residual_env_keeps_gait_parameters_fixed():
    params = GaitParams(step_length=0.05)
    env = ResidualWalkEnv(terrain_seeds=[1], gait=params)
    env.reset(seed=0)
    for _ in range(10):
        env.step(np.ones(12))
    assert env.controller.params == params


def test_terrain_pool_and_selection():
    env = AdaptiveGaitEnv(terrain_seeds=[11, 12, 13])
    seen = set()
    for i in range(12):
        env.reset(seed=i)
        seen.add(env.current_terrain_seed)
    assert seen == {11, 12, 13}
    env.reset(options={"terrain_seed": 99})
    assert env.current_terrain_seed == 99
    with pytest.raises(ConfigError, match="terrain_seed"):
        AdaptiveGaitEnv(terrain_world="flat").reset(options={"terrain_seed": 3})


def test_a_requested_terrain_starts_the_same_whatever_the_pool():
    starts = []
    for pool in ([5], [5, 6, 7, 8]):
        env = AdaptiveGaitEnv(terrain_seeds=pool, randomize=True)
        env.reset(seed=42, options={"terrain_seed": 5})
        starts.append(env.sim.data.qpos[:7].copy())
    np.testing.assert_array_equal(starts[0], starts[1])
    assert abs(starts[0][0]) > 1e-6  # the start was perturbed


def test_rates_and_per_physics_step_mode():
    env = AdaptiveGaitEnv(terrain_world="flat", policy_dt=0.002, control_dt=0.002)
    assert env.dt_policy == pytest.approx(0.002) and env.sim.substeps == 1
    env.reset(seed=0)
    env.step(np.zeros(16))
    with pytest.raises(ConfigError, match="policy_dt"):
        AdaptiveGaitEnv(terrain_world="flat", policy_dt=0.03, control_dt=0.02)


def test_argument_errors():
    with pytest.raises(UnknownNameError, match="reference, balanced"):
        AdaptiveGaitEnv(reward="fast")
    with pytest.raises(ConfigError, match=r"TerrainConfig\.seeds.*empty when a world file is used"):
        AdaptiveGaitEnv(terrain_world="flat", terrain_seeds=[1])
    with pytest.raises(UnknownNameError, match="reward weight"):
        AdaptiveGaitEnv(reward_weights={"speed": 1.0})


def test_registered_ids_make_environments():
    import quadctl.envs  # noqa: F401  (registers)

    env = gym.make("quadctl/AdaptiveGait-v0", terrain_seeds=[2])
    obs, _ = env.reset(seed=0)
    assert obs.shape == (69,)
    env.close()
    env = gym.make("quadctl/ResidualWalk-v0", terrain_seeds=[2])
    assert env.reset(seed=0)[0].shape == (65,)
    env.close()


@pytest.mark.skipif(os.environ.get("MUJOCO_GL") not in ("osmesa", "egl"), reason="needs MUJOCO_GL=osmesa or egl")
def test_rgb_array_rendering_headless():
    env = gym.make("quadctl/AdaptiveGait-v0", terrain_seeds=[2], render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    env.close()


def test_reward_weights_are_validated():
    from quadctl.envs.rewards import RewardWeights

    with pytest.raises(ConfigError, match="forward_cap"):
        RewardWeights(forward_cap=0.0)
    with pytest.raises(ConfigError, match="fall"):
        RewardWeights(fall=float("nan"))
    with pytest.raises(ConfigError, match="forward_cap"):
        AdaptiveGaitEnv(terrain_seeds=[3], reward="robust", reward_weights={"forward_cap": -1.0})
