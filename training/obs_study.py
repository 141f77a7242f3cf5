"""Generalisation of trained policies: their training terrain against terrain they never saw.

    python training/obs_study.py runs/obs_reference runs/obs_local [--trials 20] [--json PATH]

For each run, its final policy walks ``--trials`` trials of ``--seconds`` simulated seconds on its
own training terrains (seeds 0 .. n-1 of its configuration, perturbed starts) and as many on unseen
terrains (validation seeds from 10000: a design choice is made from this table, so the test seeds
20000.. of ``training/evaluate.py`` stay untouched). It prints distance, falls and the gap
(unseen over training distance) per run and writes JSON. Written for the observation study of
``training/configs/obs_study.yaml`` (reference layout with world x, y against the "local" layout).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path

import yaml

from quadctl.evaluation import RowSummary, run_trial
from quadctl.gait import GaitParams, resolve_gait
from quadctl.training import LoadedPolicy, TrainConfig, make_env


def evaluate(config: TrainConfig, policy: LoadedPolicy, seeds: list[int], trials: int, seconds: float, label: str):
    env = make_env(config, seeds, episode_seconds=seconds + 1.0)
    results = [
        run_trial(env, policy, seconds=seconds, seed=7000 + i, terrain_seed=seeds[i % len(seeds)])
        for i in range(trials)
    ]
    env.close()
    hip = (resolve_gait(config.gait) or GaitParams()).body_height
    return RowSummary.from_trials(config.observation, label, results, hip)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", type=Path, nargs="+")
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--seconds", type=float, default=17.0)
    p.add_argument("--seed-start", type=int, default=10_000)
    p.add_argument("--json", type=Path, default=Path("runs/obs_study.json"))
    args = p.parse_args(argv)

    unseen = list(range(args.seed_start, args.seed_start + args.trials))
    out = []
    for run in args.runs:
        config = TrainConfig.from_dict(yaml.safe_load((run / "config.yaml").read_text()))
        policy = LoadedPolicy(run / "final_model.zip", run / "vec_normalize.pkl")
        train_seeds = list(range(config.train_terrain_seeds))
        rows = [
            evaluate(config, policy, train_seeds, args.trials, args.seconds, "training terrain"),
            evaluate(config, policy, unseen, args.trials, args.seconds, "unseen terrain"),
        ]
        timing = json.loads((run / "timing.json").read_text())
        out.append(
            {
                "run": str(run),
                "observation": config.observation,
                "train_terrain_seeds": config.train_terrain_seeds,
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
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"trials": args.trials, "seconds": args.seconds, "runs": out}, indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
