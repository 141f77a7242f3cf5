"""Independent training and evaluation jobs, fanned out over an :mod:`quadctl.parallel` executor:
training seeds (:func:`train_seeds`), evaluation rows (:func:`evaluate_rows`) and checkpoint
validation (:func:`validation_rows`).

Every job carries its data: the configuration as a dictionary, a policy as the bytes of its
safe-format files (:mod:`quadctl.policy_format`: a worker verifies them and unpickles nothing);
a training job returns its whole run directory packed, which the caller unpacks into the usual
``runs/<name>/``. So the same code runs in this process (:class:`LocalExecutor`), on a local Ray
instance, or on a Ray cluster whose workers do not share this machine's disk.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import NamedTuple

import numpy as np

from quadctl.envs.config import EnvConfig
from quadctl.envs.randomization import Randomization
from quadctl.errors import CheckpointError, ConfigError
from quadctl.evaluation import RowSummary, TrialResult, TrialSpec, evaluate_row, trial_specs
from quadctl.parallel import Executor, LocalExecutor, pack_directory, unpack_directory, write_files
from quadctl.policy_format import MANIFEST_FILE, POLICY_DIR, PolicyData, read_verified
from quadctl.policy_format.actor import load_torch_policy
from quadctl.policy_format.manifest import manifest_bytes
from quadctl.training.config import TrainConfig
from quadctl.training.loop import holds_run, train


class SeedJob(NamedTuple):
    """One training run: its configuration (``TrainConfig.to_dict()``), name and command line."""

    config: dict
    run_name: str
    command: str


def _train_job(job: SeedJob) -> bytes:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / job.run_name
        train(TrainConfig.from_dict(job.config), run_dir, progress_bar=False, command=job.command)
        return pack_directory(run_dir)


def train_seeds(
    config: TrainConfig, seeds: list[int], runs_dir: Path, name: str, command: str, executor: Executor
) -> list[Path]:
    """Train ``config`` once per seed, as ``runs_dir/<name>-seed<S>``.

    With a :class:`LocalExecutor` the runs train one after another in their directories; with a
    Ray executor they train as parallel tasks (``config.threads`` CPUs each, 1 when unset) and come
    back packed into the same directories.
    """
    runs_dir = Path(runs_dir)
    names = [f"{name}-seed{s}" for s in seeds]
    # Before any seed trains: a Ray task's run comes back packed and would be unpacked over a run
    # already there (its checkpoints mixed with the new run's), and a local run would stop at it.
    taken = [str(runs_dir / n) for n in names if holds_run(runs_dir / n)]
    if taken:
        raise CheckpointError(
            runs_dir, f"already holds the training runs {taken}; allowed: another --name, or resume each run"
        )
    configs = [config.with_overrides(seed=s) for s in seeds]
    if isinstance(executor, LocalExecutor):
        for c, n in zip(configs, names, strict=True):
            train(c, runs_dir / n, progress_bar=False, command=command)
    else:
        threads = config.threads or 1
        configs = [c.with_overrides(threads=threads) for c in configs]
        jobs = [SeedJob(c.to_dict(), n, command) for c, n in zip(configs, names, strict=True)]
        for n, packed in zip(names, executor.map(_train_job, jobs, cpus_per_job=threads), strict=True):
            unpack_directory(packed, runs_dir / n)
    return [runs_dir / n for n in names]


class RowJob(NamedTuple):
    """One evaluation row: its environment (``EnvConfig.to_dict()``), the policy as the files of
    its safe-format directory (:func:`policy_files`; None: the baseline), the trials and their
    length, and the row's labels."""

    env: dict
    policy_files: dict[str, bytes] | None
    specs: list[TrialSpec]
    seconds: float
    label: str
    terrain_label: str


def policy_files(policy: PolicyData | Path) -> dict[str, bytes]:
    """A policy's files for a :class:`RowJob`: a safe-format directory (verified against its
    manifest) or a :class:`PolicyData`, manifest included. No pickle travels to a worker."""
    if isinstance(policy, PolicyData):
        files = policy.files()
        return {**files, MANIFEST_FILE: manifest_bytes(files)}
    return {**read_verified(policy), MANIFEST_FILE: (Path(policy) / MANIFEST_FILE).read_bytes()}


def run_row_job(job: RowJob) -> tuple[dict, list[dict]]:
    """Run a :class:`RowJob`: the row's summary and its trials, as dictionaries."""
    env = EnvConfig.from_dict(job.env)
    with tempfile.TemporaryDirectory() as tmp:
        policy = None
        if job.policy_files is not None:
            import torch

            # One observation at a time: one thread is fastest, and on a busy machine torch's
            # default pool made a single forward pass 70 times slower (same actions either way).
            torch.set_num_threads(1)
            policy = load_torch_policy(write_files(job.policy_files, Path(tmp) / POLICY_DIR))
        row, trials = evaluate_row(env, policy, job.specs, job.seconds, job.label, job.terrain_label)
    return asdict(row), [asdict(t) for t in trials]


def evaluate_rows(jobs: list[RowJob], executor: Executor) -> list[tuple[RowSummary, list[TrialResult]]]:
    """:func:`run_row_job` for every job on ``executor``, results as row summaries and trials."""
    out = []
    for row, trials in executor.map(run_row_job, jobs):
        out.append((RowSummary(**row), [TrialResult(**t) for t in trials]))
    return out


def rank_key(row: dict) -> tuple:
    """The checkpoint rule as a sort key of a validation row: fewest falls, then the largest mean
    distance."""
    return (row["falls"], -row["distance_mean"])


def validation_rows(
    env_config: EnvConfig | Sequence[EnvConfig],
    sources: list[Path],
    seeds: list[int],
    reset_seed_start: int,
    seconds: float,
    executor: Executor,
    corner: Randomization | None = None,
) -> list[dict]:
    """The validation row (a dictionary) of each directory holding a safe-format ``policy/``, in
    order: one trial per seed of ``seeds`` (reset seeds from ``reset_seed_start``), ``seconds``
    each, in ``env_config`` (``EnvConfig.validation_envs``; one for all sources, or one each).
    Under a curriculum the trials run on each of its kinds at the middle level, and the row pools
    them (falls, trials and terrain exits summed, the mean distance over the kinds, the smallest
    distance) and keeps each kind's row under ``per_terrain``. With ``corner`` (one environment, no
    curriculum), the same trials also run under that randomisation (the row's ``"corner"``). Every
    source's rows go to ``executor`` in one batch."""
    configs = [env_config] * len(sources) if isinstance(env_config, EnvConfig) else list(env_config)
    if len(configs) != len(sources):
        wanted = f"one per source ({len(sources)})"
        raise ConfigError("validation_rows", "env_config", f"{len(configs)} configurations", wanted)
    specs = trial_specs(seeds, len(seeds), reset_seed_start)
    jobs, labels = [], []  # labels[k]: (source index, kind label or "corner") of jobs[k]
    for i, (config, source) in enumerate(zip(configs, sources, strict=True)):
        envs = config.validation_envs(seconds, tuple(seeds))
        if corner is not None:
            envs = [*envs, ("corner", envs[0][1].replace(randomization=corner))]
        files = policy_files(source / POLICY_DIR)
        for label, env in envs:
            jobs.append(RowJob(env.to_dict(), files, list(specs), seconds, source.name, "validation"))
            labels.append((i, label))
    parts: list[dict[str, dict]] = [{} for _ in sources]
    for (i, label), (row, _) in zip(labels, evaluate_rows(jobs, executor), strict=True):
        parts[i][label] = asdict(row)
    rows = []
    for kinds in parts:
        at_corner = kinds.pop("corner", None)
        if len(kinds) == 1:
            (row,) = kinds.values()
        else:
            row = {
                "trials": sum(r["trials"] for r in kinds.values()),
                "falls": sum(r["falls"] for r in kinds.values()),
                "left_terrain": sum(r["left_terrain"] for r in kinds.values()),
                "distance_mean": float(np.mean([r["distance_mean"] for r in kinds.values()])),
                "distance_std": float("nan"),
                "distance_min": min(r["distance_min"] for r in kinds.values()),
                "per_terrain": kinds,
            }
        if at_corner is not None:
            row["corner"] = at_corner
        rows.append(row)
    return rows
