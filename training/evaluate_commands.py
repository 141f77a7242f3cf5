"""Velocity-command tracking over a grid of commands, model-based controller and learned policy.

    python training/evaluate_commands.py                       # the shipped command policy
    python training/evaluate_commands.py --model runs/X --grid 3 3 3 --seconds 6

For every command of a vx x vy x yaw-rate grid over the command box, one trial of ``--seconds``
simulated seconds on flat ground and one on held-out rough terrain (smooth bumps, middle level,
test seeds), with the command fixed for the trial (``reset(options={"command": ...})``), for:

- ``Model-based``: the command-following gait alone (zero action, the environment's controller);
- ``Learned``: the policy (--model) in its own environment (``--hold-params``: with the
  commands' ``hold_params`` on, so that under the zero command the gait keeps its parameters).

Tracking errors are measured after a settle of ``--settle`` seconds (simulated time), at every
policy step, on the trunk's velocity in the body frame against (vx, vy) and its yaw rate against
the command, two ways: averaged over a trailing window of ``--window`` seconds (the primary
figure: a trot's trunk sways and yaws within every cycle, which is not a tracking error), and
instantaneous (every step's value). The RMS over the grid's steps is reported, with falls and a
per-command breakdown, and ``--zero-trials`` trials of the zero command per terrain (how far the
trunk moved from its reset in ``--seconds``), as JSON, a Markdown table and a PNG heat map of the
velocity error over (vx, yaw rate).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from quadctl.cli import (
    ArgumentParser,
    command,
    nonnegative_float,
    nonnegative_int,
    output_path,
    path_or_none,
    positive_float,
    positive_int,
)
from quadctl.command_tracking import command_grid, summarise_tracking, track_command, zero_command_trials
from quadctl.envs import make_env
from quadctl.envs.command_walk import CommandWalkEnv, command_terrain
from quadctl.envs.config import EnvConfig
from quadctl.fileio import atomic_path, write_json_atomic, write_text_atomic
from quadctl.splits import split_seeds
from quadctl.terrain import LEVEL_RANGE, MIDDLE_LEVEL
from quadctl.training import load_policy

POLICY_DIR = Path(__file__).resolve().parent.parent / "policies"
RESET_SEED_START = 1000
ZERO_SEED_START = 2000


def _mean_of_standing(errors: list[float]) -> float:
    """Mean RMS velocity error of a heat-map cell over its trials that did not fall (NaN): NaN,
    a blank cell, where every one fell."""
    standing = [e for e in errors if not np.isnan(e)]
    return float(np.mean(standing)) if standing else float("nan")


def heat_map(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(results)
    fig, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 3.6), squeeze=False)
    for ax, key in zip(axes[0], keys, strict=True):
        cells: dict[tuple[float, float], list[float]] = {}
        for row in results[key]["per_command"]:
            vx, _, wz = row["command"]
            err = row["rms_velocity_error"] if not row["fell"] else np.nan
            cells.setdefault((vx, wz), []).append(err)
        vxs = sorted({k[0] for k in cells})
        wzs = sorted({k[1] for k in cells})
        grid = np.array([[_mean_of_standing(cells[(vx, wz)]) for vx in vxs] for wz in wzs])
        im = ax.imshow(grid, origin="lower", cmap="viridis", vmin=0.0, vmax=max(0.3, float(np.nanmax(grid))))
        ax.set_xticks(range(len(vxs)), [f"{v:.2f}" for v in vxs], fontsize=7)
        ax.set_yticks(range(len(wzs)), [f"{v:.2f}" for v in wzs], fontsize=7)
        ax.set_xlabel("vx command [m/s]")
        ax.set_ylabel("yaw-rate command [rad/s]")
        ax.set_title(f"{key}\nRMS velocity error [m/s] (mean over vy)", fontsize=8)
        fig.colorbar(im, ax=ax, fraction=0.046)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--model",
        type=path_or_none,
        default=POLICY_DIR / "command_walk",  # a Path: checked when loaded, not when parsed
        help="command policy directory ('none': skip)",
    )
    p.add_argument(
        "--grid", nargs=3, type=positive_int, default=[5, 3, 5], metavar=("NVX", "NVY", "NYAW"), help="grid size"
    )
    p.add_argument("--seconds", type=positive_float, default=10.0, help="simulated seconds per command")
    p.add_argument("--settle", type=nonnegative_float, default=1.0, help="seconds before errors are measured")
    p.add_argument("--window", type=positive_float, default=0.5, help="averaging window of the primary errors [s]")
    p.add_argument(
        "--level", type=int, choices=LEVEL_RANGE, default=MIDDLE_LEVEL, help="rough terrain level (smooth bumps)"
    )
    p.add_argument(
        "--zero-trials", type=nonnegative_int, default=10, help="zero-command trials per terrain (trunk drift)"
    )
    p.add_argument(
        "--hold-params",
        action="store_true",
        help="run the policy with its commands' hold_params on: under the zero command the gait keeps its "
        "parameters (the policy's parameter deltas are ignored, its residuals act)",
    )
    p.add_argument("--json", type=output_path, default=Path("runs/commands.json"), help="where to write the results")
    p.add_argument("--table", type=output_path, default=Path("runs/commands.md"), help="where to write the table")
    p.add_argument("--plot", type=output_path, default=Path("runs/commands.png"), help="where to write the heat map")
    args = p.parse_args(argv)
    if args.seconds <= args.settle:
        p.error(f"--seconds {args.seconds:g} must exceed --settle {args.settle:g}")

    base = CommandWalkEnv.default_config
    policy, policy_env = None, None
    if args.model is not None:
        trained = load_policy(args.model)
        policy, policy_env = trained.policy, trained.env
        if args.hold_params:
            policy_env = policy_env.replace(commands=dataclasses.replace(policy_env.commands, hold_params=True))
    commands = command_grid(base.commands.ranges, tuple(args.grid))
    seeds = list(split_seeds("test", max(len(commands), args.zero_trials)))
    terrains = {
        "flat": (command_terrain(0, (seeds[0],)), [None] * len(seeds)),
        f"rough bumps L{args.level} (test)": (command_terrain(args.level, tuple(seeds)), seeds),
    }
    controllers: dict[str, tuple[EnvConfig, object]] = {"Model-based": (base, None)}
    if policy is not None:
        controllers["Learned"] = (policy_env, policy)
    results, zero = {}, {}
    for cname, (env_base, pol) in controllers.items():
        for tname, (terrain, tseeds) in terrains.items():
            config = env_base.replace(terrain=terrain, episode_seconds=args.seconds + 1.0, randomization=None)
            env = make_env(config)
            trials = [
                track_command(env, pol, cmd, args.seconds, args.settle, args.window, RESET_SEED_START + i, tseeds[i])
                for i, cmd in enumerate(commands)
            ]
            env.close()
            results[f"{cname} | {tname}"] = s = summarise_tracking(trials)
            print(
                f"{cname:12s} {tname:24s} RMS (vx, vy) {s['rms_velocity_error']:.3f} m/s, yaw rate "
                f"{s['rms_yaw_rate_error']:.3f} rad/s ({args.window:g} s windows), falls {s['falls']}/{s['trials']}",
                flush=True,
            )
            # Zero command: how far the trunk drifts while told to stand (from reset to the end).
            env = make_env(config)
            n = args.zero_trials
            still = zero_command_trials(
                env,
                pol,
                args.seconds,
                args.settle,
                args.window,
                range(ZERO_SEED_START, ZERO_SEED_START + n),
                tseeds[:n],
            )
            env.close()
            if still:
                zero[f"{cname} | {tname}"] = z = summarise_tracking(still)
                print(
                    f"{cname:12s} {tname:24s} zero command: trunk moved at most {z['max_displacement'] * 100:.1f} cm "
                    f"in {args.seconds:g} s, falls {z['falls']}/{z['trials']}",
                    flush=True,
                )
    lines = [
        f"| Controller | Terrain | RMS (vx, vy) error, {args.window:g} s | RMS yaw-rate error, {args.window:g} s "
        "| instantaneous (vx, vy) / yaw rate | Falls | Left terrain |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, s in results.items():
        cname, tname = key.split(" | ")
        lines.append(
            f"| {cname} | {tname} | {s['rms_velocity_error']:.3f} m/s | {s['rms_yaw_rate_error']:.3f} rad/s | "
            f"{s['rms_velocity_error_instant']:.3f} m/s / {s['rms_yaw_rate_error_instant']:.3f} rad/s | "
            f"{s['falls']}/{s['trials']} | {s['left_terrain']} |"
        )
    if zero:
        lines += [
            "",
            f"| Controller | Terrain | Zero command: largest trunk displacement in {args.seconds:g} s | Falls |",
            "|---|---|---|---|",
        ]
        for key, z in zero.items():
            cname, tname = key.split(" | ")
            lines.append(f"| {cname} | {tname} | {z['max_displacement'] * 100:.1f} cm | {z['falls']}/{z['trials']} |")
    table = "\n".join(lines) + "\n"
    print(table)
    meta = {
        "grid": args.grid,
        "seconds": args.seconds,
        "settle": args.settle,
        "window": args.window,
        "hold_params": args.hold_params,
        "commands": commands,
    }
    write_json_atomic(args.json, {**meta, "results": results, "zero_command": zero})
    write_text_atomic(args.table, table)
    heat_map(results, args.plot)
    print(f"wrote {args.json}, {args.table}, {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
