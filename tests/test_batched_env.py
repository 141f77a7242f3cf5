"""The batched VecEnv: every member steps bitwise as the single environment of the same config."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

from quadctl.envs import EnvConfig, TerrainConfig, make_env
from quadctl.envs.batched import BatchedWalkVecEnv
from quadctl.errors import ActionError, ConfigError

# Hardest terrain and 2 s episodes: falls, time-outs and auto-resets all happen within the test.
CONFIG = EnvConfig(terrain=TerrainConfig(world=None, level=5, seeds=(3, 4, 5)), episode_seconds=2.0, randomize=True)


class _Reward64(gym.Wrapper):
    """Keeps the float64 reward (DummyVecEnv stores rewards as float32, which hides the last bits)."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.reward64 = reward
        return obs, reward, terminated, truncated, info


def _pair(config: EnvConfig, n: int, n_threads: int):
    batched = BatchedWalkVecEnv(config, n, n_threads=n_threads)
    single = DummyVecEnv([lambda: _Reward64(make_env(config)) for _ in range(n)])
    for venv in (batched, single):
        venv.seed(100)
    return batched, single


def _step_alike(batched, single, actions: np.ndarray) -> tuple[np.ndarray, list[dict]]:
    """Step both with ``actions``; their observations, float64 rewards and dones must agree bitwise.
    Returns the observations and the single environments' infos (with the reward terms)."""
    ob, _, db, _ = batched.step(actions)
    os_, _, ds, infos = single.step(actions)
    np.testing.assert_array_equal(ob, os_)
    np.testing.assert_array_equal(batched.last_rewards, [e.reward64 for e in single.envs])
    np.testing.assert_array_equal(db, ds)
    return ob, infos


def _step_both(batched, single, actions: np.ndarray) -> tuple[np.ndarray, list[dict], list[dict]]:
    """As :func:`_step_alike`, and the float32 rewards too. Returns the dones and both sides' infos."""
    ob, rb, db, ib = batched.step(actions)
    os_, rs, ds, is_ = single.step(actions)
    np.testing.assert_array_equal(ob, os_)
    np.testing.assert_array_equal(rb, rs)
    np.testing.assert_array_equal(batched.last_rewards, [e.reward64 for e in single.envs])
    np.testing.assert_array_equal(db, ds)
    return ds, ib, is_


@pytest.mark.parametrize(
    ("action", "param_action", "n_threads", "scale_z"),
    [
        ("adaptive", "delta", 2, None),
        ("residual", "delta", 1, None),
        ("adaptive", "offset", 2, None),
        ("adaptive", "delta", 2, 0.04),
    ],
)
def test_members_step_bitwise_as_single_environments(action, param_action, n_threads, scale_z):
    config = CONFIG.replace(action=action, param_action=param_action, residual_scale_z=scale_z)
    batched, single = _pair(config, 5, n_threads)
    obs_b, obs_s = batched.reset(), single.reset()
    np.testing.assert_array_equal(obs_b, obs_s)
    rng = np.random.default_rng(7)
    dones_seen = truncations = falls = 0
    for t in range(300):
        # Large actions at times, so that some episodes end in a fall rather than the time limit.
        scale = 3.0 if (t // 50) % 2 else 1.0
        actions = (scale * rng.uniform(-1, 1, size=(5, config.action_dim))).astype(np.float32)
        if t in (120, 121):  # tip member 2 over in both: a fall at a known step
            for sim in (batched.sims[2], single.envs[2].unwrapped.sim):
                sim.data.qpos[3:7] = (np.cos(0.6), np.sin(0.6), 0.0, 0.0)  # 69 deg of roll
                sim.data.qvel[:] = 0.0
        ds, ib, is_ = _step_both(batched, single, actions)
        for i in np.flatnonzero(ds):
            np.testing.assert_array_equal(ib[i]["terminal_observation"], is_[i]["terminal_observation"])
            assert ib[i]["TimeLimit.truncated"] == is_[i]["TimeLimit.truncated"]
            dones_seen += 1
            truncations += is_[i]["TimeLimit.truncated"]
            falls += not is_[i]["TimeLimit.truncated"]
    assert truncations >= 5 and falls >= 1, (truncations, falls)  # both kinds of episode end were compared
    batched.close()


# With observation noise too: a member whose physics diverged draws no noise, as the single
# environment, so its auto-reset (start pose, randomisation) draws what the single one draws.
@pytest.mark.parametrize("noisy", [False, True], ids=["reference", "proprio-obs-noise"])
def test_a_diverged_member_terminates_alone_and_resets(noisy):
    from quadctl.envs.randomization import Randomization

    config = CONFIG
    if noisy:
        config = CONFIG.replace(observation="proprio", randomization=Randomization(friction=(0.5, 1.2), obs_noise=1.0))
    batched, single = _pair(config, 3, 2)
    batched.reset(), single.reset()
    batched.sims[1].data.qvel[:] = 1e12
    single.envs[1].unwrapped.sim.data.qvel[:] = 1e12
    actions = np.zeros((3, 16), dtype=np.float32)
    ob, rb, db, ib = batched.step(actions)
    os_, rs, ds, _ = single.step(actions)
    assert db.tolist() == ds.tolist() == [False, True, False]
    assert ib[1]["diverged"] is True and rb[1] == 0.0
    np.testing.assert_array_equal(ob, os_)
    np.testing.assert_array_equal(rb, rs)
    for _ in range(10):  # and goes on as the single environments do
        ob, rb, *_ = batched.step(actions)
        os_, rs, *_ = single.step(actions)
    np.testing.assert_array_equal(ob, os_)
    if noisy:
        assert batched.perturbed[1].draw == single.envs[1].unwrapped.perturbed.draw


def test_a_member_with_a_non_finite_observation_terminates_and_resets_as_the_single_environment(monkeypatch):
    from quadctl.envs.curriculum import Curriculum
    from quadctl.envs.randomization import Randomization
    from quadctl.suite import curriculum_terrain

    config = EnvConfig(
        terrain=curriculum_terrain(Curriculum(kinds=("slopes", "blocks"), start_level=3)),
        observation="proprio",
        randomization=Randomization(friction=(0.5, 1.2), obs_noise=1.0),
        episode_seconds=1.0,
        randomize=True,
    )
    batched, single = _pair(config, 3, 2)
    np.testing.assert_array_equal(batched.reset(), single.reset())
    armed = {}
    for side, sim in (("batched", batched.sims[1]), ("single", single.envs[1].unwrapped.sim)):
        # Member 1's physics stays finite; its next reading once armed has a non-finite joint
        # position and the trunk 100 m ahead (the walk its curriculum measures).
        def read_raw(out, read=sim.read_raw, side=side):
            read(out)
            if armed.pop(side, False):
                out[0] += 100.0
                out[13] = np.inf

        monkeypatch.setattr(sim, "read_raw", read_raw)
    rng = np.random.default_rng(6)
    for t in range(20):
        if t == 5:
            armed.update(batched=True, single=True)
        actions = rng.uniform(-1, 1, size=(3, 16)).astype(np.float32)
        _, ib, is_ = _step_both(batched, single, actions)
        assert bool(ib[1].get("diverged")) == bool(is_[1]["diverged"]) == (t == 5)
    for member, env in zip(batched.terrains, single.envs, strict=True):
        assert member.curriculum.levels == env.unwrapped.terrain.curriculum.levels
    assert batched.perturbed[1].draw == single.envs[1].unwrapped.perturbed.draw
    batched.close()


def test_a_step_before_reset_is_refused():
    venv = BatchedWalkVecEnv(CONFIG, 2, n_threads=1)
    with pytest.raises(ActionError, match=r"BatchedWalkVecEnv\.step before reset: call reset\(\) first"):
        venv.step(np.zeros((2, 16), dtype=np.float32))
    venv.reset()
    venv.step(np.zeros((2, 16), dtype=np.float32))  # after it, steps are taken
    venv.close()


def test_bad_arguments_and_actions_are_refused():
    with pytest.raises(ConfigError, match="observation"):
        BatchedWalkVecEnv(CONFIG.replace(observation="local"), 2)
    with pytest.raises(ConfigError, match="n_envs"):
        BatchedWalkVecEnv(CONFIG, 0)
    venv = BatchedWalkVecEnv(CONFIG, 2, n_threads=1)
    venv.reset()
    with pytest.raises(ActionError, match=r"shape \(2, 12\); expected \(2, 16\)"):
        venv.step(np.zeros((2, 12)))
    with pytest.raises(ActionError, match="NaN"):
        venv.step(np.full((2, 16), np.nan))
    venv.close()


@pytest.mark.parametrize(("observation", "scan"), [("reference", False), ("reference", True), ("proprio", True)])
def test_members_follow_the_curriculum_as_single_environments(observation, scan):
    from quadctl.envs.curriculum import Curriculum
    from quadctl.envs.height_scan import HeightScan
    from quadctl.suite import curriculum_terrain

    cur = Curriculum(kinds=("blocks", "slopes", "stairs_down"), start_level=3)
    config = EnvConfig(
        terrain=curriculum_terrain(cur),
        episode_seconds=0.6,
        randomize=True,
        observation=observation,
        # Points out to 1.7 m ahead: past the 1 m of flat spawn pad ahead of the start.
        height_scan=HeightScan(x=(-0.1, 0.5, 1.1, 1.7), y=(-0.2, 0.2)) if scan else None,
    )
    batched, single = _pair(config, 4, 2)
    np.testing.assert_array_equal(batched.reset(), single.reset())
    rng = np.random.default_rng(2)
    scan_spread = 0.0
    for _ in range(120):  # 30 steps an episode: four episodes each, on changing kinds and levels
        actions = rng.uniform(-1, 1, size=(4, 16)).astype(np.float32)
        ob, _ = _step_alike(batched, single, actions)
        if scan:  # the scan ends the observation and sees the terrain's relief
            tail = ob[:, -config.height_scan.size :]
            scan_spread = max(scan_spread, float((tail.max(axis=1) - tail.min(axis=1)).max()))
    assert not scan or scan_spread > 0.02, scan_spread
    for member, env in zip(batched.terrains, single.envs, strict=True):
        assert member.spec == env.unwrapped.terrain.spec
        assert member.curriculum.levels == env.unwrapped.terrain.curriculum.levels
    assert len({m.spec.kind for m in batched.terrains} | {m.spec.level for m in batched.terrains}) > 2
    batched.close()


def test_members_take_their_terrain_kinds_reward_weights_as_single_environments():
    from quadctl.envs.curriculum import Curriculum
    from quadctl.suite import curriculum_terrain

    # Level 5 and 2 s episodes: falls, time-outs and kind changes within the test. Each kind's
    # overrides show in every step's reward (alive, forward) or in a fall's (fall).
    cur = Curriculum(kinds=("blocks", "slopes", "stairs_up"), start_level=5)
    by_kind = {"blocks": {"fall": -7.0}, "slopes": {"alive": 5.0}, "stairs_up": {"forward": 50.0, "forward_cap": 0.2}}
    config = EnvConfig(
        terrain=curriculum_terrain(cur),
        episode_seconds=2.0,
        randomize=True,
        reward="suite",
        reward_weights_by_kind=by_kind,
    )
    batched, single = _pair(config, 4, 2)
    np.testing.assert_array_equal(batched.reset(), single.reset())
    rng = np.random.default_rng(3)
    seen: dict[str, set[float]] = {}
    for t in range(400):  # 100 steps an episode: at least four episodes each
        kinds = [env.unwrapped.terrain.spec.kind for env in single.envs]
        actions = rng.uniform(-1, 1, size=(4, 16)).astype(np.float32)
        if t == 150:  # tip over a member not on blocks, in both: a fall at the suite's weight
            i = next(i for i, kind in enumerate(kinds) if kind != "blocks")
            for sim in (batched.sims[i], single.envs[i].unwrapped.sim):
                sim.data.qpos[3:7] = (np.cos(0.6), np.sin(0.6), 0.0, 0.0)  # 69 deg of roll
                sim.data.qvel[:] = 0.0
        _, infos = _step_alike(batched, single, actions)
        for kind, info in zip(kinds, infos, strict=True):
            seen.setdefault(kind, set()).add(info["reward/alive"])
            if info["reward/fall"] != 0.0:
                seen.setdefault("falls on blocks" if kind == "blocks" else "other falls", set()).add(
                    info["reward/fall"]
                )
            if kind == "stairs_up":  # the kind's forward weight and cap: 50 per m/s up to 0.2 m/s
                assert info["reward/forward"] <= 50.0 * 0.2
    assert seen["slopes"] == {5.0} and seen["blocks"] == {0.0} and seen["stairs_up"] == {0.0}
    assert seen.get("falls on blocks") == {-7.0}, seen  # the blocks fell, at their own weight
    assert seen["other falls"] == {-50_000.0}, seen  # the others fell too, at the suite's
    batched.close()


def test_members_place_their_feet_as_single_environments():
    from dataclasses import replace

    from quadctl.envs.curriculum import Curriculum
    from quadctl.footholds import Footholds
    from quadctl.suite import curriculum_terrain

    # Steps 0.3 m ahead of the start, so that the feet meet them within the short episodes.
    cur = Curriculum(kinds=("stairs_up", "stairs_down", "blocks"), start_level=3)
    terrain = replace(curriculum_terrain(cur), pad=0.3)
    config = EnvConfig(terrain=terrain, episode_seconds=1.2, randomize=True, footholds=Footholds())
    batched, single = _pair(config, 4, 2)
    np.testing.assert_array_equal(batched.reset(), single.reset())
    rng = np.random.default_rng(2)
    lifted = 0.0
    for _ in range(160):  # 60 steps an episode: two and a half episodes each
        actions = rng.uniform(-1, 1, size=(4, 16)).astype(np.float32)
        _step_alike(batched, single, actions)
        lifted = max(lifted, float(np.abs(batched.controller._foot_lift).max()))
    assert lifted > 0.02, lifted  # the feet met the steps
    for i, env in enumerate(single.envs):
        np.testing.assert_array_equal(batched.footholds.stance[i], env.unwrapped.footholds.stance[0])
    batched.close()


# With the bumps' own weights too: the tracking terms on the members' stacked (N,) weights.
@pytest.mark.parametrize("by_kind", [{}, {"bumps": {"tracking_sigma": 0.3, "stand_still": -1.0, "alive": 0.5}}])
def test_members_follow_commands_randomisation_and_pushes_as_single_environments(by_kind):
    from quadctl.envs.command_sampling import CommandSampling
    from quadctl.envs.randomization import Randomization

    config = EnvConfig(
        terrain=TerrainConfig(world=None, level=2, seeds=(3, 4)),
        observation="proprio",
        reward="tracking",
        reward_weights={"stand_still": -0.5, "stand_speed": -2.0},
        reward_weights_by_kind=by_kind,
        commands=CommandSampling(resample_seconds=0.3, stand_probability=0.4, hold_params=True),
        randomization=Randomization(
            friction=(0.5, 1.2),
            link_mass=(0.9, 1.1),
            trunk_mass=(0.0, 0.2),
            com_offset=0.02,
            servo_gain=(0.8, 1.2),
            torque_limit=(0.8, 1.1),
            latency_steps=(0, 2),
            obs_noise=1.0,
            push_interval=0.3,
            push_speed=(0.1, 0.4),
        ),
        episode_seconds=1.0,
        randomize=True,
    )
    batched, single = _pair(config, 4, 2)
    np.testing.assert_array_equal(batched.reset(), single.reset())
    rng = np.random.default_rng(4)
    for _ in range(130):
        actions = rng.uniform(-1, 1, size=(4, 16)).astype(np.float32)
        _step_alike(batched, single, actions)
    for k, env in enumerate(single.envs):
        assert batched.commands[k].command == env.unwrapped.commands.command
        assert batched.perturbed[k].draw == env.unwrapped.perturbed.draw
    # The randomisation really varied: latencies and frictions differ between members.
    assert len({p.draw.latency for p in batched.perturbed}) > 1
    assert len({round(p.draw.friction, 6) for p in batched.perturbed}) == 4
    batched.close()


def test_members_run_several_controller_ticks_per_step_as_single_environments():
    """policy_dt = 3 control_dt: each policy step runs three controller ticks (the feet placed from
    the terrain map before each), only the last read; a member that diverges in its first tick
    skips the other two, as the single environment's loop does."""
    from dataclasses import replace

    from quadctl.envs.curriculum import Curriculum
    from quadctl.footholds import Footholds
    from quadctl.suite import curriculum_terrain

    cur = Curriculum(kinds=("stairs_up", "blocks"), start_level=3)
    terrain = replace(curriculum_terrain(cur), pad=0.3)
    config = EnvConfig(
        terrain=terrain, episode_seconds=1.5, randomize=True, footholds=Footholds(), policy_dt=0.03, control_dt=0.01
    )
    batched, single = _pair(config, 3, 2)
    assert batched.control_ticks == 3 and batched.max_episode_steps == 50
    np.testing.assert_array_equal(batched.reset(), single.reset())
    rng = np.random.default_rng(5)
    dones = diverged = 0
    for t in range(130):
        if t == 70:  # member 0 diverges in its first tick of this step, in both
            for sim in (batched.sims[0], single.envs[0].unwrapped.sim):
                sim.data.qvel[:] = 1e12
        actions = rng.uniform(-1, 1, size=(3, 16)).astype(np.float32)
        ds, ib, is_ = _step_both(batched, single, actions)
        dones += int(ds.sum())
        diverged += sum(bool(info.get("diverged")) for info in ib)
        assert [bool(info.get("diverged")) for info in ib] == [bool(info.get("diverged")) for info in is_]
    assert dones >= 6 and diverged == 1, (dones, diverged)  # time-outs and the divergence compared
    for i, env in enumerate(single.envs):
        np.testing.assert_array_equal(batched.footholds.stance[i], env.unwrapped.footholds.stance[0])
        np.testing.assert_array_equal(batched.sims[i].data.qpos, env.unwrapped.sim.data.qpos)
    batched.close()
