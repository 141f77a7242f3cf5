"""Generalisation of trained policies: their training terrain against terrain they never saw.

    python training/obs_study.py runs/obs_reference runs/obs_local [--trials 20] [--json PATH]

For each run, its final policy (the run's pickle-free ``policy/``) walks ``--trials`` trials of
``--seconds`` simulated seconds on its own training terrains (the seeds of its configuration,
perturbed starts) and as many on unseen terrains (validation seeds from 10000: a design choice is
made from this table, so the test seeds of ``training/evaluate.py`` stay untouched; see
quadctl.splits). It prints distance, falls and the gap (unseen over training distance) per run and
writes JSON. Written for the observation study of the ``obs_study`` preset
(quadctl/training/presets/obs_study.yaml: the reference layout with world x, y against the "local"
layout).
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from quadctl.cli import ArgumentParser, command, nonnegative_int, output_path, positive_float, positive_int
from quadctl.envs.config import EnvConfig
from quadctl.errors import CheckpointError
from quadctl.evaluation import Policy, RowSummary, evaluate_row, trial_specs
from quadctl.fileio import write_json_atomic
from quadctl.splits import SPLITS, check_split
from quadctl.training import load_policy
from quadctl.training.loop import read_timing

#: Reset seeds of the trials: trial i starts from reset seed RESET_SEED_START + i.
RESET_SEED_START = 7000


def evaluate(
    config: EnvConfig, policy: Policy, seeds: list[int], trials: int, seconds: float, label: str
) -> RowSummary:
    specs = trial_specs(seeds, trials, RESET_SEED_START)
    env_config = config.for_trials(seconds, seeds=tuple(s.terrain_seed for s in specs))
    row, _ = evaluate_row(env_config, policy, specs, seconds, config.observation, label)
    return row


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("runs", type=Path, nargs="+", help="run directories (their final models are evaluated)")
    p.add_argument("--trials", type=positive_int, default=20, help="trials per row")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument(
        "--seed-start",
        type=nonnegative_int,
        default=SPLITS["validation"].start,
        help="first unseen terrain seed (validation seeds only, see quadctl.splits)",
    )
    p.add_argument("--json", type=output_path, default=Path("runs/obs_study.json"), help="where to write the rows")
    p.add_argument(
        "--trust-pickle",
        action="store_true",
        help="allow loading a run's SB3 pickles when it has no pickle-free policy/ (executes code from them)",
    )
    args = p.parse_args(argv)

    unseen = list(range(args.seed_start, args.seed_start + args.trials))
    check_split("obs_study.py", "--seed-start", unseen, "validation")
    out = []
    for run in args.runs:
        trained = load_policy(run, trust=args.trust_pickle)
        config = trained.env
        train_seeds = list(config.terrain.seeds)
        rows = [
            evaluate(config, trained.policy, train_seeds, args.trials, args.seconds, "training terrain"),
            evaluate(config, trained.policy, unseen, args.trials, args.seconds, "unseen terrain"),
        ]
        timing = read_timing(run)
        if timing is None:
            raise CheckpointError(run / "timing.json", "missing; allowed: a finished training run's directory")
        out.append(
            {
                "run": str(run),
                "observation": config.observation,
                "train_terrain_seeds": len(train_seeds),
                "env_steps": timing["env_steps"],
                "wall_clock_s": timing["wall_clock_s"],
                "rows": [asdict(r) for r in rows],
                "unseen_over_training_distance": rows[1].distance_mean / rows[0].distance_mean,
            }
        )
    print(f"{args.trials} trials x {args.seconds:g} s simulated per row")
    print("| Observation | Run | Steps | Terrain | Distance mean +- std | Falls | Unseen / training |")
    print("|---|---|---|---|---|---|---|")
    for r in out:
        for row in r["rows"]:
            ratio = f"{r['unseen_over_training_distance']:.2f}" if row["terrain"] == "unseen terrain" else ""
            print(
                f"| {r['observation']} | {Path(r['run']).name} | {r['env_steps']} | {row['terrain']} | "
                f"{row['distance_mean']:.2f} +- {row['distance_std']:.2f} m | {row['falls']}/{row['trials']} "
                f"| {ratio} |"
            )
    write_json_atomic(args.json, {"trials": args.trials, "seconds": args.seconds, "runs": out})
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
