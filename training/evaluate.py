"""Baseline versus learned: the reference comparison, over many trials on test terrain.

    python training/evaluate.py                         # shipped policies, 20 trials per row
    python training/evaluate.py --model runs/X          # a run directory (its pickle-free policy/)
    python training/evaluate.py --model runs/X/final_model.zip --trust-pickle   # SB3's files (unpickles)
    python training/evaluate.py --trials 5 --seconds 17 --json out.json --plot out.png --video out.mp4
    python training/evaluate.py --ray                   # the rows as Ray tasks (pip install quadctl[ray])
    python training/evaluate.py --bag runs/eval_bags    # a ROS 2 bag of each row's first trial (quadctl[ros2])
    python training/evaluate.py --suite                 # the terrain suite instead (training/evaluate_suite.py)

Rows: baseline on flat ground, baseline on rough terrain, the adaptive policy on rough terrain and
on flat ground, and the residual-only policy on rough terrain. Rough trials use test terrain
seeds (quadctl.splits: 20000 and up, never trained on or used to choose anything) at ``--level``;
every row uses the same seeds and the same perturbed starts (reset seeds 1000 + i). Each policy
runs in the environment stored with it (its config.yaml), on these terrains; the baseline walks
the main policy's robot on the same course (its terrain kind and extent), e.g. Go1's:

    python training/evaluate.py --model policies/go1_adaptive --residual-model none \
        --gait gaits/search/go1/bumps_L4.yaml --half-width 12 --json runs/evaluation_go1.json

Distances and speeds are measured in simulated time along the start heading.

``--bag DIR`` records the first trial of every row (the first terrain seed, reset seed 1000: the
same start in every row) as a ROS 2 bag (MCAP; quadctl.ros2.TrialBags), one per row, named after
the row in table order: ``DIR/0_baseline_flat``, ``DIR/1_baseline_rough_l4_held_out``,
``DIR/2_adaptive_rl_rough_l4_held_out``, ... Each holds /clock, /joint_states, /joint_targets (the
joint targets commanded), /imu, /odom, /tf and /foot_contacts at every policy step (50 Hz), and
/cmd_vel and /cmd_vel_in_force for a policy trained with commands, stamped with simulated time.
The bags are written in this process, so --bag runs every row here (not with --ray); recording
leaves the trials' results as they are.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from collections.abc import Callable
from pathlib import Path

from quadctl.cli import (
    ArgumentParser,
    add_ray_argument,
    add_workers_argument,
    command,
    nonnegative_int,
    output_path,
    path_or_none,
    positive_float,
    positive_int,
)
from quadctl.envs.config import EnvConfig
from quadctl.envs.walk import QuadrupedWalkEnv
from quadctl.evaluation import Policy, RowSummary, TrialResult, evaluate_row, plot_traces, trial_specs, write_video
from quadctl.fileio import write_json_atomic
from quadctl.gait import GaitParams, load_gait
from quadctl.parallel import make_executor
from quadctl.splits import SPLITS, check_split
from quadctl.terrain import DEFAULT_LEVEL, LEVEL_RANGE
from quadctl.training import load_policy, require_policy_kind
from quadctl.training.fanout import RowJob, evaluate_rows, policy_files

POLICY_DIR = Path(__file__).resolve().parent.parent / "policies"
#: Reset seeds of the trials: trial i starts from reset seed RESET_SEED_START + i.
RESET_SEED_START = 1000


def bag_name(index: int, controller: str, terrain: str) -> str:
    """The bag of row ``index`` (its position in the table): ``2_adaptive_rl_rough_l4_held_out``."""
    slug = re.sub(r"[^a-z0-9]+", "_", f"{controller} {terrain}".lower()).strip("_")
    return f"{index}_{slug}"


def baseline_env(gait: GaitParams | None, policy_env: EnvConfig | None) -> EnvConfig:
    """The baseline rows' environment: ``gait`` (the robot's default gait when None) on the policy's
    robot and course (its terrain kind and extent), or quadctl's own robot on the default course
    without a policy."""
    if policy_env is None:
        return EnvConfig(gait=gait)
    t = policy_env.terrain
    course = {f"terrain_{k}": getattr(t, k) for k in ("kind", "x_min", "x_max", "half_width", "resolution", "pad")}
    return EnvConfig(robot=policy_env.robot, gait=gait).replace(**course)


def _suite_main(argv: list[str]) -> int:
    """``training/evaluate_suite.py``'s main with ``argv`` (the script beside this one)."""
    path = Path(__file__).resolve().parent / "evaluate_suite.py"
    spec = importlib.util.spec_from_file_location("quadctl_evaluate_suite", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main.__wrapped__(argv)


@command
def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if "--suite" in argv:
        return _suite_main([a for a in argv if a != "--suite"])
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--suite",
        action="store_true",
        help="run the terrain-suite evaluation instead (training/evaluate_suite.py: the other options are "
        "that script's, e.g. --kinds, --levels, --model, --perceptive-model, --trials)",
    )
    p.add_argument(
        "--model",
        type=path_or_none,
        default=POLICY_DIR / "adaptive_gait",  # a Path: checked when loaded, not when parsed
        help="policy directory or model zip of the main learned rows ('none' to skip)",
    )
    p.add_argument(
        "--normalize", type=Path, help="SB3 VecNormalize statistics of an SB3 model zip (needs --trust-pickle)"
    )
    p.add_argument(
        "--trust-pickle",
        action="store_true",
        help="allow loading stable-baselines3 pickles (final_model.zip, vec_normalize.pkl): unpickling executes "
        "code from the file, so only for files you made; by default policies load from their pickle-free policy/",
    )
    p.add_argument(
        "--residual-model",
        type=path_or_none,
        default=POLICY_DIR / "residual_walk",  # a Path: checked when loaded, not when parsed
        help="residual-only policy for the side-by-side row ('none' to skip)",
    )
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--trials", type=positive_int, default=20, help="trials per row")
    p.add_argument("--level", type=int, choices=LEVEL_RANGE, default=DEFAULT_LEVEL, help="rough terrain level")
    p.add_argument(
        "--terrain-seed-start",
        type=nonnegative_int,
        default=SPLITS["test"].start,
        help="first test terrain seed (test seeds only, see quadctl.splits)",
    )
    p.add_argument("--world", type=Path, help="a world XML (including robot.xml) for the rough rows")
    p.add_argument(
        "--half-width",
        type=positive_float,
        help="half width of the rough rows' generated terrain [m], for every row alike (default: the "
        "policy's course); wide enough that trials started up to 0.2 rad off the x axis stay on it",
    )
    p.add_argument("--gait", type=Path, help="YAML gait parameters for the baseline rows (examples/tune_gait.py)")
    p.add_argument("--json", type=output_path, default=Path("runs/evaluation.json"), help="where to write the rows")
    p.add_argument("--plot", type=output_path, default=Path("runs/evaluation_xt.png"), help="x(t) plot of every trial")
    p.add_argument("--video", type=output_path, help="MP4 of the first rough trial of the adaptive policy")
    add_ray_argument(p, "the rows")
    p.add_argument(
        "--bag",
        type=Path,
        metavar="DIR",
        help="write a ROS 2 bag (MCAP, simulated time) of the first trial of every row into DIR/<row>, e.g. "
        "DIR/0_baseline_flat; runs the rows in this process (needs pip install quadctl[ros2]; not with --ray)",
    )
    add_workers_argument(p, "the rows")
    args = p.parse_args(argv)
    if args.normalize is not None and not args.normalize.is_file():
        p.error(f"--normalize {args.normalize}: no such file")
    if args.bag is not None and args.ray is not None:
        p.error("--bag records in this process and --ray runs the rows elsewhere: give one of them")

    seeds = list(range(args.terrain_seed_start, args.terrain_seed_start + args.trials))
    if args.world is None:
        check_split("evaluate.py", "--terrain-seed-start", seeds, "test")
    rough_label = f"rough L{args.level} (held out)" if args.world is None else f"world {args.world.name}"
    rough_specs = trial_specs(None if args.world else seeds, args.trials, RESET_SEED_START)
    flat_specs = trial_specs(None, args.trials, RESET_SEED_START)

    def rough(config: EnvConfig) -> EnvConfig:
        config = config.replace(terrain_level=args.level)
        if args.half_width is not None:
            config = config.replace(terrain_half_width=args.half_width)
        if args.world is not None:
            return config.for_trials(args.seconds, world=str(args.world))
        return config.for_trials(args.seconds, seeds=tuple(seeds))

    def flat(config: EnvConfig) -> EnvConfig:
        return config.for_trials(args.seconds, world="flat")

    print(f"{args.trials} trials x {args.seconds:g} s simulated per row")
    # Refused pickles, unverified or missing policy files: CheckpointErrors, one line each.
    trained_main = None
    if args.model is not None:
        trained_main = load_policy(args.model, normalize_path=args.normalize, trust=args.trust_pickle)
    trained_residual = None
    if args.residual_model is not None:
        trained_residual = require_policy_kind(load_policy(args.residual_model), "--residual-model", action="residual")
    robots = {t.env.robot for t in (trained_main, trained_residual) if t is not None}
    if len(robots) > 1:
        p.error(f"--model and --residual-model are for different robots ({', '.join(sorted(robots))}): give one robot")
    policy = trained_main if trained_main is not None else trained_residual
    baseline = baseline_env(load_gait(args.gait) if args.gait is not None else None, policy and policy.env)
    # (row label, terrain label, environment, policy or None, its files or None, trial specs), in
    # table order; None: the baseline. The policy runs rows here, its files in a row job.
    plan: list[tuple[str, str, EnvConfig, Policy | None, dict | None, list]] = [
        ("Baseline", "flat", flat(baseline), None, None, flat_specs),
        ("Baseline", rough_label, rough(baseline), None, None, rough_specs),
    ]
    video_row = None
    if trained_main is not None:
        trained = trained_main
        files = policy_files(trained.data)
        name = "Adaptive RL" if trained.env.action == "adaptive" else "Residual RL"
        if args.video is not None:
            video_row = len(plan)
        plan.append((name, rough_label, rough(trained.env), trained.policy, files, rough_specs))
        plan.append((name, "flat", flat(trained.env), trained.policy, files, flat_specs))
    if trained_residual is not None:
        trained = trained_residual
        files = policy_files(trained.data)
        plan.append(("Residual RL", rough_label, rough(trained.env), trained.policy, files, rough_specs))

    bags = None
    names = [bag_name(k, label, terrain) for k, (label, terrain, *_) in enumerate(plan)]
    if args.bag is not None:  # the ros2 extra, imported only when asked for; existing bags refused now
        from quadctl.ros2 import trial_bags

        bags = trial_bags(args.bag, names, needed_for="--bag")
    frames: list = []

    def on_step(k: int) -> Callable[[QuadrupedWalkEnv, int], None]:
        def hook(env: QuadrupedWalkEnv, trial: int) -> None:
            if trial != 0:
                return
            if bags is not None:
                bags.on_step(env, names[k])
            if k == video_row and len(frames) < int(args.seconds * 25) and env.steps % 2 == 0:
                frames.append(env.render())

        return hook

    # Rows that record (video, bags) run here, in this process; the others as row jobs.
    local = set(range(len(plan))) if bags is not None else {video_row} - {None}
    jobs = [
        RowJob(env.to_dict(), files, specs, args.seconds, label, terrain)
        for label, terrain, env, _, files, specs in plan
    ]
    remote = [k for k in range(len(plan)) if k not in local]
    results: dict[int, tuple[RowSummary, list[TrialResult]]] = dict(
        zip(remote, evaluate_rows([jobs[k] for k in remote], make_executor(args.ray, args.workers)), strict=True)
    )
    if any(plan[k][3] is not None for k in local):
        import torch

        torch.set_num_threads(1)  # as in a row job: one observation at a time is fastest on one thread
    try:
        for k in sorted(local):
            label, terrain, env, policy, _, specs = plan[k]
            render_mode = "rgb_array" if k == video_row else None
            results[k] = evaluate_row(
                env, policy, specs, args.seconds, label, terrain, on_step=on_step(k), render_mode=render_mode
            )
            if bags is not None:
                bags.close()
    finally:
        if bags is not None:
            bags.close()  # what was recorded up to an error stays readable
    rows: list[RowSummary] = []
    traces: dict[str, list[TrialResult]] = {}
    for k in range(len(plan)):
        row, trials = results[k]
        rows.append(row)
        traces[f"{row.controller} | {row.terrain}"] = trials
        print(f"  {row.controller:12s} {row.terrain:22s} distance {row.distance_mean:6.3f} m, falls {row.falls}")

    ref = next(r for r in rows if r.controller == "Baseline" and r.terrain != "flat")
    flat_ref = next(r for r in rows if r.controller == "Baseline" and r.terrain == "flat")
    print()
    print("| Controller | Terrain | Distance | Velocity | vs Baseline Rough |")
    print("|---|---|---|---|---|")
    for r in rows:
        rel = "Baseline" if r is ref else f"{100 * (r.distance_mean / ref.distance_mean - 1):+.1f}%"
        print(f"| {r.controller} | {r.terrain} | {r.distance_mean:.3f} m | {r.speed_mean:.3f} m/s | {rel} |")
    print()
    print("Performance Comparison:")
    print(f"  Rough vs Flat (baseline): {100 * (ref.distance_mean / flat_ref.distance_mean - 1):+.1f}% distance")
    for r in (r for r in rows if r.controller != "Baseline" and r.terrain != "flat"):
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
        "terrain_seeds": seeds if args.world is None else str(args.world),
        "rows": [vars(r) for r in rows],
        "trials_detail": {k: [t.summary() for t in v] for k, v in traces.items()},
    }
    write_json_atomic(args.json, out)
    print(f"\nwrote {args.json}")
    if args.plot:
        plot_traces(traces, args.plot, f"{args.trials} trials x {args.seconds:g} s")
        print(f"wrote {args.plot}")
    if args.video and frames:
        write_video(frames, args.video)
        print(f"wrote {args.video} ({len(frames)} frames)")
    for path in bags.written if bags is not None else ():
        print(f"wrote bag {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
