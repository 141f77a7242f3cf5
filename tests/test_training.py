"""Training runs: a complete run directory, resume, checkpoint integrity, the shipped policies."""

from __future__ import annotations

import json
import pickle
import re
from dataclasses import replace

import numpy as np
import pytest
import yaml
from conftest import REPO_ROOT, load_script

from quadctl.envs.config import EnvConfig, TerrainConfig
from quadctl.errors import CheckpointError, ConfigError, UnknownNameError
from quadctl.training import (
    LoadedPolicy,
    TrainConfig,
    latest_checkpoint,
    load_config,
    load_model,
    load_policy,
    load_vec_normalize,
    preset_names,
    read_run_config,
    train,
    verify_checkpoint,
)
from quadctl.training.fanout import rank_key

TINY = dict(
    env=EnvConfig(terrain=TerrainConfig(world=None, seeds=(0, 1)), episode_seconds=2.0, randomize=True),
    total_timesteps=2048,
    n_envs=2,
    n_steps=256,
    batch_size=256,
    n_epochs=2,
    checkpoint_every=1024,
    eval_every=1024,
    eval_terrain_seeds=(10_000,),
    eval_seconds=1.0,
    net_arch=(16, 16),
)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("runs") / "tiny"
    config = TrainConfig(**TINY)
    summary = train(config, run_dir, progress_bar=False)
    return run_dir, config, summary


def test_tiny_training_run_writes_a_complete_run_directory(tiny_run):
    run_dir, config, summary = tiny_run
    for name in (
        "final_model.zip",
        "vec_normalize.pkl",
        "config.yaml",
        "command.txt",
        "versions.json",
        "timing.json",
        "learning_curve.csv",
        "learning_curve.png",
    ):
        assert (run_dir / name).is_file(), name
    assert (run_dir / "tensorboard").is_dir()
    assert TrainConfig.from_dict(yaml.safe_load((run_dir / "config.yaml").read_text())) == config
    versions = json.loads((run_dir / "versions.json").read_text())
    assert versions["mujoco"] and versions["stable-baselines3"] and versions["torch"]
    timing = json.loads((run_dir / "timing.json").read_text())
    assert timing["complete"] and timing["env_steps"] >= 2048 and timing["wall_clock_s"] > 0
    assert summary["env_steps"] == timing["env_steps"]
    rows = (run_dir / "learning_curve.csv").read_text().splitlines()
    assert len(rows) >= 3 and rows[0].startswith("step,wall_s")
    ckpt = latest_checkpoint(run_dir)
    assert ckpt is not None and ckpt.name == "step_0000002048"
    meta = verify_checkpoint(ckpt)
    assert meta["step"] == 2048


@pytest.mark.parametrize("vec_env", ["dummy", "batched"])
def test_training_seeds_share_no_members_episodes(vec_env, tmp_path):
    from stable_baselines3.common.vec_env import VecNormalize

    from quadctl.training.loop import build_vec_env, new_model

    starts = []
    for seed in (0, 1, 2):
        config = TrainConfig(**{**TINY, "n_envs": 3, "seed": seed, "vec_env": vec_env})
        venv = VecNormalize(build_vec_env(config), gamma=config.gamma)
        new_model(config, venv, tmp_path / str(seed))
        venv.reset()
        starts.append([row.tobytes() for row in venv.get_original_obs()])
        venv.close()
    # Every member of every seed starts its first episode from a state of its own: no member of
    # seed s + 1 replays a member of seed s (SB3's seed + i would, shifted by one member).
    flat = [row for rows in starts for row in rows]
    assert len(set(flat)) == len(flat) == 9


def test_the_curves_validation_at_a_step_is_the_checkpoint_of_that_step(tiny_run):
    from quadctl.training.callbacks import validation_row

    run_dir, config, _ = tiny_run
    curve = json.loads((run_dir / "timing.json").read_text())["curve"]
    evaluated = [row for row in curve if np.isfinite(row["eval_distance_mean"])]
    assert [row["step"] for row in evaluated] == [1024, 2048]
    for row in evaluated:
        checkpoint = load_policy(run_dir / "checkpoints" / f"step_{row['step']:010d}")
        distance, speed, falls = validation_row(config, checkpoint.policy)
        assert row["eval_distance_mean"] == pytest.approx(distance, rel=1e-6, abs=1e-9)
        assert (row["eval_speed_mean"], row["eval_falls"]) == (pytest.approx(speed, rel=1e-6, abs=1e-9), falls)


def test_resume_continues_the_step_count_and_keeps_normalisation(tiny_run, tmp_path):
    import shutil

    run_dir, config, _ = tiny_run
    copy = tmp_path / "resumed"
    shutil.copytree(run_dir, copy)
    ckpt = latest_checkpoint(copy)
    with open(ckpt / "vec_normalize.pkl", "rb") as fh:
        before = pickle.load(fh).obs_rms
    longer = config.with_overrides(total_timesteps=3072)
    summary = train(longer, copy, resume=True, extend=True, progress_bar=False)  # a finished run: extend it
    assert summary["env_steps"] == 3072
    model = load_model(copy / "final_model.zip")
    assert model.num_timesteps == 3072
    with open(copy / "vec_normalize.pkl", "rb") as fh:
        after = pickle.load(fh).obs_rms
    # The statistics continued from the checkpoint's: their sample count grew from it.
    assert after.count > before.count
    assert after.count == pytest.approx(before.count + 1024, abs=2)
    assert np.all(np.isfinite(after.mean))
    # The curve keeps the earlier rows and their wall-clock time adds up.
    timing = json.loads((copy / "timing.json").read_text())
    steps = [r["step"] for r in timing["curve"]]
    assert steps == sorted(steps) and steps[-1] == 3072 and steps[0] <= 1024


def test_missing_and_corrupt_checkpoints_name_the_file(tiny_run, tmp_path):
    import shutil

    run_dir, _, _ = tiny_run

    def fresh(name):
        ckpt = tmp_path / name
        shutil.copytree(latest_checkpoint(run_dir), ckpt)
        return ckpt

    ckpt = fresh("corrupt")
    with open(ckpt / "model.zip", "r+b") as fh:
        fh.seek(100)
        fh.write(b"garbage!")
    with pytest.raises(CheckpointError, match=r"model\.zip: corrupt"):
        verify_checkpoint(ckpt)
    ckpt = fresh("missing_stats")
    (ckpt / "vec_normalize.pkl").unlink()
    with pytest.raises(CheckpointError, match=r"vec_normalize\.pkl: missing"):
        verify_checkpoint(ckpt)
    ckpt = fresh("missing_meta")
    (ckpt / "meta.json").unlink()
    with pytest.raises(CheckpointError, match=r"meta\.json: missing"):
        verify_checkpoint(ckpt)
    with pytest.raises(CheckpointError, match=r"nothing\.zip: model file is missing"):
        load_model(tmp_path / "nothing.zip")
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(CheckpointError, match=r"bad\.zip: cannot be read"):
        load_model(bad)
    badpkl = tmp_path / "vn.pkl"
    badpkl.write_bytes(b"\x80\x04garbage")
    with pytest.raises(CheckpointError, match=r"vn\.pkl"):
        load_vec_normalize(badpkl, None)
    with pytest.raises(CheckpointError, match=r"vn\.pkl"):
        LoadedPolicy(run_dir / "final_model.zip", badpkl)


def test_resume_without_checkpoint_raises(tmp_path):
    with pytest.raises(CheckpointError, match="no such run directory"):
        train(TrainConfig(**TINY), tmp_path / "missing", resume=True, progress_bar=False)
    (tmp_path / "empty").mkdir()
    with pytest.raises(CheckpointError, match="no complete checkpoint"):
        train(TrainConfig(**TINY), tmp_path / "empty", resume=True, progress_bar=False)


def test_partial_checkpoints_are_ignored(tiny_run, tmp_path):
    import shutil

    run_dir, _, _ = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    (copy / "checkpoints" / "step_0000009999.partial").mkdir()
    assert latest_checkpoint(copy).name == "step_0000002048"


def test_config_validation_and_presets():
    with pytest.raises(ConfigError, match="eval_terrain_seeds"):
        TrainConfig(eval_terrain_seeds=(5,))
    with pytest.raises(ConfigError, match="batch_size"):
        TrainConfig(n_steps=100, n_envs=3, batch_size=64)
    with pytest.raises(ConfigError, match=r"learning_rte.*one of"):
        TrainConfig.from_dict({"learning_rte": 1e-3})
    presets = {"adaptive", "adaptive_batched", "command", "curriculum", "curriculum_residual", "deployable", "go1"}
    assert presets | {"obs_study", "quick"} <= set(preset_names())
    with pytest.raises(UnknownNameError, match=re.escape(", ".join(preset_names()))):  # every preset listed
        load_config("nonexistent")
    assert load_config("quick").total_timesteps <= 50_000
    assert load_config("adaptive").env.action == "adaptive"
    for name in preset_names():  # every preset is a valid configuration
        assert isinstance(load_config(name), TrainConfig)
    go1 = load_config("go1")
    assert go1.env.robot == "go1" and go1.env.terrain.x_max == 40.0
    # The experiments the README reports (training/experiments/*.yaml) load too: the command preset
    # with one change each.
    command = load_config("command")
    stand = load_config(str(REPO_ROOT / "training/experiments/command_stand_speed.yaml"))
    hold = load_config(str(REPO_ROOT / "training/experiments/command_hold_params.yaml"))
    assert dict(stand.env.reward_weights) == {"stand_speed": -2.0} and not stand.env.commands.hold_params
    assert hold.env.commands.hold_params and not hold.env.reward_weights
    for experiment in (stand, hold):
        assert experiment.seed == 1 and experiment.total_timesteps == command.total_timesteps
        assert experiment.env.terrain == command.env.terrain and experiment.env.reward == command.env.reward
    # The perceptive curriculum preset is the blind one plus the height scan, nothing else.
    blind, perceptive = load_config("curriculum"), load_config("curriculum_perceptive")
    assert perceptive.env.height_scan is not None and blind.env.height_scan is None
    assert perceptive.env.replace(height_scan=None) == blind.env
    assert perceptive.to_dict() | {"env": None} == blind.to_dict() | {"env": None}
    # The residual curriculum preset is the blind one in the residual action mode, nothing else.
    residual = load_config("curriculum_residual")
    assert residual.env.action == "residual" and residual.env.action_dim == 12 and blind.env.action == "adaptive"
    assert residual.env.replace(action="adaptive") == blind.env
    assert residual.to_dict() | {"env": None} == blind.to_dict() | {"env": None}
    shipped_residual = REPO_ROOT / "policies" / "residual_suite"
    if (shipped_residual / "policy" / "env.json").is_file():  # the suite's residual row is that run
        assert read_run_config(shipped_residual) == residual
        assert load_policy(shipped_residual).env == residual.env
    # ... and the lifting one is the perceptive one plus the vertical residual scale.
    lifting = load_config("curriculum_perceptive_z")
    assert lifting.env.residual_scale_z == 0.04 and perceptive.env.residual_scale_z is None
    assert lifting.env.replace(residual_scale_z=None) == perceptive.env
    assert lifting.to_dict() | {"env": None} == perceptive.to_dict() | {"env": None}
    # The fall experiment is the lifting preset with a dearer fall, nothing else.
    dear = load_config(str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall.yaml"))
    assert dict(dear.env.reward_weights) == {"fall": -250_000.0} and not lifting.env.reward_weights
    assert dear.env.replace(reward_weights=()) == lifting.env
    assert dear.to_dict() | {"env": None} == lifting.to_dict() | {"env": None}
    shipped_dear = REPO_ROOT / "policies" / "adaptive_suite_perceptive_z_fall"
    if (shipped_dear / "policy" / "env.json").is_file():  # the shipped headline suite policy is that run
        assert read_run_config(shipped_dear) == dear
        assert load_policy(shipped_dear).env == dear.env
    # The stairs experiment is the fall experiment with the stairs drawn twice as often, nothing else.
    stairs = load_config(str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall_stairs.yaml"))
    cur = stairs.env.terrain.curriculum
    assert dict(zip(cur.kinds, cur.weights, strict=True)) == {
        "bumps": 1.0,
        "blocks": 1.0,
        "stairs_up": 2.0,
        "stairs_down": 2.0,
        "slopes": 1.0,
    }
    assert dear.env.terrain.curriculum.weights is None
    assert stairs.env.replace(terrain_curriculum=replace(cur, weights=None)) == dear.env
    assert stairs.to_dict() | {"env": None} == dear.to_dict() | {"env": None}
    # The footholds experiment is the fall experiment with foothold heights (the defaults), nothing else.
    from quadctl.footholds import Footholds

    feet = load_config(str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall_footholds.yaml"))
    assert feet.env.footholds == Footholds() and dear.env.footholds is None
    assert feet.env.replace(footholds=None) == dear.env
    assert feet.to_dict() | {"env": None} == dear.to_dict() | {"env": None}
    both = load_config(str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall_footholds_stairs.yaml"))
    assert both.env.terrain.curriculum == stairs.env.terrain.curriculum  # the stairs experiment's weights
    assert both.env.replace(terrain_curriculum=dear.env.terrain.curriculum) == feet.env
    assert both.to_dict() | {"env": None} == feet.to_dict() | {"env": None}
    # The fall x4 experiment is the footholds-stairs one with the fall penalty four times dearer, nothing else.
    fall4 = load_config(
        str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall_footholds_stairs_fall1m.yaml")
    )
    assert dict(fall4.env.reward_weights) == {"fall": -1_000_000.0}
    assert fall4.env.replace(reward_weights=dear.env.reward_weights) == both.env
    assert fall4.to_dict() | {"env": None} == both.to_dict() | {"env": None}
    # ... and the fall x2 one the same with -500,000 (its run is not shipped).
    fall2 = load_config(
        str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall_footholds_stairs_fall500k.yaml")
    )
    assert dict(fall2.env.reward_weights) == {"fall": -500_000.0}
    assert fall2.env.replace(reward_weights=dear.env.reward_weights) == both.env
    assert fall2.to_dict() | {"env": None} == both.to_dict() | {"env": None}
    # The smooth-ground experiment is the fall x4 one with falls on bumps and slopes at -250,000, nothing else.
    smooth = load_config(
        str(REPO_ROOT / "training/experiments/curriculum_perceptive_z_fall_footholds_stairs_fall1m_smooth250k.yaml")
    )
    assert smooth.env.reward_weights_by_kind == (
        ("bumps", (("fall", -250_000.0),)),
        ("slopes", (("fall", -250_000.0),)),
    )
    assert smooth.env.replace(reward_weights_by_kind=()) == fall4.env
    assert smooth.to_dict() | {"env": None} == fall4.to_dict() | {"env": None}
    assert (
        smooth.env.weights_for_kind("slopes").fall == -250_000.0 and smooth.env.weights_for_kind("blocks").fall == -1e6
    )
    # The sideways experiment is the smooth-ground one with the lateral-speed penalty at -1,000, nothing else.
    sideways = load_config(
        str(
            REPO_ROOT
            / "training/experiments/curriculum_perceptive_z_fall_footholds_stairs_fall1m_smooth250k_lat1k.yaml"
        )
    )
    assert dict(sideways.env.reward_weights) == {"fall": -1_000_000.0, "lateral": -1_000.0}
    assert sideways.env.replace(reward_weights=fall4.env.reward_weights) == smooth.env
    assert sideways.to_dict() | {"env": None} == smooth.to_dict() | {"env": None}
    slopes = sideways.env.weights_for_kind("slopes")
    assert (slopes.fall, slopes.lateral) == (-250_000.0, -1_000.0)  # the kind's fall on top of the lateral term
    footholds_policies = (
        ("adaptive_suite_footholds", feet),
        ("adaptive_suite_footholds_stairs", both),
        ("adaptive_suite_footholds_stairs_fall1m", fall4),
        ("adaptive_suite_footholds_stairs_fall1m_smooth250k", smooth),
        ("adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k", sideways),
        ("adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed1", replace(sideways, seed=1)),
        ("adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed2", replace(sideways, seed=2)),
    )
    for folder, recipe in footholds_policies:
        shipped_feet = REPO_ROOT / "policies" / folder
        if (shipped_feet / "policy" / "env.json").is_file():  # each shipped footholds policy is its run
            assert read_run_config(shipped_feet) == recipe
            assert load_policy(shipped_feet).env == recipe.env
    # The side-step recipe's runs were chosen with --confirm 5: each ships its confirmation's pick.
    distance_key = _script("select_checkpoint").distance_key
    for folder, _ in footholds_policies[-3:]:
        shipped_feet = REPO_ROOT / "policies" / folder
        if (shipped_feet / "policy" / "source.json").is_file():
            record = json.loads((shipped_feet / "selection.json").read_text())
            pick = record["confirmation"]["chosen"]
            assert len(record["confirmation"]["rows"]) == 5 and pick == min(
                record["confirmation"]["rows"], key=distance_key
            )
            assert record["chosen"]["checkpoint"] == pick["checkpoint"]
            assert json.loads((shipped_feet / "policy" / "source.json").read_text())["checkpoint_step"] == pick["step"]
    # The deployable preset is the shipped deployable policy's recipe: offsets over the searched gait.
    deployable = load_config("deployable")
    from quadctl.gait import PARAM_NAMES, load_gait

    searched = load_gait(REPO_ROOT / "gaits" / "search" / "bumps_L4.yaml")
    assert deployable.env.param_action == "offset"
    assert [getattr(deployable.env.gait, n) for n in PARAM_NAMES] == [getattr(searched, n) for n in PARAM_NAMES]
    shipped = REPO_ROOT / "policies" / "deployable"
    if (shipped / "policy" / "env.json").is_file():
        assert read_run_config(shipped) == deployable  # the run's whole configuration
        assert load_policy(shipped).env == deployable.env


SHIPPED = REPO_ROOT / "policies" / "adaptive_gait"


@pytest.mark.skipif(not (SHIPPED / "final_model.zip").is_file(), reason="no shipped policy in this checkout")
def test_shipped_policy_beats_the_baseline_on_held_out_terrain():
    from quadctl.envs import make_env
    from quadctl.evaluation import run_trial, zero_policy

    policy, env_config, *_ = load_policy(SHIPPED)
    seeds = [20_100, 20_101, 20_102]
    env = make_env(env_config.for_trials(17.0, seeds=tuple(seeds)))
    learned, base = [], []
    for i, s in enumerate(seeds):
        learned.append(run_trial(env, policy, seconds=17.0, seed=i, terrain_seed=s))
        base.append(run_trial(env, zero_policy(env), seconds=17.0, seed=i, terrain_seed=s))
    # The claims checked here (the 20-trial evaluation of training/evaluate.py measures them in
    # full): it does not fall, and it walks at least twice as far as the baseline on the same trials.
    assert not any(t.fell for t in base)
    assert not any(t.fell for t in learned)
    assert np.mean([t.distance for t in learned]) >= 2.0 * np.mean([t.distance for t in base])


def _script(name):
    return load_script(f"training/{name}.py")


def test_checkpoint_selection_rule():
    choose = _script("select_checkpoint").choose
    rows = [
        {"step": 1, "falls": 0, "distance_mean": 20.0},
        {"step": 2, "falls": 1, "distance_mean": 30.0},
        {"step": 3, "falls": 0, "distance_mean": 25.0},
        {"step": 4, "falls": 0, "distance_mean": 25.0},
    ]
    assert choose(rows)["step"] == 4  # fewest falls, then distance, then the later step
    # --corner: falls in both trial sets count, then the distance at the corner decides.
    corner = _script("select_checkpoint").choose_corner
    rows = [
        {"step": 1, "falls": 0, "distance_mean": 20.0, "corner": {"falls": 0, "distance_mean": 9.0}},
        {"step": 2, "falls": 0, "distance_mean": 15.0, "corner": {"falls": 0, "distance_mean": 12.0}},
        {"step": 3, "falls": 0, "distance_mean": 18.0, "corner": {"falls": 1, "distance_mean": 14.0}},
    ]
    assert choose(rows)["step"] == 1 and corner(rows)["step"] == 2


def test_corner_selection_validates_at_the_hard_corner_of_the_training_randomisation(tmp_path):
    from quadctl.envs.randomization import Randomization
    from quadctl.errors import UsageError

    box = Randomization(friction=(0.4, 1.2), servo_gain=(0.7, 1.1), latency_steps=(0, 2), obs_noise=1.0)
    env = EnvConfig(
        observation="proprio",
        terrain=TerrainConfig(world=None, level=2, seeds=(0, 1)),
        episode_seconds=2.0,
        randomize=True,
        randomization=box,
    )
    run_dir = tmp_path / "run"
    train(TrainConfig(**{**TINY, "env": env}), run_dir, progress_bar=False)  # TINY's run, randomised
    select = _script("select_checkpoint")
    argv = [str(run_dir), "--trials", "2", "--seconds", "1.0"]
    assert select.main(argv) == 0  # the default rule first: its record cannot be reused with --corner
    with pytest.raises(UsageError, match="ranked by another rule"):
        select.main.__wrapped__([*argv, "--corner", "--reuse"])
    assert select.main([*argv, "--corner"]) == 0
    record = json.loads((run_dir / "selection.json").read_text())
    assert record["rule"] == select.CORNER_RULE
    assert record["chosen"] == select.choose_corner(record["rows"])
    for row in record["rows"]:
        assert row["corner"]["trials"] == row["trials"] == 2
        assert row["corner"]["distance_mean"] != row["distance_mean"]  # other trials: friction 0.4, kp 0.7, 40 ms
    assert select.main([*argv, "--corner", "--reuse"]) == 0
    assert json.loads((run_dir / "selection.json").read_text()) == record


def test_corner_selection_needs_a_randomised_run(tiny_run):
    from quadctl.errors import UsageError

    run_dir, _, _ = tiny_run
    with pytest.raises(UsageError, match="--corner needs a run trained under randomisation"):
        _script("select_checkpoint").main.__wrapped__([str(run_dir), "--trials", "2", "--corner"])


def test_checkpoint_selection_evaluates_every_checkpoint_and_exports(tiny_run, tmp_path):
    import shutil

    run_dir, _, _ = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    out = tmp_path / "policy"
    rc = _script("select_checkpoint").main([str(copy), "--trials", "2", "--seconds", "0.5", "--export", str(out)])
    assert rc == 0
    record = json.loads((copy / "selection.json").read_text())
    assert [r["checkpoint"] for r in record["rows"]] == ["step_0000001024", "step_0000002048"]
    assert record["validation_terrain_seeds"] == [10_000, 10_001]
    chosen = copy / "checkpoints" / record["chosen"]["checkpoint"]
    assert (out / "final_model.zip").read_bytes() == (chosen / "model.zip").read_bytes()
    assert (out / "vec_normalize.pkl").read_bytes() == (chosen / "vec_normalize.pkl").read_bytes()
    assert (out / "config.yaml").is_file() and json.loads((out / "selection.json").read_text()) == record
    training_command, selection_command = (out / "command.txt").read_text().splitlines()
    assert training_command == (copy / "command.txt").read_text().strip()
    assert "select_checkpoint" in selection_command and "--export" in selection_command
    LoadedPolicy(out / "final_model.zip", out / "vec_normalize.pkl")  # loads as a whole policy


def test_confirmation_reruns_the_shortlist_on_fresh_validation_trials(tiny_run, tmp_path):
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(tiny_run[0], copy)
    select = _script("select_checkpoint")
    assert select.main([str(copy), "--trials", "2", "--seconds", "0.5", "--confirm", "2"]) == 0
    record = json.loads((copy / "selection.json").read_text())
    confirmation = record["confirmation"]
    assert record["validation_terrain_seeds"] == [10_000, 10_001]
    assert confirmation["validation_terrain_seeds"] == [10_002, 10_003]  # the next validation seeds
    assert confirmation["reset_seed_start"] == select.RESET_SEED_START + 2
    first = {r["checkpoint"]: r for r in record["rows"]}
    assert sorted(r["checkpoint"] for r in confirmation["rows"]) == sorted(first)
    for row in confirmation["rows"]:
        assert row["trials"] == 2 and row["distance_mean"] != first[row["checkpoint"]]["distance_mean"]
    assert confirmation["chosen"] == select.choose(confirmation["rows"])
    assert record["chosen"] == first[confirmation["chosen"]["checkpoint"]]


def test_confirmation_decides_on_its_own_trials(tiny_run, tmp_path, monkeypatch):
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(tiny_run[0], copy)
    select = _script("select_checkpoint")
    calls = []

    def rows(env, sources, seeds, reset_start, seconds, executor, corner=None):
        # First set: the later checkpoint ahead (no fall); the confirmation: it falls, the other not.
        calls.append((seeds, reset_start, [s.name for s in sources]))
        falls = (
            {"step_0000001024": 1, "step_0000002048": 0}
            if seeds[0] == 10_000
            else {"step_0000001024": 0, "step_0000002048": 1}
        )
        return [
            {
                "trials": 2,
                "falls": falls[s.name],
                "left_terrain": 0,
                "distance_mean": 1.0,
                "distance_std": 0.0,
                "distance_min": 1.0,
            }
            for s in sources
        ]

    monkeypatch.setattr(select, "validation_rows", rows)
    assert select.main([str(copy), "--trials", "2", "--confirm", "2"]) == 0
    record = json.loads((copy / "selection.json").read_text())
    assert calls[1][:2] == ([10_002, 10_003], select.RESET_SEED_START + 2)
    assert calls[1][2] == ["step_0000002048", "step_0000001024"]  # the shortlist in the rule's order
    assert select.choose(record["rows"])["checkpoint"] == "step_0000002048"
    assert record["chosen"]["checkpoint"] == record["confirmation"]["chosen"]["checkpoint"] == "step_0000001024"
    assert select.main([str(copy), "--trials", "2", "--confirm", "1"]) == 0  # a shortlist of one keeps the first pick
    assert json.loads((copy / "selection.json").read_text())["chosen"]["checkpoint"] == "step_0000002048"


def test_validate_policies_ranks_policies_on_the_same_fresh_trials(tiny_run, tmp_path, capsys):
    import shutil

    from quadctl.parallel import LocalExecutor
    from quadctl.training.fanout import validation_rows

    run_dir, config, _ = tiny_run
    early = tmp_path / "early"  # the first checkpoint as an exported policy: its policy/ and the run's config
    shutil.copytree(run_dir / "checkpoints" / "step_0000001024" / "policy", early / "policy")
    shutil.copy(run_dir / "config.yaml", early / "config.yaml")
    validate = _script("validate_policies")
    out = tmp_path / "validation.json"
    argv = [str(run_dir), str(early), "--trials", "2", "--seconds", "0.5", "--json", str(out)]
    assert validate.main(argv) == 0
    record = json.loads(out.read_text())
    assert record["validation_terrain_seeds"] == [10_040, 10_041] and record["reset_seed_start"] == 5_040
    rows = {r["policy"]: r for r in record["rows"]}
    assert record["ranked"] == sorted(rows, key=lambda p: rank_key(rows[p]))
    direct = validation_rows(config.env, [early], [10_040, 10_041], 5_040, 0.5, LocalExecutor())
    assert rows[str(early)]["distance_mean"] == direct[0]["distance_mean"]
    assert rows[str(early)]["distance_mean"] != rows[str(run_dir)]["distance_mean"]  # two policies, two rows
    with pytest.raises(ConfigError, match="one per source"):
        validation_rows([config.env], [early, run_dir], [10_040], 5_040, 0.5, LocalExecutor())
    capsys.readouterr()
    assert validate.main([str(run_dir), str(run_dir)]) == 2
    assert validate.main([str(run_dir), "--seed-start", "0", "--trials", "2"]) == 2
    first, second = capsys.readouterr().err.splitlines()
    assert "named twice" in first
    assert "--seed-start = [0, 1] is invalid; allowed: validation seeds 10000..19999" in second


def test_checkpoint_selection_refuses_training_seeds(tiny_run, capsys):
    run_dir, _, _ = tiny_run
    assert _script("select_checkpoint").main([str(run_dir), "--seed-start", "0", "--trials", "2"]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert "--seed-start = [0, 1] is invalid; allowed: validation seeds 10000..19999" in line


def test_obs_study_compares_training_and_unseen_terrain(tiny_run, tmp_path):
    run_dir, config, _ = tiny_run
    out = tmp_path / "study.json"
    rc = _script("obs_study").main([str(run_dir), "--trials", "2", "--seconds", "0.5", "--json", str(out)])
    assert rc == 0
    (run,) = json.loads(out.read_text())["runs"]
    assert run["observation"] == config.env.observation
    assert [r["terrain"] for r in run["rows"]] == ["training terrain", "unseen terrain"]
    assert all(r["trials"] == 2 for r in run["rows"])
    ratio = run["rows"][1]["distance_mean"] / run["rows"][0]["distance_mean"]
    assert run["unseen_over_training_distance"] == pytest.approx(ratio)


def test_tiny_run_on_the_batched_environment_writes_a_run_and_resumes(tmp_path):
    config = TrainConfig(**{**TINY, "vec_env": "batched", "n_envs": 4, "n_steps": 128, "threads": 2})
    run_dir = tmp_path / "batched"
    summary = train(config, run_dir, progress_bar=False)
    assert summary["env_steps"] == 2048
    assert latest_checkpoint(run_dir).name == "step_0000002048"
    assert TrainConfig.from_dict(yaml.safe_load((run_dir / "config.yaml").read_text())).vec_env == "batched"
    timing = json.loads((run_dir / "timing.json").read_text())
    assert timing["curve"] and all(np.isfinite(r["ep_length_s_mean"]) or r["episodes"] == 0 for r in timing["curve"])
    # Episodes of 2 s end within the run: VecMonitor reports them.
    assert any(r["episodes"] > 0 for r in timing["curve"])
    summary = train(config.with_overrides(total_timesteps=2560), run_dir, resume=True, extend=True, progress_bar=False)
    assert summary["env_steps"] == 2560


def test_torch_runs_on_one_thread_while_the_batched_environment_steps_and_on_the_runs_threads_for_updates(
    tmp_path, monkeypatch
):
    import torch
    from stable_baselines3 import PPO

    from quadctl.envs.batched import BatchedWalkVecEnv

    seen = {"step": set(), "train": set()}
    step_wait, ppo_train = BatchedWalkVecEnv.step_wait, PPO.train

    def counted_step_wait(self):
        seen["step"].add(torch.get_num_threads())
        return step_wait(self)

    def counted_train(self):
        seen["train"].add(torch.get_num_threads())
        return ppo_train(self)

    monkeypatch.setattr(BatchedWalkVecEnv, "step_wait", counted_step_wait)
    monkeypatch.setattr(PPO, "train", counted_train)
    before = torch.get_num_threads()
    try:
        config = TrainConfig(**{**TINY, "vec_env": "batched", "n_envs": 4, "n_steps": 128, "threads": 2})
        train(config.with_overrides(total_timesteps=1024), tmp_path / "batched", progress_bar=False)
        assert seen == {"step": {1}, "train": {2}}
        seen = {"step": set(), "train": set()}
        train(TrainConfig(**{**TINY, "total_timesteps": 1024}), tmp_path / "dummy", progress_bar=False)
        assert seen["train"] == {1}  # DummyVecEnv: one thread throughout
    finally:
        torch.set_num_threads(before)


@pytest.mark.slow
def test_one_torch_thread_while_collecting_leaves_a_batched_run_bitwise_unchanged(tmp_path, monkeypatch):
    """The rollout's thread count changes no bit of a run with the batched preset's 128 environments
    (torch's forwards of 128 observations give the same bits on 1 and 2 threads; the model is built
    and updated on the run's threads either way). Slow: two runs of 128 environments."""
    import torch

    import quadctl.training.loop as loop
    from quadctl.policy_format import read_policy_dir

    config = load_config("adaptive_batched").with_overrides(
        total_timesteps=2048, n_steps=4, checkpoint_every=1024, eval_every=1024, eval_terrain_seeds=(10_000,),
        eval_seconds=1.0, threads=2,
    )  # fmt: skip
    before = torch.get_num_threads()
    try:
        train(config, tmp_path / "phases", progress_bar=False)
        monkeypatch.setattr(loop, "torch_threads", lambda c: (2, 2))  # 0.16.0: two threads throughout
        train(config, tmp_path / "fixed", progress_bar=False)
    finally:
        torch.set_num_threads(before)
    phases = read_policy_dir(tmp_path / "phases" / "policy").weights
    fixed = read_policy_dir(tmp_path / "fixed" / "policy").weights
    assert phases.keys() == fixed.keys()
    for name, w in phases.items():
        np.testing.assert_array_equal(w, fixed[name])


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (
            "total_timesteps: [\n",
            r"bad\.yaml: YAML syntax error at line 2, column 1: .*allowed: a YAML mapping of TrainConfig",
        ),
        (b"\xff\xfe\x00", r"bad\.yaml: not UTF-8 text \(byte 0 is 0xff\)"),
        ("- 1\n", r"bad\.yaml: holds a list at the top level"),
        ("", r"bad\.yaml: holds empty"),
        ("total_timestep: 100\n", r"TrainConfig\.total_timestep = 100 is invalid; allowed: one of \['batch_size'"),
        ("seed: 1.5\n", r"TrainConfig\.seed = 1\.5 is invalid; allowed: an integer in \[0, 2147483647\]"),
        ("n_envs: true\n", r"TrainConfig\.n_envs = True is invalid; allowed: an integer in \[1, inf\]"),
        ("learning_rate: '1e-3'\n", r"TrainConfig\.learning_rate = '1e-3' is invalid; allowed: a finite number"),
        ("gamma: .nan\n", r"TrainConfig\.gamma = nan is invalid"),
        ("net_arch: '64'\n", r"TrainConfig\.net_arch = '64' is invalid; allowed: a list of integers"),
        ("env: {action: walk}\n", r"unknown action mode 'walk'; valid: adaptive, residual"),
    ],
)
def test_training_configuration_files_are_checked_at_the_door(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content) if isinstance(content, bytes) else path.write_text(content)
    with pytest.raises((ConfigError, UnknownNameError), match=message):
        load_config(path)


def test_a_configuration_path_that_is_a_directory_or_missing_is_named(tmp_path):
    with pytest.raises(ConfigError, match=rf"{tmp_path}: is a directory, not a file; allowed: a YAML mapping"):
        load_config(tmp_path)
    with pytest.raises(ConfigError, match=r"runs/nope/config\.yaml: no such file"):
        load_config("runs/nope/config.yaml")
    with pytest.raises(CheckpointError, match=r"nope: no such run or policy directory"):
        read_run_config(tmp_path / "nope")


def test_evaluate_baseline_walks_the_policys_robot_and_course():
    from quadctl.envs.config import EnvConfig

    evaluate = _script("evaluate")
    go1 = evaluate.baseline_env(None, load_config("go1").env)
    assert go1.robot == "go1" and go1.gait is None
    assert (go1.terrain.kind, go1.terrain.x_max, go1.terrain.half_width) == ("bumps", 40.0, 2.0)
    assert evaluate.baseline_env(None, None) == EnvConfig()
    # The reference comparison's baseline is unchanged: the adaptive policy's course is the default one.
    adaptive = evaluate.baseline_env(None, load_config("adaptive").env)
    assert adaptive.for_trials(17.0, seeds=(20_000,)) == EnvConfig().for_trials(17.0, seeds=(20_000,))
