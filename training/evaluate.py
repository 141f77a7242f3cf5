"""Baseline versus learned: the reference comparison, over many trials on held-out terrain.

    python training/evaluate.py                         # shipped policies, 20 trials per row
    python training/evaluate.py --model runs/X/final_model.zip --normalize runs/X/vec_normalize.pkl
    python training/evaluate.py --trials 5 --seconds 17 --json out.json --plot out.png --video out.mp4

Rows: baseline on flat ground, baseline on rough terrain, the adaptive policy on rough terrain and
on flat ground, and the residual-only policy on rough terrain when one is given. Rough trials use
terrain seeds from ``--terrain-seed-start`` (default 20000, never used in training: training draws
seeds 0..199) at ``--level``; every row uses the same seeds and the same perturbed starts.
Distances and speeds are measured in simulated time along the start heading.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from quadctl import paths
from quadctl.envs import AdaptiveGaitEnv, ResidualWalkEnv
from quadctl.envs.base import QuadrupedWalkEnv
from quadctl.errors import CheckpointError
from quadctl.evaluation import RowSummary, TrialResult, plot_traces, run_trial, write_video, zero_policy
from quadctl.gait import load_gait
from quadctl.terrain import DEFAULT_LEVEL
from quadctl.training import ENV_CLASSES, LoadedPolicy, TrainConfig

POLICY_DIR = paths.REPO_ROOT / "policies"


def _policy_config(model_path: Path) -> TrainConfig:
    cfg = model_path.parent / "config.yaml"
    if not cfg.is_file():
        raise CheckpointError(cfg, "missing: the policy's training configuration is needed to rebuild its environment")
    return TrainConfig.from_dict(yaml.safe_load(cfg.read_text()))


def _env(
    cls: type[QuadrupedWalkEnv],
    world: Path | None,
    seeds: list[int],
    level: int,
    seconds: float,
    observation: str,
    gait: dict | None,
    render: bool,
) -> QuadrupedWalkEnv:
    kw = dict(
        episode_seconds=seconds + 1.0,
        observation=observation,
        gait_params=gait,
        render_mode="rgb_array" if render else None,
    )
    if world is not None:
        return cls(model_path=world, **kw)
    return cls(terrain_seeds=seeds, terrain_level=level, **kw)


def run_row(
    label: str,
    terrain: str,
    env: QuadrupedWalkEnv,
    policy,
    args,
    seeds: list[int] | None,
    frames: list | None = None,
) -> tuple[RowSummary, list[TrialResult]]:
    trials = []
    for i in range(args.trials):
        seed_t = None if seeds is None else seeds[i % len(seeds)]
        on_step = None
        if frames is not None and i == 0:

            def on_step(e, _f=frames):
                if len(_f) < int(args.seconds * 25) and e._steps % 2 == 0:
                    _f.append(e.render())

        trials.append(
            run_trial(
                env,
                policy,
                seconds=args.seconds,
                seed=1000 + i,
                terrain_seed=seed_t,
                randomize=True,
                on_step=on_step,
            )
        )
    hip = env.controller.nominal_params.body_height
    return RowSummary.from_trials(label, terrain, trials, hip), trials


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=POLICY_DIR / "adaptive_gait" / "final_model.zip")
    p.add_argument("--normalize", type=Path, help="VecNormalize statistics (default: beside --model)")
    p.add_argument(
        "--residual-model",
        type=Path,
        default=POLICY_DIR / "residual_walk" / "final_model.zip",
        help="residual-only policy for the side-by-side row ('none' to skip)",
    )
    p.add_argument("--seconds", type=float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--level", type=int, default=DEFAULT_LEVEL)
    p.add_argument("--terrain-seed-start", type=int, default=20_000)
    p.add_argument("--world", type=Path, help="a world XML (including models/robot.xml) for the rough rows")
    p.add_argument("--gait", type=Path, help="YAML gait parameters for the baseline rows (examples/tune_gait.py)")
    p.add_argument("--json", type=Path, default=Path("runs/evaluation.json"))
    p.add_argument("--plot", type=Path, default=Path("runs/evaluation_xt.png"))
    p.add_argument("--video", type=Path, help="MP4 of the first rough trial of the adaptive policy")
    args = p.parse_args(argv)

    seeds = list(range(args.terrain_seed_start, args.terrain_seed_start + args.trials))
    rough_world = args.world
    rough_label = f"rough L{args.level} (held out)" if rough_world is None else f"world {rough_world.name}"
    base_gait = load_gait(args.gait).to_dict() if args.gait is not None else None
    rows: list[RowSummary] = []
    traces: dict[str, list[TrialResult]] = {}

    def add(row, trials):
        rows.append(row)
        traces[f"{row.controller} | {row.terrain}"] = trials
        print(
            f"  {row.controller:12s} {row.terrain:22s} distance {row.distance_mean:6.3f} m, falls {row.falls}",
            flush=True,
        )

    print(f"{args.trials} trials x {args.seconds:g} s simulated per row")
    env = _env(AdaptiveGaitEnv, paths.WORLD_FLAT_PATH, seeds, args.level, args.seconds, "reference", base_gait, False)
    add(*run_row("Baseline", "flat", env, zero_policy(env), args, None))
    env = _env(AdaptiveGaitEnv, rough_world, seeds, args.level, args.seconds, "reference", base_gait, False)
    add(*run_row("Baseline", rough_label, env, zero_policy(env), args, seeds if rough_world is None else None))

    frames: list = []
    if args.model and str(args.model) != "none":
        normalize = args.normalize or args.model.parent / "vec_normalize.pkl"
        cfg = _policy_config(args.model)
        policy = LoadedPolicy(args.model, normalize)
        cls = ENV_CLASSES[cfg.env]
        name = "Adaptive RL" if cfg.env == "adaptive" else "Residual RL"
        env = _env(
            cls,
            rough_world,
            seeds,
            args.level,
            args.seconds,
            cfg.observation,
            cfg.gait,
            args.video is not None,
        )
        add(
            *run_row(
                name,
                rough_label,
                env,
                policy,
                args,
                seeds if rough_world is None else None,
                frames if args.video else None,
            )
        )
        env.close()
        env = _env(cls, paths.WORLD_FLAT_PATH, seeds, args.level, args.seconds, cfg.observation, cfg.gait, False)
        add(*run_row(name, "flat", env, policy, args, None))
    if args.residual_model and str(args.residual_model) != "none" and args.residual_model.is_file():
        cfg = _policy_config(args.residual_model)
        policy = LoadedPolicy(args.residual_model, args.residual_model.parent / "vec_normalize.pkl")
        env = _env(ResidualWalkEnv, rough_world, seeds, args.level, args.seconds, cfg.observation, cfg.gait, False)
        add(*run_row("Residual RL", rough_label, env, policy, args, seeds if rough_world is None else None))

    ref = next(r for r in rows if r.controller == "Baseline" and r.terrain != "flat")
    flat = next(r for r in rows if r.controller == "Baseline" and r.terrain == "flat")
    print()
    print("| Controller | Terrain | Distance | Velocity | vs Baseline Rough |")
    print("|---|---|---|---|---|")
    for r in rows:
        rel = "Baseline" if r is ref else f"{100 * (r.distance_mean / ref.distance_mean - 1):+.1f}%"
        print(f"| {r.controller} | {r.terrain} | {r.distance_mean:.3f} m | {r.speed_mean:.3f} m/s | {rel} |")
    print()
    print("Performance Comparison:")
    print(f"  Rough vs Flat (baseline): {100 * (ref.distance_mean / flat.distance_mean - 1):+.1f}% distance")
    learned = [r for r in rows if r.controller != "Baseline" and r.terrain != "flat"]
    for r in learned:
        print(
            f"  {r.controller} vs Baseline Rough: {100 * (r.distance_mean / ref.distance_mean - 1):+.1f}% distance "
            f"({r.distance_mean / ref.distance_mean:.2f}x)"
        )
    print()
    print(
        "| Controller | Terrain | Trials | Distance mean +- std | min | Falls | Drift | Drift/dist | Froude "
        "| Max tilt | Max joint speed |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r.controller} | {r.terrain} | {r.trials} | {r.distance_mean:.3f} +- {r.distance_std:.3f} m | "
            f"{r.distance_min:.3f} m | {r.falls} | {r.lateral_drift_mean:.3f} m | {100 * r.drift_ratio:.1f}% | "
            f"{r.froude:.3f} | {r.max_tilt_deg:.1f} deg | {r.max_joint_speed:.1f} rad/s |"
        )

    out = {
        "seconds": args.seconds,
        "trials": args.trials,
        "terrain_level": args.level,
        "terrain_seeds": seeds if rough_world is None else str(rough_world),
        "rows": [vars(r) for r in rows],
        "trials_detail": {k: [t.summary() for t in v] for k, v in traces.items()},
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=2))
    print(f"\nwrote {args.json}")
    if args.plot:
        plot_traces(traces, args.plot, f"{args.trials} trials x {args.seconds:g} s")
        print(f"wrote {args.plot}")
    if args.video and frames:
        write_video(frames, args.video)
        print(f"wrote {args.video} ({len(frames)} frames)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
