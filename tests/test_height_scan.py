"""The height scan: its grid, what it reads on known terrain, the configuration field, the
environments' observations and the runner's refusal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadctl.deploy.runner import DeployRunner
from quadctl.envs import EnvConfig, TerrainConfig, make_env
from quadctl.envs.height_scan import DEFAULT_SCAN_X, DEFAULT_SCAN_Y, HeightScan, scan_heights
from quadctl.envs.walk import ObservationLayout
from quadctl.errors import ConfigError
from quadctl.suite import suite_env
from quadctl.terrain import TerrainSpec, generate_terrain

STAIRS = generate_terrain(TerrainSpec(seed=3, level=3, kind="stairs_up", x_min=-1.0, x_max=9.0, pad=2.0))


def _first_edge(hf) -> tuple[float, float]:
    """x of the first step edge on the centre line and its rise."""
    row = hf.heights[hf.heights.shape[0] // 2]
    k = int(np.flatnonzero(np.abs(np.diff(row)) > 1e-3)[0])
    return float(hf.spec.x_coords()[k + 1]), float(row[k + 1] - row[k])


def test_heights_at_is_height_at_for_every_point():
    rng = np.random.default_rng(0)
    s = STAIRS.spec
    x = rng.uniform(s.x_min - 0.5, s.x_max + 0.5, 500)
    y = rng.uniform(-s.half_width - 0.5, s.half_width + 0.5, 500)
    # grid points, the far edges, and just outside: every branch of the interpolation
    x = np.concatenate([x, s.x_coords()[:5], [s.x_max, s.x_max + 1e-9, s.x_min - 1e-9, s.x_min]])
    y = np.concatenate([y, np.zeros(5), [s.half_width, 0.0, 0.0, -s.half_width]])
    expected = [STAIRS.height_at(a, b) for a, b in zip(x.tolist(), y.tolist(), strict=True)]
    np.testing.assert_allclose(STAIRS.heights_at(x, y), expected, rtol=0, atol=1e-15)


def test_the_scan_reads_the_step_ahead_in_the_heading_frame():
    edge, rise = _first_edge(STAIRS)
    assert rise > 0.05
    standing = 0.18
    points = np.array([[-0.3, 0.0], [0.1, 0.0], [0.3, 0.0], [0.3, 0.1]])
    body = np.array([edge - 0.2, 0.0, standing])
    v = scan_heights(STAIRS, points, body, 0.0, standing, 0.5)
    np.testing.assert_allclose(v, [0.0, 0.0, rise, rise], atol=1e-12)
    # Standing on the first step turned around (yaw pi): the floor below is 0.2 m "ahead".
    points_back = np.array([[-0.05, 0.0], [0.05, 0.0], [0.3, 0.0], [0.3, 0.1]])
    body_back = np.array([edge + 0.1, 0.0, standing + rise])
    v = scan_heights(STAIRS, points_back, body_back, math.pi, standing, 0.5)
    np.testing.assert_allclose(v, [0.0, 0.0, -rise, -rise], atol=1e-12)
    # A trunk 3 cm lower than standing reads the ground 3 cm higher; clipped at the bound.
    v = scan_heights(STAIRS, points, body - [0, 0, 0.03], 0.0, standing, 0.05)
    np.testing.assert_allclose(v, [0.03, 0.03, 0.05, 0.05], atol=1e-12)
    # No heightfield: flat ground.
    np.testing.assert_allclose(scan_heights(None, points, body, 0.3, standing, 0.5), 0.0)


def test_grid_order_and_scale():
    scan = HeightScan(x=(0.0, 0.1), y=(-0.2, 0.2))
    np.testing.assert_array_equal(scan.points(), [[0.0, -0.2], [0.0, 0.2], [0.1, -0.2], [0.1, 0.2]])
    np.testing.assert_array_equal(scan.points(2.0), 2.0 * scan.points())
    assert HeightScan().size == len(DEFAULT_SCAN_X) * len(DEFAULT_SCAN_Y) == 39


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"x": ()}, "at least one offset"),
        ({"y": [0.0, 3.0]}, r"HeightScan\.y = \[0\.0, 3\.0\] .*\[-2, 2\] m"),
        ({"x": "0.1"}, "x"),
        ({"x": [0.0, float("nan")]}, "x"),
        ({"clip": 0.0}, "clip"),
        ({"x": [0.01 * i for i in range(50)], "y": [0.01 * i for i in range(9)]}, "at most 400"),
    ],
)
def test_bad_scans_are_refused(fields, match):
    with pytest.raises(ConfigError, match=match):
        HeightScan(**fields)


def test_the_configuration_field():
    terrain = TerrainConfig(world=None, seeds=(1,))
    cfg = EnvConfig(terrain=terrain, height_scan=HeightScan())
    assert cfg.observation_dim == EnvConfig(terrain=terrain).observation_dim + 39
    assert EnvConfig.from_dict(cfg.to_dict()) == cfg
    assert "height_scan" not in EnvConfig(terrain=terrain).to_dict()  # records without it stay as they were
    assert EnvConfig.from_dict({**EnvConfig(terrain=terrain).to_dict(), "height_scan": True}) == cfg
    assert EnvConfig.from_kwargs(EnvConfig(terrain=terrain), height_scan={"clip": 0.3}).height_scan.clip == 0.3
    with pytest.raises(ConfigError, match="world file"):
        EnvConfig(height_scan=HeightScan())  # the "train" world's terrain is not a generated heightfield
    assert EnvConfig(terrain=TerrainConfig(world="flat"), height_scan=HeightScan()).height_scan == HeightScan()
    with pytest.raises(ConfigError, match="one of x, y, clip"):
        EnvConfig.from_dict({"terrain": terrain.to_dict(), "height_scan": {"z": [0.0]}})
    with pytest.raises(ConfigError, match="height_scan"):
        EnvConfig.from_dict({"terrain": terrain.to_dict(), "height_scan": [0.1]})


@pytest.mark.parametrize("observation", ["reference", "local", "proprio"])
def test_the_observation_ends_with_the_scan(observation):
    terrain = TerrainConfig(world=None, seeds=(3,))
    base = EnvConfig(terrain=terrain, observation=observation, height_scan=HeightScan(x=(0.0, 0.5, 1.4), y=(0.0,)))
    env = make_env(suite_env(base, "stairs_up", 3, (3,), 2.0))
    obs, _ = env.reset(seed=0, options={"terrain_seed": 3})
    r = env.sim.read()
    assert obs.shape == (base.observation_dim,)
    np.testing.assert_array_equal(obs[-3:], env.height_scan(r))
    # without the scan the rest is the layout's observation, unchanged
    plain = make_env(suite_env(base.replace(height_scan=None), "stairs_up", 3, (3,), 2.0))
    obs_plain, _ = plain.reset(seed=0, options={"terrain_seed": 3})
    np.testing.assert_array_equal(obs[:-3], obs_plain)
    _, rise = _first_edge(env.sim.heightfield)
    assert abs(obs[-3] - obs[-2]) < 0.03  # both on the pad, near the trunk's own ground
    assert obs[-1] - obs[-3] > 0.5 * rise  # 1.4 m ahead: on the first step
    with pytest.raises(ConfigError, match="height_scan"):
        env.observation_layout.build(r, env.controller.params, env.sim.body_rotation(), 0.0, command=None)
    layout = ObservationLayout(base.replace(height_scan=None, terrain=TerrainConfig()), env.ranges)
    with pytest.raises(ConfigError, match="no height scan"):
        layout.build(r, env.controller.params, env.sim.body_rotation(), 0.0, height_scan=np.zeros(3))


def test_the_runner_refuses_a_perceptive_policy():
    cfg = EnvConfig(terrain=TerrainConfig(world=None, seeds=(1,)), height_scan=HeightScan())
    with pytest.raises(ConfigError, match="elevation map"):
        DeployRunner(lambda obs: np.zeros(16, dtype=np.float32), cfg)


def test_a_perceptive_run_trains_selects_exports_and_reloads(tmp_path):
    import json

    from conftest import load_script

    from quadctl.envs.curriculum import Curriculum
    from quadctl.suite import curriculum_terrain
    from quadctl.training import TrainConfig, load_policy, train

    env = EnvConfig(
        terrain=curriculum_terrain(Curriculum(kinds=("stairs_up",), start_level=3)),
        episode_seconds=1.0,
        randomize=True,
        param_action="offset",
        height_scan=HeightScan(),
    )
    config = TrainConfig(
        env=env, total_timesteps=512, n_envs=4, vec_env="batched", n_steps=128, batch_size=256, n_epochs=1,
        checkpoint_every=512, eval_every=512, eval_terrain_seeds=(10_000,), eval_seconds=0.5, net_arch=(16, 16),
    )  # fmt: skip
    run_dir, out = tmp_path / "run", tmp_path / "policy"
    train(config, run_dir, progress_bar=False)
    select = load_script("training/select_checkpoint.py")
    assert select.main([str(run_dir), "--trials", "2", "--seconds", "0.5", "--export", str(out)]) == 0
    assert json.loads((run_dir / "selection.json").read_text())["validation_terrains"] == ["validation stairs_up L3"]
    trained = load_policy(out)
    assert trained.env == env and trained.data.layout.observation_dim == env.observation_dim == 69 + 39
    trial_env = make_env(trained.env.for_trials(1.0, seeds=(20_000,)))
    obs, _ = trial_env.reset(seed=0)
    assert trained.policy(obs).shape == (16,)


def test_scan_ablation_runs_each_row_with_and_without_the_scan(tmp_path):
    import json

    from conftest import REPO_ROOT, load_script

    from quadctl.errors import UsageError

    script = load_script("examples/scan_ablation.py")
    out = tmp_path / "a.json"
    argv = ["--rows", "stairs_up:2", "--trials", "2", "--seconds", "1", "--json", str(out)]
    assert script.main(argv) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [(r["kind"], r["level"], r["scan"]) for r in rows] == [
        ("stairs_up", 2, "as trained"),
        ("stairs_up", 2, "set to 0"),
    ]
    assert rows[0]["distance_mean"] != rows[1]["distance_mean"]  # the policy reads its scan
    with pytest.raises(UsageError, match="height scan"):  # a blind policy has nothing to ablate
        script.main.__wrapped__([*argv, "--model", str(REPO_ROOT / "policies" / "adaptive_suite")])
    with pytest.raises(UsageError, match="kind:level"):
        script.main.__wrapped__(["--rows", "stairs:2"])
