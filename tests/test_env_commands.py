"""Velocity commands, the robot-measurable observation and domain randomisation in the walking
environments (quadctl.envs.command_sampling, quadctl.envs.randomization, CommandWalkEnv)."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from quadctl.commands import CommandError, CommandRanges
from quadctl.envs import make_env
from quadctl.envs.command_sampling import CommandSampling, CommandSchedule
from quadctl.envs.command_walk import CommandWalkEnv
from quadctl.envs.config import EnvConfig
from quadctl.envs.randomization import PERTURBATIONS, Randomization
from quadctl.errors import ActionError, ConfigError

#: A small command world: level-1 bumps, one seed, so a reset is quick.
SMALL = replace(
    CommandWalkEnv.default_config,
    terrain=replace(CommandWalkEnv.default_config.terrain, seeds=(0,), level=1),
    episode_seconds=4.0,
)


def test_command_walk_layout_is_proprio_plus_command_plus_params():
    env = make_env(SMALL)
    obs, info = env.reset(seed=0, options={"command": (0.3, 0.0, 0.2)})
    assert obs.shape == (44,) and env.observation_space.shape == (44,)
    assert info["command"] == (0.3, 0.0, 0.2)
    # the command sits after the 37 proprioceptive entries, in physical units
    np.testing.assert_allclose(obs[37:40], [0.3, 0.0, 0.2])
    assert env.action_space.shape == (16,)
    env.close()


def test_fixed_command_holds_for_the_episode_and_drawn_commands_resample():
    env = make_env(replace(SMALL, commands=replace(SMALL.commands, resample_seconds=0.5)))
    env.reset(seed=1, options={"command": (0.4, 0.0, 0.0)})
    zero = np.zeros(16)
    seen = set()
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(zero)
        seen.add(info["command"])
        if terminated or truncated:
            break
    assert seen == {(0.4, 0.0, 0.0)}
    env.reset(seed=1)
    seen = set()
    for _ in range(100):  # 2 s of 0.5 s mean intervals: resampled several times
        _, _, terminated, truncated, info = env.step(zero)
        seen.add(info["command"])
        if terminated or truncated:
            break
    assert len(seen) >= 2
    env.close()


def test_command_option_is_checked_against_the_ranges():
    env = make_env(SMALL)
    with pytest.raises(CommandError, match="vx"):
        env.reset(seed=0, options={"command": (5.0, 0.0, 0.0)})
    with pytest.raises(ConfigError, match="three numbers"):
        env.reset(seed=0, options={"command": (0.1, 0.0)})
    with pytest.raises(CommandError, match="yaw_rate"):
        env.reset(seed=0, options={"command": (0.1, 0.0, float("nan"))})
    env.close()


def test_tracking_reward_prefers_following_the_command():
    """Each step's velocity-tracking term is the weight times exp(-|v_cmd - v_body|^2 / sigma) of
    the trunk's body-frame velocity (read from MuJoCo here, not from the environment's sensors), and
    a walk that carries out its command scores more under it than it would under the opposite one."""
    for vx in (0.3, -0.3):
        env = make_env(SMALL)
        env.reset(seed=2, options={"command": (vx, 0.0, 0.0)})
        sim, w = env.unwrapped.sim, env.unwrapped.weights
        velocity = np.zeros(6)
        got, own, opposite = [], [], []
        for _ in range(100):
            _, _, terminated, truncated, info = env.step(np.zeros(16))
            mujoco.mj_objectVelocity(sim.model, sim.data, mujoco.mjtObj.mjOBJ_BODY, sim.trunk_id, velocity, 1)
            v = velocity[3:6]
            got.append(info["reward/tracking_lin"])
            own.append(w.tracking_lin * np.exp(-((vx - v[0]) ** 2 + v[1] ** 2) / w.tracking_sigma))
            opposite.append(w.tracking_lin * np.exp(-((-vx - v[0]) ** 2 + v[1] ** 2) / w.tracking_sigma))
            if terminated or truncated:
                break
        x = env.unwrapped.sim.data.qpos[0]
        env.close()
        assert len(got) == 100  # no fall
        np.testing.assert_allclose(got, own, rtol=1e-9, atol=1e-12)
        assert x * np.sign(vx) > 0.2  # the command moved the robot its own way
        # after the command ramp, the walk that follows its command earns most of the term
        assert np.mean(got[50:]) > 0.5 * w.tracking_lin > np.mean(opposite[50:])


def test_commands_need_the_proprio_observation():
    with pytest.raises(ConfigError, match="proprio"):
        EnvConfig(commands=CommandSampling(), observation="reference")
    with pytest.raises(ConfigError, match="resample_seconds"):
        CommandSampling(resample_seconds=-1.0)
    with pytest.raises(ConfigError, match="zero_probability"):
        CommandSampling(zero_probability=(0.1, 0.2))
    with pytest.raises(ConfigError, match="stand_probability"):
        CommandSampling(stand_probability=1.5)


def test_command_schedule_draws_zero_components_with_their_probability():
    sampling = CommandSampling(ranges=CommandRanges(), zero_probability=(0.0, 1.0, 0.5))
    rng = np.random.default_rng(0)
    draws = np.array([tuple(sampling.draw(rng)) for _ in range(2000)])
    assert np.all(draws[:, 0] != 0.0) and np.all(draws[:, 1] == 0.0)
    assert 0.45 < np.mean(draws[:, 2] == 0.0) < 0.55
    schedule = CommandSchedule(sampling)
    schedule.reset(rng, {}, 0.0)
    assert not schedule.fixed


def test_stand_probability_draws_the_zero_command_and_leaves_old_configs_unchanged():
    standing = CommandSampling(zero_probability=(0.0, 0.0, 0.0), stand_probability=0.3)
    rng = np.random.default_rng(1)
    draws = np.array([tuple(standing.draw(rng)) for _ in range(4000)])
    all_zero = np.all(draws == 0.0, axis=1)
    assert 0.27 < np.mean(all_zero) < 0.33
    assert np.all(np.all(draws[~all_zero] != 0.0, axis=1))
    # stand_probability 0 draws no extra random number: the sequence is the one configurations
    # written before the field existed (the shipped policies' env.json) were trained on.
    sampling, rng, replay = CommandSampling(), np.random.default_rng(2), np.random.default_rng(2)
    r = sampling.ranges
    for _ in range(50):
        u = replay.uniform((r.vx[0], r.vy[0], r.yaw_rate[0]), (r.vx[1], r.vy[1], r.yaw_rate[1]))
        zero = replay.random(3) < np.array(sampling.zero_probability)
        assert tuple(sampling.draw(rng)) == tuple(0.0 if z else float(v) for v, z in zip(u, zero, strict=True))
    assert CommandSampling.from_dict(standing.to_dict()) == standing


def test_config_round_trip_keeps_commands_and_randomisation():
    config = replace(SMALL, randomization=Randomization(friction=(0.5, 1.2), latency_steps=(0, 2), obs_noise=1.0))
    again = EnvConfig.from_dict(config.to_dict())
    assert again == config


@pytest.mark.parametrize(
    "field, value",
    [
        ("friction", (1.2, 0.5)),
        ("friction", (0.0, 1.0)),
        ("latency_steps", (0, 1.5)),
        ("push_interval", 0.0),
        ("com_offset", 1.0),
    ],
)
def test_bad_randomisation_ranges_are_refused_with_the_field_named(field, value):
    with pytest.raises(ConfigError, match=field):
        Randomization(**{field: value})


def test_observation_noise_needs_the_proprio_layout():
    with pytest.raises(ConfigError, match="obs_noise"):
        EnvConfig(randomization=Randomization(obs_noise=1.0))


def _episode_model_values(env):
    m = env.unwrapped.sim.model
    p = env.unwrapped.perturbed
    return (
        m.geom_friction[p._feet, 0].copy(),
        float(m.body_mass[p._trunk]),
        m.actuator_gainprm[p._act, 0].copy(),
        m.actuator_forcerange[p._act].copy(),
    )


def test_randomisation_writes_each_episode_into_the_model_and_restores_from_nominal():
    config = replace(
        SMALL,
        randomization=Randomization(
            friction=(0.5, 1.5), trunk_mass=(0.0, 0.3), servo_gain=(0.8, 1.2), torque_limit=(0.8, 1.2)
        ),
    )
    env = make_env(config)
    p = env.unwrapped.perturbed
    nominal = (p._nominal["friction"], p._nominal["mass"][p._trunk], p._nominal["kp"], p._nominal["forcerange"])
    env.reset(seed=3)
    d = p.draw
    friction, trunk, kp, force = _episode_model_values(env)
    np.testing.assert_allclose(friction, nominal[0] * d.friction)
    assert trunk == pytest.approx(nominal[1] * d.link_mass * (1 + d.trunk_mass))
    np.testing.assert_allclose(kp, nominal[2] * d.servo_gain)
    np.testing.assert_allclose(force, nominal[3] * d.torque_limit)
    # a second episode scales the nominal values, not the first episode's
    env.reset(seed=4)
    d2 = p.draw
    assert d2.friction != d.friction
    np.testing.assert_allclose(_episode_model_values(env)[0], nominal[0] * d2.friction)
    env.close()


def test_latency_delays_the_action_by_its_steps():
    config = replace(SMALL, randomization=Randomization(latency_steps=(2, 2)))
    env = make_env(config)
    env.reset(seed=0)
    p = env.unwrapped.perturbed
    a, b, c = ((np.full(4, v), np.full(12, v)) for v in (0.1, 0.2, 0.3))
    # two zero actions (the environment's split of a zero action) queued at the start
    for given in (a, b):
        assert all(np.all(np.asarray(part) == 0) for part in p.delayed(given))
    assert p.delayed(c) is a
    env.close()


def test_lateral_push_kicks_the_trunk_sideways_at_its_interval():
    config = replace(
        SMALL,
        randomization=Randomization(push_interval=0.5, push_speed=(0.5, 0.5), push_lateral=True),
    )
    env = make_env(config)
    env.reset(seed=0, options={"command": (0.0, 0.0, 0.0)})
    sim = env.unwrapped.sim
    lateral_speeds = []
    for _ in range(30):
        env.step(np.zeros(16))
        lateral = sim.data.xmat[sim.trunk_id].reshape(3, 3)[:, 1]
        lateral_speeds.append(abs(float(np.dot(sim.data.qvel[0:3], lateral))))
    # standing still, the trunk's lateral speed jumps when pushed (every 0.5 s = 25 steps)
    assert max(lateral_speeds) > 0.2
    env.close()


def test_perturbation_set_names_each_condition_and_all_together():
    assert "nominal" in PERTURBATIONS and "all together" in PERTURBATIONS
    together = PERTURBATIONS["all together"]
    for name, r in PERTURBATIONS.items():
        if name in ("nominal", "all together"):
            continue
        changed = [
            f
            for f in ("friction", "trunk_mass", "servo_gain", "latency_steps", "push_interval")
            if getattr(r, f) != getattr(Randomization(), f)
        ]
        assert len(changed) == 1, name
        assert getattr(together, changed[0]) == getattr(r, changed[0])


def test_hardest_is_the_hard_corner_of_the_ranges_and_stays_inside_them():
    box = Randomization(
        friction=(0.35, 1.25),
        link_mass=(0.9, 1.1),
        trunk_mass=(0.0, 0.25),
        com_offset=0.02,
        servo_gain=(0.75, 1.15),
        torque_limit=(0.85, 1.1),
        latency_steps=(0, 2),
        obs_noise=1.0,
        push_interval=3.5,
        push_speed=(0.0, 0.45),
    )
    corner = box.hardest()
    assert corner == replace(  # CoM shift, noise and push timing as configured
        box,
        friction=(0.35, 0.35),
        link_mass=(1.1, 1.1),
        trunk_mass=(0.25, 0.25),
        servo_gain=(0.75, 0.75),
        torque_limit=(0.85, 0.85),
        latency_steps=(2, 2),
        push_speed=(0.45, 0.45),
    )
    assert corner.hardest() == corner and Randomization().hardest() == Randomization()
    # Inside the training box, unlike the test conditions (friction x0.3, kp x0.7, trunk +30 %).
    everything = PERTURBATIONS["all together"]
    assert corner.friction[0] > everything.friction[0] and corner.servo_gain[0] > everything.servo_gain[0]
    assert corner.trunk_mass[0] < everything.trunk_mass[0]


def test_step_before_reset_is_a_typed_error():
    env = make_env(SMALL)
    with pytest.raises(ActionError, match="reset"):
        env.step(np.zeros(16))
    env.close()


def test_set_command_fixes_the_command_and_returns_the_observation_with_it():
    env = make_env(SMALL)
    env.reset(seed=0)
    obs = env.unwrapped.set_command(0.2, -0.1, 0.5)
    np.testing.assert_allclose(obs[37:40], [0.2, -0.1, 0.5])
    assert env.unwrapped.commands.fixed  # the schedule no longer resamples
    for _ in range(10):
        _, _, _, _, info = env.step(np.zeros(16))
        assert info["command"] == (0.2, -0.1, 0.5)
    with pytest.raises(CommandError, match="vy"):
        env.unwrapped.set_command(0.2, 2.0, 0.0)
    assert env.unwrapped.commands.command == (0.2, -0.1, 0.5)  # unchanged by the refused one
    env.close()


def test_set_command_needs_an_environment_with_commands():
    env = make_env(EnvConfig(terrain=replace(SMALL.terrain, seeds=(0,))))
    env.reset(seed=0)
    with pytest.raises(ConfigError, match="commands"):
        env.unwrapped.set_command(0.1, 0.0, 0.0)
    env.close()


def _follow_path_example():
    from conftest import load_script

    return load_script("examples/follow_path.py")


def test_figure_eight_leaves_the_origin_along_x_and_the_follower_steers_back_to_it():
    fp = _follow_path_example()
    path = fp.figure_eight(2.5)
    np.testing.assert_allclose(path.points[0], [0.0, 0.0], atol=1e-9)
    assert abs(path.heading[0]) < 1e-2
    # a lemniscate of Bernoulli of half-width a: length about 5.244 a, largest curvature 3 / a
    assert path.length == pytest.approx(5.244 * 2.5, rel=1e-3)
    assert np.abs(path.curvature).max() == pytest.approx(3 / 2.5, rel=2e-2)
    follower = fp.PathFollower(path, CommandRanges(), speed=0.5, lookahead=0.4, heading_gain=1.5)
    # on the path, heading along it: straight ahead at the speed
    vx, vy, _ = follower.command(np.array([0.0, 0.0]), 0.0)
    assert vx == pytest.approx(0.5, abs=0.02) and abs(vy) < 0.02
    # 0.2 m to the right of the path (y < 0), heading along it: a sideways step to the left
    vx, vy, _wz = follower.command(np.array([0.05, -0.2]), 0.0)
    assert vy > 0.1
    assert follower.cross_track(np.array([0.05, -0.2])) == pytest.approx(0.2, abs=0.01)


def test_stand_still_penalises_the_joints_distance_from_the_standing_pose_under_the_zero_command():
    env = make_env(SMALL.replace(reward_weights={"stand_still": -0.5}))
    rng = np.random.default_rng(3)
    seen = {}
    for command in ((0.0, 0.0, 0.0), (0.3, 0.0, 0.0), (0.0, 0.0, 0.5)):
        env.reset(seed=1, options={"command": command})
        for _ in range(20):
            _, reward, _, _, info = env.step(rng.uniform(-1, 1, 16))
            q = env.unwrapped.sim.read().q
            expected = -0.5 * float(np.abs(q - env.unwrapped.robot.q_standing).sum()) if not any(command) else 0.0
            assert info["reward/stand_still"] == pytest.approx(expected, rel=1e-12, abs=0.0)
            assert reward == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward/")), rel=1e-12)
        seen[command] = info["reward/stand_still"]
    assert seen[(0.0, 0.0, 0.0)] < -0.01  # random actions move the joints off the standing pose
    env.close()


def test_stand_speed_penalises_the_trunks_horizontal_speed_under_the_zero_command_only():
    env = make_env(SMALL.replace(reward_weights={"stand_speed": -2.0}))
    rng = np.random.default_rng(4)
    seen = {}
    for command in ((0.0, 0.0, 0.0), (0.3, 0.0, 0.0), (0.0, 0.0, 0.5)):
        env.reset(seed=2, options={"command": command})
        for _ in range(20):
            _, reward, _, _, info = env.step(rng.uniform(-1, 1, 16))
            sim = env.unwrapped.sim
            v = sim.body_rotation().T @ sim.read().body_linvel  # the body-frame velocity the reward reads
            expected = -2.0 * float(np.hypot(v[0], v[1])) if not any(command) else 0.0
            assert info["reward/stand_speed"] == pytest.approx(expected, rel=1e-9, abs=0.0)
            assert reward == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward/")), rel=1e-12)
        seen[command] = info["reward/stand_speed"]
    assert seen[(0.0, 0.0, 0.0)] < -0.001  # random actions shake the trunk
    env.close()


def test_hold_params_is_configured_in_the_environment_and_reaches_the_controller():
    from quadctl.envs.command_sampling import CommandSampling

    on = CommandSampling(hold_params=True)
    assert CommandSampling.from_dict(on.to_dict()) == on
    assert "hold_params" not in CommandSampling().to_dict()  # records without it stay as they were
    with pytest.raises(ConfigError, match="hold_params"):
        CommandSampling(hold_params="yes")
    env = make_env(SMALL.replace(commands=on))
    assert env.unwrapped.controller.command_config.hold_params
    env.reset(seed=0, options={"command": (0.0, 0.0, 0.0)})
    before = env.unwrapped.controller.params
    for _ in range(10):
        env.step(np.full(16, -1.0, dtype=np.float32))  # every delta at its most negative
    assert env.unwrapped.controller.params == before  # told to stand, the gait keeps its parameters
    env.reset(seed=0, options={"command": (0.3, 0.0, 0.0)})
    env.step(np.full(16, -1.0, dtype=np.float32))
    assert env.unwrapped.controller.params != before
    env.close()
