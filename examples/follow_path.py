"""Follow a path with velocity commands: a figure-eight on rough terrain.

    python examples/follow_path.py                        # the shipped command policy
    python examples/follow_path.py --model none           # the command-following gait alone
    python examples/follow_path.py --speed 0.4 --laps 2 --video runs/follow_path.mp4

The path is a lemniscate of Bernoulli (half-width ``--size``, about 5.2 x size long per lap),
turned so that it leaves the robot's start along its heading; the terrain is held-out smooth
bumps at the middle level (a test seed), 30 m x 20 m around the start. The outer loop runs at the
policy rate, in simulated time, and turns the path into a body-frame command (vx, vy, yaw rate)
each step:

- progress: the nearest point of the path within a window ahead of the last one (the path
  crosses itself, so the search never jumps to the other branch);
- translation: ``--speed`` towards the point ``--lookahead`` metres further along the path, in
  the body frame (so a cross-track error is corrected by a sideways step as well as by turning);
- yaw rate: the path's curvature times the speed (feed-forward) plus ``--heading-gain`` times the
  heading error against the path's tangent at the lookahead point;

each clipped to the command box. The command goes to the environment by
``env.set_command(...)``, which fixes it until the next call and returns the observation with it.

Reported (JSON): the cross-track error (distance from the trunk to the path) as RMS and maximum
after ``--settle`` seconds, laps completed, fall, and whether the robot left its terrain; plotted
(PNG): the path and the trunk's trajectory; optionally an MP4 from the tracking camera.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from quadctl.cli import ArgumentParser, command, nonnegative_float, nonnegative_int, output_path, positive_float
from quadctl.envs import make_env
from quadctl.envs.command_walk import CommandWalkEnv, command_terrain
from quadctl.evaluation import write_video
from quadctl.fileio import atomic_path, write_json_atomic
from quadctl.sim import quat_to_rpy
from quadctl.splits import split_seeds
from quadctl.terrain import LEVEL_RANGE, MIDDLE_LEVEL
from quadctl.training import load_policy

POLICY_DIR = Path(__file__).resolve().parent.parent / "policies"


class Path2D:
    """A closed planar path as a dense polyline with arc length, tangent heading and curvature."""

    def __init__(self, points: np.ndarray) -> None:
        self.points = points
        seg = np.diff(points, axis=0)
        self.s = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
        self.length = float(self.s[-1])
        d = np.gradient(points, self.s, axis=0)
        dd = np.gradient(d, self.s, axis=0)
        self.heading = np.arctan2(d[:, 1], d[:, 0])
        self.curvature = (d[:, 0] * dd[:, 1] - d[:, 1] * dd[:, 0]) / np.maximum(np.hypot(d[:, 0], d[:, 1]) ** 3, 1e-9)

    def index_at(self, s: float) -> int:
        """The polyline index at arc length ``s`` (wrapping around laps)."""
        return int(np.searchsorted(self.s, s % self.length).clip(0, len(self.s) - 1))


def figure_eight(size: float, n: int = 4000) -> Path2D:
    """A lemniscate of Bernoulli of half-width ``size`` [m] through the origin, leaving it along +x."""
    t = np.linspace(math.pi / 2, math.pi / 2 + 2 * math.pi, n)
    den = 1.0 + np.sin(t) ** 2
    x, y = size * np.cos(t) / den, size * np.sin(t) * np.cos(t) / den
    c, s = math.cos(3 * math.pi / 4), math.sin(3 * math.pi / 4)  # its tangent at the origin is -135 deg
    return Path2D(np.stack([c * x - s * y, s * x + c * y], axis=1))


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class PathFollower:
    """The outer loop: path, progress and the command of each step (see the module docstring)."""

    def __init__(self, path: Path2D, ranges, speed: float, lookahead: float, heading_gain: float) -> None:
        self.path, self.ranges = path, ranges
        self.speed, self.lookahead, self.heading_gain = speed, lookahead, heading_gain
        self.progress = 0.0  # arc length travelled, over laps [m]

    def command(self, xy: np.ndarray, yaw: float) -> tuple[float, float, float]:
        p = self.path
        # nearest point within [progress - 0.2 m, progress + 1 m]: never the other branch
        window = self.progress + np.linspace(-0.2, 1.0, 121)
        idx = np.array([p.index_at(s) for s in window])
        d = np.hypot(p.points[idx, 0] - xy[0], p.points[idx, 1] - xy[1])
        self.progress = max(self.progress, float(window[int(np.argmin(d))]))
        target = p.index_at(self.progress + self.lookahead)
        dx, dy = p.points[target] - xy
        c, s = math.cos(yaw), math.sin(yaw)
        bx, by = c * dx + s * dy, -s * dx + c * dy  # lookahead point in the body frame
        norm = max(math.hypot(bx, by), 1e-6)
        vx = float(np.clip(self.speed * bx / norm, *self.ranges.vx))
        vy = float(np.clip(self.speed * by / norm, *self.ranges.vy))
        here = p.index_at(self.progress)
        wz = self.speed * float(p.curvature[here]) + self.heading_gain * wrap(float(p.heading[target]) - yaw)
        return vx, vy, float(np.clip(wz, *self.ranges.yaw_rate))

    def cross_track(self, xy: np.ndarray) -> float:
        """Distance from ``xy`` to the path near the current progress [m]."""
        p = self.path
        idx = np.array([p.index_at(s) for s in self.progress + np.linspace(-1.0, 1.0, 401)])
        return float(np.min(np.hypot(p.points[idx, 0] - xy[0], p.points[idx, 1] - xy[1])))


def run(args: argparse.Namespace) -> dict:
    base = CommandWalkEnv.default_config
    policy = None
    env_config = base
    if args.model != "none":
        trained = load_policy(Path(args.model))
        policy, env_config = trained.policy, trained.env
    path = figure_eight(args.size)
    seconds = args.laps * path.length / args.speed + 2.0
    terrain_seed = split_seeds("test", 1)[0] + args.terrain_index
    config = env_config.replace(
        terrain=command_terrain(args.level, (terrain_seed,)), episode_seconds=seconds + 1.0, randomization=None
    )
    env = make_env(config, render_mode="rgb_array" if args.video else None)
    follower = PathFollower(path, config.commands.ranges, args.speed, args.lookahead, args.heading_gain)
    obs, _ = env.reset(seed=args.seed, options={"command": (0.0, 0.0, 0.0), "randomize": False})
    sim = env.sim
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    trajectory, errors, commands, frames = [], [], [], []
    fell, left = False, False
    hf = sim.heightfield
    for step in range(round(seconds / env.dt_policy)):
        r = sim.read()
        xy = r.body_pos[:2].copy()
        yaw = float(quat_to_rpy(r.body_quat)[2])
        cmd = follower.command(xy, yaw)
        obs = env.set_command(*cmd)
        obs, _, terminated, truncated, info = env.step(zero if policy is None else policy(obs))
        r = sim.read()
        xy = r.body_pos[:2].copy()
        trajectory.append(xy.tolist())
        commands.append(list(cmd))
        if sim.time >= args.settle:
            errors.append(follower.cross_track(xy))
        if hf is not None and not hf.contains(float(xy[0]), float(xy[1])):
            left = True
        if args.video and step % 2 == 0:
            frames.append(env.render())
        if terminated or info.get("diverged"):
            fell = True
            break
        if truncated or follower.progress >= args.laps * path.length:
            break
    env.close()
    e = np.array(errors)
    out = {
        "controller": "model-based" if policy is None else str(args.model),
        "path": {"kind": "lemniscate of Bernoulli", "size": args.size, "length": path.length, "laps": args.laps},
        "speed": args.speed,
        "lookahead": args.lookahead,
        "heading_gain": args.heading_gain,
        "terrain": {"kind": "bumps", "level": args.level, "seed": terrain_seed},
        "simulated_seconds": sim.time,
        "laps_completed": follower.progress / path.length,
        "cross_track_rms": float(np.sqrt(np.mean(e**2))) if e.size else float("nan"),
        "cross_track_max": float(e.max()) if e.size else float("nan"),
        "fell": fell,
        "left_terrain": left,
        "trajectory": trajectory,
        "commands": commands,
    }
    if args.plot:
        plot(path, np.array(trajectory), out, args.plot)
    if args.video and frames:
        write_video(frames, args.video)
    return out


def plot(path: Path2D, trajectory: np.ndarray, out: dict, where: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(path.points[:, 0], path.points[:, 1], "k--", lw=1, label="path")
    ax.plot(trajectory[:, 0], trajectory[:, 1], lw=1.2, label="trunk")
    ax.plot([0], [0], "go", ms=5, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(
        f"{out['controller']}: cross-track RMS {out['cross_track_rms']:.3f} m, max {out['cross_track_max']:.3f} m, "
        f"{out['laps_completed']:.2f} laps{', FELL' if out['fell'] else ''}",
        fontsize=8,
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(where) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--model", default=str(POLICY_DIR / "command_walk"), help="command policy directory, or 'none'")
    p.add_argument("--size", type=positive_float, default=2.5, help="half-width of the figure-eight [m]")
    p.add_argument("--speed", type=positive_float, default=0.5, help="speed along the path [m/s]")
    p.add_argument("--laps", type=positive_float, default=1.0, help="laps to walk")
    p.add_argument("--lookahead", type=positive_float, default=0.4, help="lookahead along the path [m]")
    p.add_argument("--heading-gain", type=float, default=1.5, help="yaw-rate gain on the heading error [1/s]")
    p.add_argument("--settle", type=nonnegative_float, default=1.0, help="simulated seconds before errors count")
    p.add_argument("--level", type=int, choices=LEVEL_RANGE, default=MIDDLE_LEVEL, help="terrain level (smooth bumps)")
    p.add_argument(
        "--terrain-index", type=nonnegative_int, default=0, help="which test terrain (0 = the first test seed)"
    )
    p.add_argument("--seed", type=nonnegative_int, default=0, help="reset seed")
    p.add_argument("--json", type=output_path, default=Path("runs/follow_path.json"), help="where to write the results")
    p.add_argument("--plot", type=output_path, default=Path("runs/follow_path.png"), help="path vs trajectory PNG")
    p.add_argument("--video", type=output_path, help="MP4 of the run (tracking camera)")
    args = p.parse_args(argv)  # --speed, --laps, --size and --lookahead: positive_float checks them
    out = run(args)
    write_json_atomic(args.json, out)
    print(
        f"{out['controller']}: cross-track RMS {out['cross_track_rms']:.3f} m (max {out['cross_track_max']:.3f} m) "
        f"over {out['laps_completed']:.2f} laps in {out['simulated_seconds']:.1f} s simulated; "
        f"fell: {out['fell']}, left terrain: {out['left_terrain']}"
    )
    print(f"wrote {args.json}" + (f", {args.plot}" if args.plot else "") + (f", {args.video}" if args.video else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
