"""The environment contract: EnvConfig validation, round trips, keyword arguments, named configurations."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import yaml

from quadctl.envs import AdaptiveGaitEnv, EnvConfig, QuadrupedWalkEnv, ResidualWalkEnv, TerrainConfig, make_env
from quadctl.errors import ConfigError, UnknownNameError
from quadctl.gait import GaitParams

FULL = EnvConfig(
    action="residual",
    observation="local",
    terrain=TerrainConfig(world=None, level=3, seeds=(4, 9, 2), x_max=20.0),
    gait=GaitParams(step_length=0.08),
    residual_scale=0.02,
    reward="robust",
    reward_weights=(("alive", 1.5),),
    policy_dt=0.04,
    episode_seconds=12.0,
    settle_steps=100,
    randomize=True,
)


def test_round_trips_through_yaml_and_json():
    for dump, load in ((yaml.safe_dump, yaml.safe_load), (json.dumps, json.loads)):
        for cfg in (EnvConfig(), FULL, EnvConfig(param_action="offset"), EnvConfig(residual_scale_z=0.04)):
            assert EnvConfig.from_dict(load(dump(cfg.to_dict()))) == cfg
    # param_action is written only when it is not the default (records made before it existed are
    # bitwise those written now), and a record without it reads as the reference design's deltas.
    assert "param_action" not in EnvConfig().to_dict()
    assert EnvConfig(param_action="offset").to_dict()["param_action"] == "offset"
    assert EnvConfig.from_dict(EnvConfig().to_dict()).param_action == "delta"
    # residual_scale_z likewise: only when set, and unset it is the horizontal scale.
    assert "residual_scale_z" not in EnvConfig().to_dict()
    assert EnvConfig(residual_scale_z=0.04).to_dict()["residual_scale_z"] == 0.04
    # reward_weights_by_kind likewise; set, it reads back as the same sorted pairs.
    assert "reward_weights_by_kind" not in EnvConfig().to_dict()
    by_kind = EnvConfig(reward_weights_by_kind={"slopes": {"fall": -2.0, "alive": 1.0}, "blocks": {"fall": -9.0}})
    assert by_kind.reward_weights_by_kind == (
        ("blocks", (("fall", -9.0),)),
        ("slopes", (("alive", 1.0), ("fall", -2.0))),
    )
    for dump, load in ((yaml.safe_dump, yaml.safe_load), (json.dumps, json.loads)):
        assert EnvConfig.from_dict(load(dump(by_kind.to_dict()))) == by_kind
    # A contiguous pool is stored compactly and read back the same.
    cfg = EnvConfig(terrain=TerrainConfig(world=None, seeds=tuple(range(5, 205))))
    assert cfg.to_dict()["terrain"]["seeds"] == {"start": 5, "count": 200}
    assert EnvConfig.from_dict(cfg.to_dict()) == cfg


def test_control_dt_is_resolved_and_stored():
    assert EnvConfig(policy_dt=0.04).control_dt == 0.02
    assert EnvConfig(policy_dt=0.002).control_dt == 0.002
    assert EnvConfig(policy_dt=0.04).to_dict()["control_dt"] == 0.02
    with pytest.raises(ConfigError, match=r"policy_dt.*multiple of control_dt"):
        EnvConfig(policy_dt=0.03, control_dt=0.02)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"actoin": "adaptive"}, r"EnvConfig\.actoin.*one of"),
        ({"terrain": {"levle": 3}}, r"TerrainConfig\.levle.*one of"),
        ({"terrain": {"world": None, "seeds": {"start": 0, "cnt": 3}}}, r"cnt"),
        ({"action": "fly"}, r"unknown action mode 'fly'; valid: adaptive, residual"),
        ({"observation": "pixels"}, r"valid: reference, local"),
        ({"param_action": "absolute"}, r"unknown param_action 'absolute'; valid: delta, offset"),
        ({"action": "residual", "param_action": "offset"}, r"param_action = 'offset'.*'delta' with action 'residual'"),
        ({"reward": "fast"}, r"unknown reward set"),
        ({"reward_weights": {"speed": 1.0}}, r"unknown reward weight 'speed'"),
        (
            {"reward_weights_by_kind": {"ramps": {"fall": -1.0}}},
            r"reward_weights_by_kind\['ramps'\].*terrain kinds \(bumps, blocks, stairs_up, stairs_down, slopes\)",
        ),
        ({"reward_weights_by_kind": {"slopes": {"speed": 1.0}}}, r"unknown reward weight 'speed'"),
        ({"reward_weights_by_kind": {"slopes": {}}}, r"\['slopes'\] = \{\} .*a non-empty mapping"),
        ({"reward_weights_by_kind": {"slopes": {"fall": "dear"}}}, r"RewardWeights\.fall = 'dear'"),
        ({"reward_weights_by_kind": [["slopes", {"fall": 1.0}]]}, r"reward_weights_by_kind = .*a mapping of terrain"),
        ({"randomize": "False"}, r"randomize = 'False'.*true or false"),
        ({"policy_dt": 0.0}, r"policy_dt"),
        ({"policy_dt": float("nan")}, r"policy_dt"),
        ({"episode_seconds": float("inf")}, r"episode_seconds"),
        ({"settle_steps": 2.5}, r"settle_steps"),
        ({"residual_scale": True}, r"residual_scale"),
        (
            {"residual_scale_z": -0.01},
            r"residual_scale_z = -0\.01 is invalid; allowed: a finite number in \[0, inf\) m",
        ),
        ({"residual_scale_z": "4 cm"}, r"residual_scale_z = '4 cm'"),
        ({"terrain": {"world": None, "seeds": [1.9]}}, r"seeds\[0\] = 1\.9"),
        ({"terrain": {"world": None, "seeds": []}}, r"at least one seed"),
        ({"terrain": {"world": None, "seeds": [1], "level": 7}}, r"level = 7.*one of \[0, 1, 2, 3, 4, 5\]"),
        ({"terrain": {"world": "flat", "seeds": [1]}}, r"empty when a world file is used"),
        ({"gait": {"step_lenght": 0.1}}, r"GaitParams\.step_lenght"),
        ([1, 2], r"a mapping"),
    ],
)
def test_bad_fields_are_refused_with_what_is_allowed(data, match):
    with pytest.raises((ConfigError, UnknownNameError), match=match):
        EnvConfig.from_dict(data)


def test_kind_weights_override_the_weights_on_their_kind_only():
    cfg = EnvConfig(
        reward="suite",
        reward_weights={"fall": -1e6, "alive": 2.0},
        reward_weights_by_kind={"slopes": {"fall": -2.5e5}, "stairs_up": {"alive": 0.0, "forward": 10.0}},
    )
    assert cfg.weights_for_kind("slopes") == replace(cfg.weights, fall=-2.5e5)  # the kind's on top of the others
    assert cfg.weights_for_kind("stairs_up") == replace(cfg.weights, alive=0.0, forward=10.0)
    for kind in ("bumps", "blocks", "stairs_down", None):  # other kinds, and a world file, keep the weights
        assert cfg.weights_for_kind(kind) == cfg.weights
    assert cfg.weights.fall == -1e6 and cfg.weights.forward_cap == 1.5


def test_keyword_arguments_are_the_config_fields():
    cfg = EnvConfig.from_kwargs(terrain_seeds=[3, 4], terrain_level=2, reward="robust", gait={"step_length": 0.07})
    assert cfg.terrain == TerrainConfig(world=None, level=2, seeds=(3, 4))
    assert cfg.reward == "robust" and cfg.gait == GaitParams(step_length=0.07)
    assert EnvConfig.from_kwargs(cfg, terrain_world="flat").terrain.seeds == ()
    with pytest.raises(ConfigError, match=r"EnvConfig keyword\.model_path.*one of"):
        EnvConfig.from_kwargs(model_path="x.xml")
    assert set(EnvConfig.keyword_names()) >= {"action", "terrain_seeds", "terrain_world", "episode_steps"}


def test_environment_is_built_from_its_config_alone():
    env = make_env(FULL)
    assert env.config == FULL
    assert env.action_space.shape == (12,) and env.observation_space.shape == (63,)
    assert env.dt_policy == pytest.approx(0.04) and env.control_ticks == 2
    assert env.max_episode_steps == 300
    assert env.controller.nominal_params == FULL.gait and env.controller.residual_scale == 0.02
    assert env.weights.alive == 1.5 and env.weights.fall == -50_000.0
    env.reset(seed=0)
    assert env.current_terrain_seed in (4, 9, 2)
    # The same config through the keyword path gives the same environment.
    same = QuadrupedWalkEnv(**{k: v for k, v in _flat_kwargs(FULL).items()})
    assert same.config == FULL


def test_vertical_residual_scale_reaches_the_controller_and_its_clamp():
    # One unit of action moves a foot residual_scale sideways and residual_scale_z up, in the
    # environment's scaling and in the controller's clamp alike.
    env = make_env(EnvConfig(residual_scale_z=0.04, terrain=TerrainConfig(world="flat")))
    env.reset(seed=0)
    _, residuals = env._split_action(np.ones(16))
    assert residuals == [0.01, 0.01, 0.04] * 4
    env.controller.apply_action(None, np.full((4, 3), 0.5))
    assert env.controller._residuals() == [0.01, 0.01, 0.04] * 4
    plain = make_env(EnvConfig(terrain=TerrainConfig(world="flat")))
    assert plain._split_action(np.ones(16))[1] == [0.01] * 12
    assert plain.controller.residual_scale_z == plain.controller.residual_scale == 0.01


def _flat_kwargs(cfg: EnvConfig) -> dict:
    d = cfg.to_dict()
    terrain = d.pop("terrain")
    return {**d, **{f"terrain_{k}": v for k, v in terrain.items()}}


def test_named_classes_are_configurations_of_one_implementation():
    a, r = AdaptiveGaitEnv(terrain_seeds=[1]), ResidualWalkEnv(terrain_seeds=[1])
    assert type(a).__mro__[1] is QuadrupedWalkEnv and type(r).__mro__[1] is QuadrupedWalkEnv
    assert a.config.action == "adaptive" and r.config.action == "residual"
    with pytest.raises(ConfigError, match="use QuadrupedWalkEnv"):
        AdaptiveGaitEnv(action="residual")
    # The named class and the plain implementation step identically.
    plain = QuadrupedWalkEnv(EnvConfig(action="residual", terrain=TerrainConfig(world=None, seeds=(1,))))
    rng = np.random.default_rng(0)
    obs_a, _ = r.reset(seed=5)
    obs_b, _ = plain.reset(seed=5)
    for _ in range(20):
        act = rng.uniform(-1, 1, 12)
        obs_a, *_ = r.step(act)
        obs_b, *_ = plain.step(act)
    np.testing.assert_array_equal(obs_a, obs_b)


def test_gymnasium_make_takes_config_fields():
    env = gym.make("quadctl/ResidualWalk-v0", terrain_seeds=[2], reward="robust")
    assert env.unwrapped.config.reward == "robust"
    assert env.reset(seed=0)[0].shape == (65,)
    env.close()


def test_import_quadctl_registers_the_environments():
    code = (
        "import gymnasium, quadctl\n"
        "assert 'quadctl/AdaptiveGait-v0' in gymnasium.registry and 'quadctl/ResidualWalk-v0' in gymnasium.registry\n"
        "import sys; assert 'mujoco' not in sys.modules and 'pinocchio' not in sys.modules, 'registration is lazy'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_for_trials_keeps_the_dynamics_and_changes_the_terrain():
    cfg = FULL.for_trials(17.0, seeds=(20_000, 20_001, 20_000))
    assert cfg.terrain.seeds == (20_000, 20_001) and cfg.episode_seconds == 18.0
    assert cfg.replace(terrain=FULL.terrain, episode_seconds=FULL.episode_seconds) == FULL
    flat = FULL.for_trials(5.0, world="flat")
    assert flat.terrain.world == "flat" and flat.terrain.seeds == () and flat.terrain.level == 3


def test_config_errors_show_numpy_values_as_python_numbers():
    """A message shows 0.9, not np.float64(0.9), inside lists and tuples too; the value stays."""
    value = [np.float64(0.9), (np.int64(3), np.array([1.5, 2.0]))]
    err = ConfigError("Owner", "field", value, "something else")
    assert str(err) == "Owner.field = [0.9, (3, [1.5, 2.0])] is invalid; allowed: something else"
    assert err.value is value
