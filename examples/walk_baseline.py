"""Run the baseline trot on flat ground and on rough terrain, in simulated time.

    python examples/walk_baseline.py                       # 17 s, flat + rough, 1 trial each
    python examples/walk_baseline.py --trials 10 --seconds 17 --level 4
    python examples/walk_baseline.py --gait gaits/tuned.yaml --plot walk.png
    MUJOCO_GL=osmesa python examples/walk_baseline.py --video walk.mp4
    python examples/walk_baseline.py --bag runs/walk_bags     # a ROS 2 bag per trial (pip install quadctl[ros2])

Prints distance, mean forward speed, lateral drift, maximum tilt and falls per trial.
"""

from __future__ import annotations

import sys
from pathlib import Path

from quadctl.cli import ArgumentParser, command, nonnegative_int, output_path, positive_float, positive_int
from quadctl.envs import EnvConfig, make_env
from quadctl.evaluation import run_trials, trial_specs, write_video, zero_policy
from quadctl.gait import PARAM_NAMES, load_gait
from quadctl.terrain import DEFAULT_LEVEL, LEVEL_RANGE


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--trials", type=positive_int, default=1, help="trials per terrain (reset seeds 0, 1, ...)")
    p.add_argument("--level", type=int, choices=LEVEL_RANGE, default=DEFAULT_LEVEL, help="rough terrain level")
    p.add_argument("--terrain-seed", type=nonnegative_int, default=20_000, help="first rough terrain seed")
    p.add_argument("--world", type=Path, help="world XML for the rough runs instead of generated terrain")
    p.add_argument("--gait", type=Path, help="gait YAML (default: the robot's default parameters)")
    p.add_argument("--video", type=output_path, help="MP4 of the first rough trial (needs MUJOCO_GL=osmesa or egl)")
    p.add_argument("--plot", type=output_path, help="PNG of x(t) and the gait parameters")
    p.add_argument(
        "--bag",
        type=Path,
        metavar="DIR",
        help="write a ROS 2 bag (MCAP) of every trial into DIR/<terrain>_<trial> (simulated time)",
    )
    args = p.parse_args(argv)
    bags = None
    if args.bag is not None:  # the ros2 extra, imported only when asked for
        from quadctl.ros2 import trial_bags

        names = [f"{terrain}_{trial:03d}" for terrain in ("flat", "rough") for trial in range(args.trials)]
        bags = trial_bags(args.bag, names, needed_for="--bag")

    gait = load_gait(args.gait) if args.gait else None
    frames: list = []
    params_log: dict[str, list] = {}
    traces = {}
    print(f"{'terrain':10s} {'trial':>5s} {'distance':>9s} {'speed':>8s} {'drift':>7s} {'max tilt':>8s} {'fell':>5s}")
    base = EnvConfig(gait=gait).replace(terrain_level=args.level)
    rough_seeds = list(range(args.terrain_seed, args.terrain_seed + args.trials))
    for terrain in ("flat", "rough"):
        if terrain == "flat":
            config, seeds = base.for_trials(args.seconds, world="flat"), None
        elif args.world is not None:
            config, seeds = base.for_trials(args.seconds, world=str(args.world)), None
        else:
            config, seeds = base.for_trials(args.seconds, seeds=tuple(rough_seeds)), rough_seeds
        env = make_env(config, render_mode="rgb_array" if (args.video and terrain == "rough") else None)

        def on_step(e, trial, terrain=terrain):
            if bags is not None:
                bags.on_step(e, f"{terrain}_{trial:03d}")
            if trial != 0:
                return
            params_log.setdefault(terrain, []).append((e.sim.time, e.controller.params.as_array()))
            if args.video and terrain == "rough" and e.steps % 2 == 0:
                frames.append(e.render())

        try:
            results = run_trials(env, zero_policy(env), trial_specs(seeds, args.trials, 0), args.seconds, on_step)
        finally:
            if bags is not None:
                bags.close()  # what was recorded up to an error stays readable
        for i, r in enumerate(results):
            traces.setdefault(terrain, []).append(r)
            print(
                f"{terrain:10s} {i:5d} {r.distance:8.3f}m {r.speed:6.3f}m/s {r.lateral_drift:6.3f}m "
                f"{r.max_tilt_deg:7.1f}° {r.fell!s:>5s}"
            )
        env.close()
    for terrain, rs in traces.items():
        n = len(rs)
        print(
            f"{terrain}: mean distance {sum(r.distance for r in rs) / n:.3f} m, mean speed "
            f"{sum(r.speed for r in rs) / n:.3f} m/s (simulated time), falls {sum(r.fell for r in rs)}/{n}"
        )
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for k, (terrain, rs) in enumerate(traces.items()):
            for j, r in enumerate(rs):
                axes[0].plot(r.t, r.x, color=f"C{k}", alpha=0.6, label=terrain if j == 0 else None)
        axes[0].set_xlabel("simulated time [s]")
        axes[0].set_ylabel("distance along heading [m]")
        axes[0].legend()
        log = params_log.get("rough", [])
        t0 = log[0][0] if log else 0.0
        for k, name in enumerate(PARAM_NAMES):
            axes[1].plot([t - t0 for t, _ in log], [v[k] for _, v in log], label=name)
        axes[1].set_xlabel("simulated time [s]")
        axes[1].set_title("gait parameters (rough trial 0)")
        axes[1].legend(fontsize=8)
        for ax in axes:
            ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)
        plt.close(fig)
        print(f"wrote {args.plot}")
    if args.video and frames:
        write_video(frames, args.video)
        print(f"wrote {args.video} ({len(frames)} frames)")
    for path in bags.written if bags is not None else ():
        print(f"wrote bag {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
