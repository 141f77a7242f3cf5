"""DAgger distillation of per-kind teachers into one student (quadctl.training.distill)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml
from conftest import REPO_ROOT, load_script

from quadctl.envs.config import EnvConfig
from quadctl.envs.height_scan import HeightScan
from quadctl.errors import ConfigError, UsageError
from quadctl.fileio import sha256_file
from quadctl.policy_format import WEIGHTS_FILE, read_policy_dir
from quadctl.policy_format.actor import TorchPolicy, load_torch_policy
from quadctl.training import load_policy, read_run_config
from quadctl.training.distill import (
    DistillConfig,
    DistillFile,
    check_teacher_env,
    distill,
    label,
    teachers_from_validation,
)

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
    got = label(teachers, KINDS, ids, obs)
    blocks = ids == KINDS.index("blocks")
    assert blocks.any() and (~blocks).any()
    # (a batch of another size may round the last float32 bits differently: other kernels)
    np.testing.assert_allclose(got[blocks], teachers["blocks"].batch(obs[blocks]), atol=1e-5)
    np.testing.assert_allclose(got[~blocks], teachers["bumps"].batch(obs[~blocks]), atol=1e-5)
    assert np.abs(got[blocks] - teachers["bumps"].batch(obs[blocks])).max() > 1e-3  # the teachers differ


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


@pytest.mark.parametrize(
    "name, seed",
    [("adaptive_suite_distilled", 0), ("adaptive_suite_distilled_seed1", 1), ("adaptive_suite_distilled_seed2", 2)],
)
def test_the_shipped_students_are_their_recipes_picks(name, seed):
    shipped = REPO_ROOT / "policies" / name
    spec = DistillFile.read(SUITE)
    data = read_policy_dir(shipped / "policy")
    assert data.env == spec.env and data.layout.net_arch == spec.config.net_arch
    record = json.loads((shipped / "distill.json").read_text())
    assert record["config"] == replace(spec.config, seed=seed).to_dict()
    assert len(record["iterations"]) == spec.config.iterations
    # its teachers are the recipe's, unchanged since (weights digests)
    for kind, teacher in spec.teachers.items():
        digest = record["teachers"][kind]
        assert digest["policy"] == teacher == data.source["distilled_from"][kind]["policy"]
        assert digest["weights_sha256"] == sha256_file(REPO_ROOT / teacher / "policy" / WEIGHTS_FILE)
    # the pick: first by the rule among the last five iterations on the selection trials (10000+)
    selection = json.loads((shipped / "selection.json").read_text())
    assert selection["validation_terrain_seeds"][0] == 10_000 and selection["reset_seed_start"] == 5_000
    names = [row["policy"].rsplit("/", 1)[-1] for row in selection["rows"]]
    assert names == [f"iter_{i:03d}" for i in range(15, 20)]
    best = min(selection["rows"], key=lambda r: (r["falls"], -r["distance_mean"]))
    assert selection["ranked"][0] == best["policy"]
    assert (
        best["policy"]
        == f"runs/{'distill_suite' + (f'_seed{seed}' if seed else '')}/iterations/iter_{data.source['iteration']:03d}"
    )
