"""DAgger distillation of per-kind teachers into one student (quadctl.training.distill)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import REPO_ROOT, load_script

from quadctl.envs.batched import BatchedWalkVecEnv
from quadctl.envs.command_sampling import CommandSampling
from quadctl.envs.config import EnvConfig
from quadctl.envs.height_scan import HeightScan
from quadctl.envs.randomization import Randomization
from quadctl.errors import ConfigError, UsageError
from quadctl.fileio import sha256_file
from quadctl.gait import GaitParams, load_gait
from quadctl.policy_format import WEIGHTS_FILE, read_policy_dir
from quadctl.policy_format.actor import TorchPolicy, load_torch_policy
from quadctl.suite_report import FOOTHOLD_ROW
from quadctl.training import load_policy, read_run_config
from quadctl.training.distill import (
    DistillConfig,
    DistillFile,
    GaitTeacher,
    check_teacher_env,
    distill,
    gait_teachers_from_suite,
    label,
    member_teachers,
    teacher_table,
    teachers_from_validation,
)
from quadctl.training.fanout import rank_key

SUITE = REPO_ROOT / "training" / "experiments" / "distill_suite.yaml"
FALL4 = REPO_ROOT / "policies" / "adaptive_suite_footholds_stairs_fall1m"
SEED1 = REPO_ROOT / "policies" / "adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed1"
KINDS = ("bumps", "blocks", "stairs_up", "stairs_down", "slopes")
TINY = DistillConfig(
    iterations=2, steps_per_iteration=12, n_envs=4, threads=1, net_arch=(32,), gradient_steps=150, batch_size=64
)


def _env() -> EnvConfig:
    return EnvConfig.from_dict(yaml.safe_load(SUITE.read_text())["env"])


def _teachers() -> dict[str, TorchPolicy]:
    a, b = load_torch_policy(FALL4 / "policy"), load_torch_policy(SEED1 / "policy")
    return {k: (b if k == "blocks" else a) for k in KINDS}


def _row(policy: str, per_kind: dict[str, tuple[int, float]]) -> dict:
    return {
        "policy": policy,
        "per_terrain": {f"validation {k} L3": {"falls": f, "distance_mean": d} for k, (f, d) in per_kind.items()},
    }


def test_teachers_are_picked_per_kind_by_the_rule():
    record = {
        "rows": [
            _row("A", {"bumps": (0, 20.0), "blocks": (2, 15.0), "slopes": (0, 5.0)}),
            _row("B", {"bumps": (0, 21.0), "blocks": (1, 3.0), "slopes": (0, 5.0)}),
        ]
    }
    # bumps: same falls, B farther; blocks: B falls less though it walks less; slopes: a tie keeps A.
    assert teachers_from_validation(record, ("bumps", "blocks", "slopes")) == {
        "bumps": "B",
        "blocks": "B",
        "slopes": "A",
    }
    with pytest.raises(ConfigError, match="stairs_up"):
        teachers_from_validation(record, ("bumps", "stairs_up"))


def test_a_teacher_must_observe_and_act_as_the_student_does():
    student = _env()
    teacher = read_policy_dir(FALL4 / "policy").env
    check_teacher_env("bumps", teacher, student)  # other rewards and curriculum weights: allowed
    scan = student.height_scan
    other = replace(teacher, height_scan=HeightScan(x=scan.x[:-1], y=scan.y, clip=scan.clip))
    with pytest.raises(ConfigError, match="height_scan"):
        check_teacher_env("bumps", other, student)
    with pytest.raises(ConfigError, match="residual_scale_z"):
        check_teacher_env("bumps", replace(teacher, residual_scale_z=0.01), student)


def test_the_experiment_file_is_checked_at_the_door(tmp_path):
    data = yaml.safe_load(SUITE.read_text())
    spec = DistillFile.read(SUITE)
    assert spec.config.net_arch == (256, 256) and spec.env.terrain.curriculum.start_level == 5
    assert set(spec.teachers) == set(KINDS)
    record = {"rows": [_row(str(FALL4), {k: (1, 5.0) for k in KINDS}), _row(str(SEED1), {"blocks": (0, 2.0)})]}
    (tmp_path / "record.json").write_text(json.dumps(record))
    path = tmp_path / "from.yaml"
    path.write_text(yaml.safe_dump(dict(data, teachers={"from": str(tmp_path / "record.json")})))
    assert DistillFile.read(path).teachers == {k: str(SEED1 if k == "blocks" else FALL4) for k in KINDS}
    for key, value, message in [
        ("teachers", {"ice": str(FALL4)}, "ice"),
        ("distill", {"iterations": 0}, "iterations"),
        ("distill", {"epochs": 3}, "epochs"),
        ("extra", 1, "extra"),
    ]:
        bad = dict(data, **{key: value})
        path = tmp_path / "bad.yaml"
        path.write_text(yaml.safe_dump(bad))
        with pytest.raises(ConfigError, match=message):
            DistillFile.read(path)


def test_labels_come_from_each_samples_own_teacher():
    teachers = _teachers()
    rng = np.random.default_rng(0)
    norm = teachers["bumps"].data.normalization
    obs = norm.mean + rng.normal(size=(40, norm.size)) * norm.std()
    ids = rng.integers(len(KINDS), size=40)
    unique, table = teacher_table(teachers, {}, KINDS, 5)
    assert len(unique) == 2 and (table == table[:, :1]).all()  # one teacher per kind, at every level
    got = label(unique, table[ids, 3], obs)
    blocks = ids == KINDS.index("blocks")
    assert blocks.any() and (~blocks).any()
    # (a batch of another size may round the last float32 bits differently: other kernels)
    np.testing.assert_allclose(got[blocks], teachers["blocks"].batch(obs[blocks]), atol=1e-5)
    np.testing.assert_allclose(got[~blocks], teachers["bumps"].batch(obs[~blocks]), atol=1e-5)
    assert np.abs(got[blocks] - teachers["bumps"].batch(obs[blocks])).max() > 1e-3  # the teachers differ


GAITS = REPO_ROOT / "gaits" / "search_footholds"


@pytest.mark.parametrize("layout", ["reference", "proprio with commands"])
def test_a_gait_teacher_steers_the_parameters_to_its_gait_and_holds_them(layout):
    env_config = _env()
    if layout != "reference":  # the parameters' entries sit after the proprio rows and the command
        env_config = replace(env_config, observation="proprio", commands=CommandSampling(), reward="tracking")
    gait = load_gait(GAITS / "stairs_down_L5.yaml")
    target = np.repeat(gait.as_array()[None], 2, 0)
    teacher = GaitTeacher(gait, env_config)
    env = BatchedWalkVecEnv(env_config, 2, 1)
    try:
        env.seed(7)
        obs = env.reset()
        start = env.controller.params.copy()
        np.testing.assert_allclose(teacher.params_in_force(obs), start, atol=1e-12)  # read back from obs
        assert np.abs(start - gait.as_array()).max() > 0.01
        exact = 0
        for _ in range(30):
            actions = teacher.batch(obs)
            assert (actions[:, 4:] == 0).all() and (np.abs(actions) <= 1).all()  # no foot residuals
            unclipped = np.abs(actions[:, :4]) < 1.0
            obs, *_ = env.step(actions)
            # an entry inside +-1 is the whole remaining step: the parameter lands on the gait's
            np.testing.assert_allclose(env.controller.params[unclipped], target[unclipped], rtol=0, atol=1e-6)
            exact += int(unclipped.sum())
        assert exact > 8
        np.testing.assert_allclose(env.controller.params, target, atol=1e-9)
        assert np.abs(teacher.batch(obs)[:, :4]).max() < 1e-6  # there: it holds them
    finally:
        env.close()


def test_each_environment_is_labelled_by_the_teacher_of_its_kind_and_level():
    env = BatchedWalkVecEnv(_env(), 8, 1)
    try:
        env.seed(3)
        env.reset()
        table = np.arange(5 * 6).reshape(5, 6)  # a distinct teacher index per (kind, level)
        kind_ids, teacher_ids = member_teachers(env, KINDS, table)
        specs = [t.spec for t in env.terrains]
        assert kind_ids.tolist() == [KINDS.index(s.kind) for s in specs]
        assert teacher_ids.tolist() == [6 * KINDS.index(s.kind) + s.level for s in specs]
        assert len({s.level for s in specs}) > 1 and len({s.kind for s in specs}) > 1  # the lookup is exercised
    finally:
        env.close()


def test_a_gait_teacher_refuses_what_the_action_cannot_reach():
    env_config = _env()
    with pytest.raises(
        ConfigError,
        match=r"GaitTeacher\.gait: cycle_time = 0\.9 is invalid; allowed: inside the gait ranges: "
        r"cycle_time in \[0\.24, 0\.8\]$",
    ):
        GaitTeacher(GaitParams(cycle_time=0.9), env_config)
    with pytest.raises(ConfigError, match=r"step_height, cycle_time = \[0\.2, 0\.9\] is invalid"):
        GaitTeacher(GaitParams(step_height=0.2, cycle_time=0.9), env_config)
    with pytest.raises(ConfigError, match="duty_factor"):
        GaitTeacher(GaitParams(duty_factor=0.6), env_config)
    with pytest.raises(ConfigError, match="delta"):
        GaitTeacher(GaitParams(), replace(env_config, param_action="offset"))
    late = replace(env_config, randomization=Randomization(latency_steps=(1, 2)))
    with pytest.raises(ConfigError, match="latency_steps"):
        GaitTeacher(GaitParams(), late)


def _cell(controller: str, kind: str, level: int, falls: int, distance: float) -> dict:
    return {"controller": controller, "kind": kind, "level": level, "falls": falls, "distance_mean": distance}


def test_gait_teachers_take_the_levels_where_the_gait_wins_by_the_rule(tmp_path):
    teachers = {"stairs_down": str(FALL4), "blocks": str(SEED1)}
    record = {
        "split": "validation",
        "policies": {"fall x4": str(FALL4 / "policy"), "seed 1": str(SEED1)},  # as the suite records them, or not
        "rows": [
            _cell("fall x4", "stairs_down", 4, 1, 6.0),
            _cell(FOOTHOLD_ROW, "stairs_down", 4, 1, 6.0),  # a tie keeps the policy
            _cell("fall x4", "stairs_down", 5, 5, 4.0),
            _cell(FOOTHOLD_ROW, "stairs_down", 5, 0, 3.0),  # fewer falls wins though it walks less
            _cell("seed 1", "blocks", 2, 0, 9.0),
            _cell(FOOTHOLD_ROW, "blocks", 2, 0, 9.5),  # same falls, farther
            _cell("seed 1", "stairs_down", 3, 0, 20.0),  # not the kind's teacher: ignored (it would beat the gait)
            _cell(FOOTHOLD_ROW, "stairs_down", 3, 0, 9.0),
            _cell("fall x4", "stairs_down", 3, 1, 8.0),
        ],
    }
    got = gait_teachers_from_suite(record, teachers, GAITS)
    assert got == {("stairs_down", 5): str(GAITS / "stairs_down_L5.yaml"), ("blocks", 2): str(GAITS / "blocks_L2.yaml"),
                   ("stairs_down", 3): str(GAITS / "stairs_down_L3.yaml")}  # fmt: skip
    with pytest.raises(ConfigError, match="validation"):
        gait_teachers_from_suite(dict(record, split="test"), teachers, GAITS)
    with pytest.raises(ConfigError, match="rows of"):
        gait_teachers_from_suite(record, {"bumps": str(SUITE)}, GAITS)
    with pytest.raises(ConfigError, match="rows of"):  # a teacher with no rows on its own kind
        gait_teachers_from_suite(record, {"slopes": str(SEED1)}, GAITS)
    with pytest.raises(ConfigError, match="gait file"):
        gait_teachers_from_suite(record, teachers, tmp_path)
    twice = dict(record, policies={**record["policies"], "again": str(FALL4)})
    with pytest.raises(ConfigError, match="each policy once"):
        gait_teachers_from_suite(twice, teachers, GAITS)
    with pytest.raises(ConfigError, match="one row per"):
        gait_teachers_from_suite(dict(record, rows=[*record["rows"], record["rows"][0]]), teachers, GAITS)
    unique, table = teacher_table(
        {k: load_torch_policy(Path(v) / "policy") for k, v in teachers.items()},
        {cell: GaitTeacher(load_gait(path), _env()) for cell, path in got.items()},
        ("blocks", "stairs_down"),
        5,
    )
    assert len(unique) == 5 and table[1, 5] != table[1, 4] == table[1, 0] and table[0, 2] != table[0, 1]
    with pytest.raises(ConfigError, match="gait_teachers"):
        teacher_table({"blocks": unique[0]}, {("slopes", 1): unique[1]}, ("blocks",), 5)


@pytest.fixture(scope="module")
def tiny_distill(tmp_path_factory):
    out = tmp_path_factory.mktemp("distill")
    env = _env()
    rows = distill(env, _teachers(), TINY, out)
    return env, out, rows


def test_distill_writes_every_iteration_as_a_loadable_student(tiny_distill):
    env, out, rows = tiny_distill
    assert [r["driver"] for r in rows] == ["teachers", "student"]
    assert [r["samples"] for r in rows] == [48, 96]
    assert rows[0]["student_error_before_fit"] == {}
    assert set(rows[1]["student_error_before_fit"]) <= set(KINDS) and rows[1]["student_error_before_fit"]
    for it in (0, 1):
        data = read_policy_dir(out / "iterations" / f"iter_{it:03d}" / "policy")
        assert data.env == env and data.layout.net_arch == (32,) and data.source["iteration"] == it
    # the fit gets far closer to the teachers' actions than iteration 0's student was on new data
    assert rows[1]["fit_loss"] < 0.25 * min(rows[1]["student_error_before_fit"].values())


def test_distill_is_deterministic_for_a_seed(tiny_distill, tmp_path):
    env, out, rows = tiny_distill
    again = distill(env, _teachers(), replace(TINY, iterations=1), tmp_path)
    first = read_policy_dir(out / "iterations" / "iter_000" / "policy").weights
    second = read_policy_dir(tmp_path / "iterations" / "iter_000" / "policy").weights
    assert again[0]["fit_loss"] == rows[0]["fit_loss"]
    for name, w in first.items():
        np.testing.assert_array_equal(w, second[name])


def test_the_student_drives_after_the_teacher_iterations(tiny_distill, tmp_path):
    env, _, rows = tiny_distill
    longer = distill(env, _teachers(), replace(TINY, teacher_iterations=2), tmp_path)
    assert [r["driver"] for r in longer] == ["teachers", "teachers"]
    assert longer[0]["fit_loss"] == rows[0]["fit_loss"]  # the same first iteration
    # the second iteration's data: the teachers' own states against the first student's
    assert longer[1]["student_error_before_fit"] != rows[1]["student_error_before_fit"]


def test_distill_refuses_a_kind_without_a_teacher(tmp_path):
    env = _env()
    teachers = _teachers()
    del teachers["slopes"]
    with pytest.raises(ConfigError, match="slopes"):
        distill(env, teachers, TINY, tmp_path)


def test_distill_script_writes_a_run_the_tools_take(tmp_path, capsys):
    data = yaml.safe_load(SUITE.read_text())
    data["teachers"] = {k: str(SEED1 if k == "blocks" else FALL4) for k in KINDS}
    data["distill"] = {**TINY.to_dict(), "iterations": 1, "gradient_steps": 5}
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(data))
    script = load_script("training/distill.py")
    assert script.main.__wrapped__(["--config", str(config), "--name", "d", "--runs-dir", str(tmp_path)]) == 0
    run = tmp_path / "d"
    record = yaml.safe_load((run / "distill.json").read_text())
    assert record["teachers"]["blocks"]["policy"] == str(SEED1) and len(record["iterations"]) == 1
    assert record["config"]["seed"] == 0
    assert read_run_config(run).env == DistillFile.read(config).env
    trained = load_policy(run)
    assert trained.source == "safe" and trained.data.source["distilled_from"]["bumps"]["policy"] == str(FALL4)
    with pytest.raises(UsageError, match="exists"):
        script.main.__wrapped__(["--config", str(config), "--name", "d", "--runs-dir", str(tmp_path)])
    assert (
        script.main.__wrapped__(["--config", str(config), "--name", "s", "--runs-dir", str(tmp_path), "--seed", "3"])
        == 0
    )
    seeded = yaml.safe_load((tmp_path / "s" / "distill.json").read_text())
    assert seeded["config"]["seed"] == 3 and seeded["iterations"][0]["fit_loss"] != record["iterations"][0]["fit_loss"]


GAITS_RECIPE = REPO_ROOT / "training" / "experiments" / "distill_suite_gaits.yaml"
WIDE_RECIPE = REPO_ROOT / "training" / "experiments" / "distill_suite_gaits_wide.yaml"
ONE_TEACHER_RECIPE = REPO_ROOT / "training" / "experiments" / "distill_suite_one_teacher.yaml"


@pytest.mark.parametrize(
    "recipe, name, seed",
    [
        (SUITE, "adaptive_suite_distilled", 0),
        (SUITE, "adaptive_suite_distilled_seed1", 1),
        (SUITE, "adaptive_suite_distilled_seed2", 2),
        (GAITS_RECIPE, "adaptive_suite_distilled_gaits", 0),
        (GAITS_RECIPE, "adaptive_suite_distilled_gaits_seed1", 1),
        (GAITS_RECIPE, "adaptive_suite_distilled_gaits_seed2", 2),
        (GAITS_RECIPE, "adaptive_suite_distilled_gaits_seed3", 3),
        (GAITS_RECIPE, "adaptive_suite_distilled_gaits_seed4", 4),
        (WIDE_RECIPE, "adaptive_suite_distilled_gaits_wide", 0),
        (WIDE_RECIPE, "adaptive_suite_distilled_gaits_wide_seed1", 1),
        (WIDE_RECIPE, "adaptive_suite_distilled_gaits_wide_seed2", 2),
        (ONE_TEACHER_RECIPE, "adaptive_suite_distilled_one_teacher", 0),
    ],
)
def test_the_shipped_students_are_their_recipes_picks(recipe, name, seed, monkeypatch):
    monkeypatch.chdir(REPO_ROOT)  # the recipes' paths are relative to the repository
    shipped = REPO_ROOT / "policies" / name
    spec = DistillFile.read(recipe)
    data = read_policy_dir(shipped / "policy")
    assert data.env == spec.env and data.layout.net_arch == spec.config.net_arch
    record = json.loads((shipped / "distill.json").read_text())
    assert record["config"] == replace(spec.config, seed=seed).to_dict()
    assert len(record["iterations"]) == spec.config.iterations
    # its teachers are the recipe's, unchanged since (weights digests; the gait files' digests)
    for kind, teacher in spec.teachers.items():
        digest = record["teachers"][kind]
        assert digest["policy"] == teacher == data.source["distilled_from"][kind]["policy"]
        assert digest["weights_sha256"] == sha256_file(REPO_ROOT / teacher / "policy" / WEIGHTS_FILE)
    gaits = record.get("gait_teachers", {})
    assert sorted(gaits) == sorted(f"{kind} L{level}" for kind, level in spec.gait_teachers)
    for (kind, level), path in spec.gait_teachers.items():
        assert gaits[f"{kind} L{level}"] == {"gait": path, "sha256": sha256_file(REPO_ROOT / path)}
    # the pick: first by the rule among the last five iterations on the selection trials (10000+)
    selection = json.loads((shipped / "selection.json").read_text())
    assert selection["validation_terrain_seeds"][0] == 10_000 and selection["reset_seed_start"] == 5_000
    names = [row["policy"].rsplit("/", 1)[-1] for row in selection["rows"]]
    assert names == [f"iter_{i:03d}" for i in range(15, 20)]
    best = min(selection["rows"], key=lambda r: (r["falls"], -r["distance_mean"]))
    assert selection["ranked"][0] == best["policy"]
    run = recipe.stem + (f"_seed{seed}" if seed else "")
    assert best["policy"] == f"runs/{run}/iterations/iter_{data.source['iteration']:03d}"


def test_distill_script_records_its_gait_teachers(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO_ROOT)  # the recipe's paths are relative to the repository
    data = yaml.safe_load(GAITS_RECIPE.read_text())
    data["distill"] = {**TINY.to_dict(), "iterations": 1, "gradient_steps": 5}
    config = tmp_path / "tiny_gaits.yaml"
    config.write_text(yaml.safe_dump(data))
    script = load_script("training/distill.py")
    assert script.main.__wrapped__(["--config", str(config), "--name", "g", "--runs-dir", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "g" / "distill.json").read_text())
    expected = {
        f"{kind} L{level}": {"gait": path, "sha256": sha256_file(REPO_ROOT / path)}
        for (kind, level), path in DistillFile.read(GAITS_RECIPE).gait_teachers.items()
    }
    assert len(expected) == 9 and record["gait_teachers"] == expected
    assert load_policy(tmp_path / "g").data.source["gait_teachers"] == expected


def test_the_wide_recipe_is_the_gait_recipe_with_a_wider_student(monkeypatch):
    monkeypatch.chdir(REPO_ROOT)  # the recipes' paths are relative to the repository
    gaits, wide = DistillFile.read(GAITS_RECIPE), DistillFile.read(WIDE_RECIPE)
    assert gaits.config.net_arch == (256, 256) and wide.config.net_arch == (512, 512)
    assert wide == replace(gaits, config=replace(gaits.config, net_arch=(512, 512)))


def test_the_one_teacher_recipe_is_the_gait_recipe_with_the_rules_one_teacher(monkeypatch):
    monkeypatch.chdir(REPO_ROOT)  # the recipes' paths are relative to the repository
    gaits, one = DistillFile.read(GAITS_RECIPE), DistillFile.read(ONE_TEACHER_RECIPE)
    assert one.env == gaits.env and one.config == gaits.config
    # the teacher: the first by the checkpoint rule over every kind of its validation record
    record = json.loads((REPO_ROOT / "training" / "experiments" / "validation_teachers_lat1k.json").read_text())
    assert record["validation_terrain_seeds"][0] == 10_060 and record["reset_seed_start"] == 5060
    assert len(record["rows"]) == 3
    first = min(record["rows"], key=rank_key)["policy"]
    assert set(one.teachers) == set(KINDS) and set(one.teachers.values()) == {first}
    # the gait teaches wherever it beats that teacher on the by-level record (validation terrain)
    kept = {(k, lv) for k in KINDS for lv in range(1, 6)} - set(one.gait_teachers)
    assert kept == {("blocks", 3), ("slopes", 1), ("slopes", 2), ("slopes", 3)} | {
        ("stairs_down", lv) for lv in range(1, 5)
    }
