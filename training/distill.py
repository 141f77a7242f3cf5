"""Distil the best policy of each terrain kind into one student policy (DAgger).

    python training/distill.py --config training/experiments/distill_suite.yaml --name distill_suite
    python training/distill.py --config training/experiments/distill_suite.yaml --name distill_suite_seed1 --seed 1
    python training/validate_policies.py runs/distill_suite/iterations/iter_0{16,17,18,19} \\
        --seed-start 10000 --reset-seed-start 5000 --workers 2     # pick an iteration

The file names the student's environment (a curriculum over terrain kinds), a teacher per kind
(or a ``validate_policies.py`` record to pick them from: per kind, fewest falls, then distance),
optionally fixed gaits that teach the levels where they beat a kind's teacher on validation
terrain (``gait_teachers``: an ``evaluate_suite.py --split validation`` record and a gait
directory), and the DAgger settings (quadctl.training.distill). Writes ``runs/<name>/``:

- ``iterations/iter_<k>/`` every iteration's student (``policy/``, pickle-free, and
  ``config.yaml``, so every tool that takes a policy directory takes it);
- ``policy/``, ``config.yaml`` the last iteration's student;
- ``distill.json`` the settings, the teachers (directories and weight digests), a row per iteration;
- ``timing.json`` wall-clock seconds and samples.

``config.yaml`` is a training configuration only so that the tools can rebuild the environment
(its PPO fields are unused; ``net_arch`` is the student's).
"""

from __future__ import annotations

import shutil
import time
from dataclasses import replace
from pathlib import Path

from quadctl.cli import ArgumentParser, command, nonnegative_int, plain_name
from quadctl.errors import UsageError
from quadctl.fileio import sha256_file, write_json_atomic, write_text_atomic
from quadctl.policy_format import POLICY_DIR, WEIGHTS_FILE
from quadctl.policy_format.actor import load_torch_policy
from quadctl.training import TrainConfig, command_line
from quadctl.training.distill import DistillFile, distill, iteration_name, load_gait_teacher
from quadctl.training.policies import CONFIG_FILE, safe_policy_dir


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--config", type=Path, required=True, help="the distillation file (YAML)")
    p.add_argument("--name", type=plain_name, required=True, help="run name: writes runs/<name>/")
    p.add_argument("--runs-dir", type=Path, default=Path("runs"), help="parent directory of the run (default: runs)")
    p.add_argument("--seed", type=nonnegative_int, help="override the file's distill.seed")
    args = p.parse_args(argv)
    spec = DistillFile.read(args.config)
    if args.seed is not None:
        spec = replace(spec, config=replace(spec.config, seed=args.seed))
    out = args.runs_dir / args.name
    if out.exists():
        raise UsageError(f"{out} exists; choose another --name (nothing was overwritten)")
    teachers, digests = {}, {}
    for kind, home in spec.teachers.items():
        found = safe_policy_dir(Path(home))
        if found is None:
            raise UsageError(f"teacher of {kind!r}: {home} holds no pickle-free policy directory")
        teachers[kind] = load_torch_policy(found)
        digests[kind] = {"policy": home, "weights_sha256": sha256_file(found / WEIGHTS_FILE)}
    gait_teachers, gait_digests = {}, {}
    for (kind, level), path in sorted(spec.gait_teachers.items()):
        gait_teachers[(kind, level)] = load_gait_teacher(path, spec.env)
        gait_digests[f"{kind} L{level}"] = {"gait": path, "sha256": sha256_file(Path(path))}
    c = spec.config
    train_config = TrainConfig(
        env=spec.env, total_timesteps=c.iterations * c.steps_per_iteration * c.n_envs, seed=c.seed,
        n_envs=c.n_envs, vec_env="batched", threads=c.threads, net_arch=c.net_arch,
    )  # fmt: skip
    config_text = yaml_dump(train_config.to_dict())
    source = {"distilled_from": digests, "command": command_line()}
    out.mkdir(parents=True)
    print(f"teachers: {', '.join(f'{k} {v}' for k, v in spec.teachers.items())}", flush=True)
    if gait_digests:
        source["gait_teachers"] = gait_digests
        cells = ", ".join(f"{k} {v['gait']}" for k, v in gait_digests.items())
        print(f"gait teachers: {cells}", flush=True)
    started = time.perf_counter()

    def log(row: dict) -> None:
        write_text_atomic(out / "iterations" / iteration_name(row["iteration"]) / CONFIG_FILE, config_text)
        err = " ".join(f"{k} {v:.4f}" for k, v in row["student_error_before_fit"].items())
        levels = " ".join(f"{k} {v:.1f}" for k, v in row["mean_level"].items())
        print(
            f"iteration {row['iteration']} ({row['driver']}): {row['samples']} samples, fit loss "
            f"{row['fit_loss']:.4f}, falls {row['falls']}/{row['episodes_ended']} episodes, "
            f"levels {levels}{', error ' + err if err else ''}, {row['wall_seconds']:.0f} s",
            flush=True,
        )

    rows = distill(spec.env, teachers, c, out, source, log, gait_teachers)
    wall = time.perf_counter() - started
    last = out / "iterations" / iteration_name(c.iterations - 1)
    shutil.copytree(last / POLICY_DIR, out / POLICY_DIR)
    write_text_atomic(out / CONFIG_FILE, config_text)
    write_json_atomic(
        out / "distill.json",
        {
            "config": c.to_dict(),
            "teachers": digests,
            **({"gait_teachers": gait_digests} if gait_digests else {}),
            "command": command_line(),
            "iterations": rows,
        },
    )
    write_json_atomic(
        out / "timing.json",
        {"wall_clock_s": wall, "samples": rows[-1]["samples"], "sim_seconds": rows[-1]["sim_seconds"]},
    )
    print(f"wrote {out} ({wall:.0f} s)")
    return 0


def yaml_dump(data: dict) -> str:
    import yaml

    return yaml.safe_dump(data, sort_keys=False)


if __name__ == "__main__":
    raise SystemExit(main())
