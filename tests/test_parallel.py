"""Fan-out of training seeds, evaluation rows and checkpoints: locally and on a local Ray instance."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import tarfile
from dataclasses import asdict

import numpy as np
import pytest
import yaml
from conftest import REPO_ROOT

from quadctl.envs import EnvConfig, TerrainConfig
from quadctl.errors import CheckpointError, ConfigError
from quadctl.evaluation import evaluate_row, trial_specs
from quadctl.parallel import LocalExecutor, ProcessExecutor, make_executor, pack_directory, unpack_directory
from quadctl.training import TrainConfig
from quadctl.training.fanout import RowJob, evaluate_rows, train_seeds

TINY = dict(
    env=EnvConfig(terrain=TerrainConfig(world=None, seeds=(0, 1)), episode_seconds=2.0, randomize=True),
    total_timesteps=1024,
    n_envs=2,
    n_steps=256,
    batch_size=256,
    n_epochs=1,
    checkpoint_every=1024,
    eval_every=1024,
    eval_terrain_seeds=(10_000,),
    eval_seconds=0.5,
    net_arch=(8,),
)


def test_local_executor_keeps_job_order():
    assert LocalExecutor().map(abs, [-3, 1, -2]) == [3, 1, 2]
    assert isinstance(make_executor(None), LocalExecutor)


def test_packed_directories_round_trip_and_refuse_escapes(tmp_path):
    src = tmp_path / "run"
    (src / "checkpoints" / "step_1").mkdir(parents=True)
    (src / "config.yaml").write_text("a: 1\n")
    (src / "checkpoints" / "step_1" / "model.zip").write_bytes(b"\x00\x01")
    out = unpack_directory(pack_directory(src), tmp_path / "copy")
    assert (out / "config.yaml").read_text() == "a: 1\n"
    assert (out / "checkpoints" / "step_1" / "model.zip").read_bytes() == b"\x00\x01"
    # A member that would land outside the directory is refused (tarfile's "data" filter).
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        info = tarfile.TarInfo("../escape.txt")
        info.size = 1
        tar.addfile(info, io.BytesIO(b"x"))
    with pytest.raises(tarfile.OutsideDestinationError):
        unpack_directory(buf.getvalue(), tmp_path / "victim")
    assert not (tmp_path / "escape.txt").exists()


def test_seeds_train_as_separate_runs_locally(tmp_path):
    runs = train_seeds(TrainConfig(**TINY), [3, 4], tmp_path, "tiny", "python test", LocalExecutor())
    assert [r.name for r in runs] == ["tiny-seed3", "tiny-seed4"]
    for run, seed in zip(runs, (3, 4), strict=True):
        config = TrainConfig.from_dict(yaml.safe_load((run / "config.yaml").read_text()))
        assert config.seed == seed and (run / "final_model.zip").is_file()
        assert (run / "command.txt").read_text().strip() == "python test"
    # Again under the same name: refused before any seed trains, on either path (a Ray task's run
    # would come back packed and be unpacked over the one there).
    model = (runs[0] / "final_model.zip").read_bytes()

    class Elsewhere:  # an executor that is not this process's (Ray's path), running in it
        def map(self, fn, items, cpus_per_job=1):
            return [fn(item) for item in items]

    for executor in (LocalExecutor(), Elsewhere()):
        with pytest.raises(CheckpointError, match=r"tiny-seed3.*tiny-seed4.*allowed: another --name"):
            train_seeds(TrainConfig(**TINY), [3, 4], tmp_path, "tiny", "python again", executor)
    assert (runs[0] / "final_model.zip").read_bytes() == model
    assert (runs[0] / "command.txt").read_text().strip() == "python test"


def test_row_jobs_give_the_rows_of_a_direct_evaluation():
    env = EnvConfig().for_trials(2.0, seeds=(10_000, 10_001))
    specs = trial_specs([10_000, 10_001], 2, 5000)
    direct, _ = evaluate_row(env, None, specs, 2.0, "Baseline", "validation")
    ((row, trials),) = evaluate_rows(
        [RowJob(env.to_dict(), None, specs, 2.0, "Baseline", "validation")], LocalExecutor()
    )
    # The same numbers (NaN fields, such as a completion rate without a finish line, compare equal here).
    np.testing.assert_equal(asdict(row), asdict(direct))
    assert len(trials) == 2


def test_worker_processes_give_the_rows_of_this_process_in_job_order():
    env = EnvConfig().for_trials(1.0, seeds=(10_000, 10_001))
    jobs = [
        RowJob(env.to_dict(), None, trial_specs([seed], 1, 5000), 1.0, "Baseline", f"validation {seed}")
        for seed in (10_000, 10_001, 10_000)
    ]
    here = evaluate_rows(jobs, LocalExecutor())
    executor = make_executor(None, workers=2)
    assert isinstance(executor, ProcessExecutor) and isinstance(make_executor(None, workers=1), LocalExecutor)
    try:
        there = evaluate_rows(jobs, executor)
    finally:
        executor.shutdown()
    assert [r.terrain for r, _ in there] == [f"validation {s}" for s in (10_000, 10_001, 10_000)]
    for (a, ta), (b, tb) in zip(here, there, strict=True):
        np.testing.assert_equal(asdict(a), asdict(b))  # bitwise: each job is deterministic in its data
        np.testing.assert_equal([asdict(t) for t in ta], [asdict(t) for t in tb])
    assert asdict(there[0][0])["distance_mean"] != asdict(there[1][0])["distance_mean"]  # different terrains
    with pytest.raises(ConfigError, match="workers = 0"):
        ProcessExecutor(0)
    with pytest.raises(ConfigError, match="1 with Ray"):
        make_executor("local", workers=2)


def test_train_ppo_seeds_on_a_local_ray_instance(tmp_path):
    pytest.importorskip("ray")
    cmd = [
        sys.executable,
        str(REPO_ROOT / "training" / "train_ppo.py"),
        "--config",
        "quick",
        "--seeds",
        "2",
        "--ray",
        "--runs-dir",
        str(tmp_path),
        "--name",
        "quick",
    ]
    subprocess.run(cmd, check=True, cwd=tmp_path, timeout=600)
    for seed in (0, 1):
        run = tmp_path / f"quick-seed{seed}"
        config = TrainConfig.from_dict(yaml.safe_load((run / "config.yaml").read_text()))
        assert config.seed == seed and config.threads == 1
        timing = json.loads((run / "timing.json").read_text())
        assert timing["complete"] and timing["env_steps"] >= config.total_timesteps
        assert (run / "final_model.zip").is_file() and (run / "vec_normalize.pkl").is_file()
        assert sorted(p.name for p in (run / "checkpoints").iterdir())[-1] == "step_0000020480"
        assert "--seeds 2 --ray" in (run / "command.txt").read_text()
