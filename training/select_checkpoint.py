"""Pick a run's checkpoint on validation terrain, by a rule fixed before any test trial is seen.

    python training/select_checkpoint.py runs/adaptive_gait
    python training/select_checkpoint.py runs/adaptive_gait --export policies/adaptive_gait

Every complete checkpoint (SHA-256 verified) is evaluated on ``--trials`` validation terrains
(seeds ``--seed-start`` .. , default 10000: never drawn for training, which uses 0..199, and
disjoint from the test seeds 20000.. that ``training/evaluate.py`` uses), ``--seconds`` simulated
seconds each, with perturbed starts. The rule: fewest falls, then the largest mean distance.
PPO's last iterate is not its best policy (the learning curve of the shipped run went from 0 to 2
falls in 4 validation trials over its last 100k steps), so the final model is one candidate among
the checkpoints rather than the answer by default.

Writes ``RUN/selection.json`` (every checkpoint's row and the choice). ``--export DIR`` copies the
chosen model and its VecNormalize statistics to ``DIR/final_model.zip`` and
``DIR/vec_normalize.pkl`` with ``DIR/selection.json``, and the run's records beside them; the
exported ``command.txt`` holds the training command and then this one. ``--reuse`` takes the rows
of an existing ``RUN/selection.json`` (same seeds and trial length) instead of evaluating again.
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import sys
from dataclasses import asdict
from pathlib import Path

import yaml

from quadctl.evaluation import RowSummary
from quadctl.gait import GaitParams, resolve_gait
from quadctl.training import (
    LoadedPolicy,
    TrainConfig,
    command_line,
    evaluate_policy_rows,
    verify_checkpoint,
    write_json_atomic,
)

RUN_RECORDS = ("config.yaml", "command.txt", "versions.json", "timing.json", "learning_curve.csv", "learning_curve.png")


def evaluate_checkpoint(
    config: TrainConfig, checkpoint: Path, seeds: list[int], seconds: float, hip_height: float
) -> RowSummary:
    """Validation row of one checkpoint (reset seeds 5000 + i, terrain seeds ``seeds``)."""
    policy = LoadedPolicy(checkpoint / "model.zip", checkpoint / "vec_normalize.pkl")
    row, _ = evaluate_policy_rows(config, policy, seeds, seconds, hip_height, checkpoint.name, 5000, "validation")
    return row


def choose(rows: list[dict]) -> dict:
    """The selection rule: fewest falls, then the largest mean distance, then the later step."""
    return min(rows, key=lambda r: (r["falls"], -r["distance_mean"], -r["step"]))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--seconds", type=float, default=17.0)
    p.add_argument("--seed-start", type=int, default=10_000)
    p.add_argument("--min-step", type=int, default=0, help="ignore checkpoints before this step")
    p.add_argument("--export", type=Path, help="copy the chosen policy and the run's records here")
    p.add_argument(
        "--reuse", action="store_true", help="take the rows of an existing RUN/selection.json (same settings)"
    )
    args = p.parse_args(argv)

    config = TrainConfig.from_dict(yaml.safe_load((args.run_dir / "config.yaml").read_text()))
    used = set(range(config.train_terrain_seeds))
    seeds = list(range(args.seed_start, args.seed_start + args.trials))
    if used.intersection(seeds):
        p.error(
            f"validation seeds {seeds[0]}..{seeds[-1]} overlap the training seeds 0..{config.train_terrain_seeds - 1}"
        )
    hip = (resolve_gait(config.gait) or GaitParams()).body_height
    ckpts = sorted(
        c for c in (args.run_dir / "checkpoints").iterdir() if c.is_dir() and not c.name.endswith(".partial")
    )
    previous = args.run_dir / "selection.json"
    if args.reuse and previous.is_file():
        record = json.loads(previous.read_text())
        same = (record["validation_terrain_seeds"], record["seconds"]) == (seeds, args.seconds)
        if not same:
            p.error(f"{previous} was made with other validation seeds or trial length; run without --reuse")
        rows = [r for r in record["rows"] if r["step"] >= args.min_step]
        for r in rows:
            verify_checkpoint(args.run_dir / "checkpoints" / r["checkpoint"])
        ckpts = []
    else:
        rows = []
    for ckpt in ckpts:
        meta = verify_checkpoint(ckpt)
        if meta["step"] < args.min_step:
            continue
        row = evaluate_checkpoint(config, ckpt, seeds, args.seconds, hip)
        rows.append({"checkpoint": ckpt.name, "step": int(meta["step"]), **asdict(row)})
        print(
            f"{ckpt.name}: distance {row.distance_mean:6.2f} +- {row.distance_std:5.2f} m, "
            f"min {row.distance_min:6.2f}, falls {row.falls}/{row.trials}",
            flush=True,
        )
    if not rows:
        print(f"no complete checkpoint in {args.run_dir / 'checkpoints'}", file=sys.stderr)
        return 1
    best = choose(rows)
    record = {
        "rule": "fewest falls, then largest mean distance, then later step",
        "validation_terrain_seeds": seeds,
        "seconds": args.seconds,
        "terrain_level": config.terrain_level,
        "chosen": best,
        "rows": rows,
    }
    write_json_atomic(args.run_dir / "selection.json", record)
    print(f"chosen: {best['checkpoint']} (falls {best['falls']}, distance {best['distance_mean']:.2f} m)")
    if args.export is not None:
        out = args.export
        out.mkdir(parents=True, exist_ok=True)
        src = args.run_dir / "checkpoints" / best["checkpoint"]
        for name, target in (("model.zip", "final_model.zip"), ("vec_normalize.pkl", "vec_normalize.pkl")):
            tmp = out / (target + ".partial")
            shutil.copyfile(src / name, tmp)
            tmp.replace(out / target)
        for name in RUN_RECORDS:
            if (args.run_dir / name).is_file():
                shutil.copyfile(args.run_dir / name, out / name)
        # The policy's command.txt: the training command, then this selection command.
        with open(out / "command.txt", "a") as fh:
            fh.write((command_line() if argv is None else shlex.join(["python", __file__, *argv])) + "\n")
        write_json_atomic(out / "selection.json", record)
        print(f"exported to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
