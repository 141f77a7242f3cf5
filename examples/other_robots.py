"""Other robots through quadctl's pipeline: the baseline trot and the QP IK on Unitree Go1 and Solo12.

    python examples/other_robots.py                         # go1 and solo12, 20 + 20 trials each
    python examples/other_robots.py --robots go1 --trials 5 --seconds 10
    python examples/other_robots.py --json runs/other_robots.json

Needs the built-in robots' model files: ``pip install quadctl[robots]`` (example-robot-data).

Each robot is loaded from its URDF alone (``load_robot(name)``: kinematics and IK from Pinocchio,
the MuJoCo model generated from the URDF), and everything robot-sized is scaled from it: the gait
ranges (``GaitRanges.for_robot``), the terrain levels (relative to its hip height), the start
perturbation, the heading hold and the fall height. No number is tuned per robot.

Walking: the baseline controller with the robot's default gait, driving the simulation directly
with the environment's rules (reset to the neutral stance, 250 settling steps, the controller at
50 Hz, physics at 500 Hz, start offsets of +-0.2 m and +-0.2 rad scaled by the leg reach, 17 s
trials, a fall when |roll| or |pitch| exceeds 60 deg, the trunk drops below the scaled fall
height, or the physics diverges), on flat ground and on the smooth bumps at the middle level
(test terrain seeds 20000, ...). Distances are along the start heading, in simulated time.

IK: the QP IK (default settings) along the open-loop trot at the 50 Hz controller rate, timed as
``benchmarks/bench.py``'s ``time_ik`` does (median per tick, the first 20 ticks excluded, medians of
``--repeats`` runs), its errors from an independent forward-kinematics check after the timed loop,
with quadctl's own robot measured in the same process as the reference.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from quadctl.cli import ArgumentParser, command, output_path, positive_float, positive_int
from quadctl.controller import BaselineController
from quadctl.errors import SimulationDivergedError
from quadctl.gait import GaitRanges, TrotGait
from quadctl.ik import IKConfig, WholeLegIK
from quadctl.kinematics import forward_kinematics
from quadctl.robot import Robot, load_robot
from quadctl.robots import BUILTIN_SPECS
from quadctl.sim import Simulation, quat_to_rpy
from quadctl.terrain import MIDDLE_LEVEL
from quadctl.worlds import World, build_world, robot_terrain

CONTROL_DT = 0.02
SETTLE_STEPS = 250
TILT_LIMIT = math.radians(60.0)
#: quadctl's fall height [m] (quadctl.evaluation.FALL_HEIGHT) and start perturbation [m, rad], for its robot.
FALL_HEIGHT = 0.05
START_OFFSET = 0.2
TEST_TERRAIN_SEED = 20_000
RESET_SEED = 1000
#: IK ticks at the start of each timing run left out of its figures (as bench.py's time_ik).
WARMUP_TICKS = 20


def timing_ticks(text: str) -> int:
    """``--ticks``: an integer > :data:`WARMUP_TICKS`, so that some ticks are timed."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value <= WARMUP_TICKS:
        raise argparse.ArgumentTypeError(
            f"{text!r} is invalid; allowed: an integer > {WARMUP_TICKS} (the first {WARMUP_TICKS} ticks are not timed)"
        )
    return value


def make_controller(robot: Robot, ranges: GaitRanges) -> BaselineController:
    """The baseline controller with the robot's default gait and its heading hold scaled by the leg reach."""
    s = robot.scale
    return BaselineController(
        robot, params=ranges.defaults(), ranges=ranges, heading_gain=0.15 * s.reach, max_stride_delta=0.02 * s.reach
    )


def run_trial(robot: Robot, world: World, ranges: GaitRanges, seconds: float, seed: int) -> dict:
    """One trial of ``seconds`` simulated seconds (or until a fall)."""
    sim = Simulation(
        world.model, robot, world.heightfield, substeps_per_control=round(CONTROL_DT / world.model.opt.timestep)
    )
    c = make_controller(robot, ranges)
    s = robot.scale
    rng = np.random.default_rng(seed)
    x, y = (START_OFFSET * s.reach * rng.uniform(-1.0, 1.0, size=2)).tolist()
    yaw = float(rng.uniform(-START_OFFSET, START_OFFSET))
    c.reset()
    stand = c.standing_targets().q_target
    sim.reset(stand, x=x, y=y, yaw=yaw, body_height=c.params.body_height)
    c.reset(stand)
    sim.step(SETTLE_STEPS)
    start = sim.read()
    p0 = start.body_pos[:2].copy()
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    normal = np.array([-heading[1], heading[0]])
    t0 = sim.time
    fall_height = FALL_HEIGHT * s.height
    fell, reason, max_tilt, max_dq, ik_failures = False, None, 0.0, 0.0, 0
    for _ in range(round(seconds / CONTROL_DT)):
        out = c.step(sim.dt_control, sim.body_rpy())
        ik_failures += out.ik_failed
        sim.set_joint_targets(out.q_target)
        try:
            sim.step()
        except SimulationDivergedError as exc:
            fell, reason = True, f"diverged: {exc.reason}"
            break
        r = sim.read()
        rpy = quat_to_rpy(r.body_quat)
        max_tilt = max(max_tilt, float(np.degrees(np.abs(rpy[:2]).max())))
        max_dq = max(max_dq, float(np.abs(r.dq).max()))
        if abs(rpy[0]) > TILT_LIMIT or abs(rpy[1]) > TILT_LIMIT:
            fell, reason = True, "tilt"
            break
        if r.body_pos[2] - sim.terrain_height(r.body_pos[0], r.body_pos[1]) < fall_height:
            fell, reason = True, "low"
            break
    d = sim.read().body_pos[:2] - p0
    duration = sim.time - t0
    distance = float(d @ heading)
    return {
        "distance": distance,
        "speed": distance / duration if duration > 0 else 0.0,
        "lateral_drift": float(abs(d @ normal)),
        "max_tilt_deg": max_tilt,
        "max_joint_speed": max_dq,
        "fell": fell,
        "fall_reason": reason,
        "duration": duration,
        "ik_failures": ik_failures,
    }


def walk(robot: Robot, trials: int, seconds: float) -> dict[str, dict]:
    """20 (``trials``) flat and 20 middle-level bump trials: the rows' summaries and trials."""
    ranges = GaitRanges.for_robot(robot)
    rows = {}
    flat = build_world(level=0, robot=robot)
    for terrain in ("flat", f"bumps L{MIDDLE_LEVEL}"):
        results = []
        for i in range(trials):
            if terrain == "flat":
                world = flat
                terrain_seed = None
            else:
                terrain_seed = TEST_TERRAIN_SEED + i
                world = build_world(spec=robot_terrain(robot, seed=terrain_seed, level=MIDDLE_LEVEL), robot=robot)
            trial = run_trial(robot, world, ranges, seconds, RESET_SEED + i)
            trial["terrain_seed"] = terrain_seed
            results.append(trial)
        dist = np.array([t["distance"] for t in results])
        speed = np.array([t["speed"] for t in results])
        rows[terrain] = {
            "trials": len(results),
            "falls": sum(t["fell"] for t in results),
            "distance_mean": float(dist.mean()),
            "distance_std": float(dist.std()),
            "distance_min": float(dist.min()),
            "speed_mean": float(speed.mean()),
            "froude": float(speed.mean() ** 2 / (9.81 * robot.nominal_hip_height)),
            "max_tilt_deg": max(t["max_tilt_deg"] for t in results),
            "max_joint_speed": max(t["max_joint_speed"] for t in results),
            "ik_failures": sum(t["ik_failures"] for t in results),
            "bump_height_m": None if terrain == "flat" else robot_terrain(robot, level=MIDDLE_LEVEL).max_height,
            "trials_detail": results,
        }
    return rows


def gait_targets(robot: Robot, ticks: int) -> np.ndarray:
    """(ticks, 4, 3) foot targets of the robot's default open-loop trot at the controller rate."""
    params = GaitRanges.for_robot(robot).defaults()
    gait = TrotGait(robot)
    out = np.empty((ticks, 4, 3))
    for i in range(ticks):
        gait.advance(CONTROL_DT, params)
        out[i] = gait.foot_targets(params).p_feet
    return out


def time_ik(robot: Robot, targets: np.ndarray) -> tuple[float, float, float]:
    """(median us per tick, worst foot error [m], mean QPs per tick), the first :data:`WARMUP_TICKS`
    ticks excluded (``targets`` holds more)."""
    ik = WholeLegIK(robot, IKConfig())
    times, qps, solutions = [], [], []
    for target in targets:
        t = time.perf_counter()
        res = ik.solve(target)
        times.append(time.perf_counter() - t)
        qps.append(res.iterations)
        solutions.append(res.q)
    worst = max(float(np.abs(forward_kinematics(robot, q) - t).max()) for q, t in zip(solutions, targets, strict=True))
    return statistics.median(times[WARMUP_TICKS:]) * 1e6, worst, float(np.mean(qps[WARMUP_TICKS:]))


def ik_figures(robot: Robot, reference: Robot, repeats: int, ticks: int) -> dict:
    """IK timing and accuracy of ``robot`` and, in the same runs, of ``reference`` (quadctl's robot)."""
    targets, ref_targets = gait_targets(robot, ticks), gait_targets(reference, ticks)
    runs, ref_runs = [], []
    for _ in range(repeats):
        runs.append(time_ik(robot, targets))
        ref_runs.append(time_ik(reference, ref_targets))
    us = statistics.median(r[0] for r in runs)
    ref_us = statistics.median(r[0] for r in ref_runs)
    return {
        "ik_us_per_tick": us,
        "ik_max_err_m": max(r[1] for r in runs),
        "ik_qps_per_tick": statistics.median(r[2] for r in runs),
        "quadctl_ik_us_per_tick": ref_us,
        "ratio_to_quadctl": us / ref_us,
    }


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--robots", nargs="+", choices=sorted(BUILTIN_SPECS), default=["go1", "solo12"], help="robots")
    p.add_argument("--trials", type=positive_int, default=20, help="trials per terrain")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--repeats", type=positive_int, default=7, help="IK timing runs (medians)")
    p.add_argument(
        "--ticks", type=timing_ticks, default=500, help=f"controller ticks per IK timing run (> {WARMUP_TICKS})"
    )
    p.add_argument(
        "--json", type=output_path, default=Path("runs/other_robots.json"), help="where to write the figures"
    )
    args = p.parse_args(argv)

    reference = load_robot("quadctl")
    report: dict = {"machine": platform.processor() or platform.machine(), "robots": {}}
    for name in args.robots:
        robot = load_robot(name)
        ranges = GaitRanges.for_robot(robot)
        gait = ranges.defaults()
        print(
            f"\n{name}: {robot.total_mass:.2f} kg, leg reach {robot.leg_reach:.3f} m, hip height "
            f"{robot.nominal_hip_height:.3f} m; gait: step {gait.step_length:.3f} m x {gait.step_height:.3f} m, "
            f"cycle {gait.cycle_time:.3f} s, body {gait.body_height:.3f} m"
        )
        for note in robot.notes:
            print(f"  model note: {note}")
        t = time.perf_counter()
        rows = walk(robot, args.trials, args.seconds)
        wall = time.perf_counter() - t
        ik = ik_figures(robot, reference, args.repeats, args.ticks)
        header = ("terrain", "distance mean +- std", "min", "speed", "Froude", "falls", "max tilt")
        print("{:10s} {:>22s} {:>7s} {:>9s} {:>7s} {:>6s} {:>9s}".format(*header))
        for terrain, row in rows.items():
            print(
                f"{terrain:10s} {row['distance_mean']:9.2f} +- {row['distance_std']:4.2f} m "
                f"{row['distance_min']:6.2f} m "
                f"{row['speed_mean']:6.3f} m/s {row['froude']:7.3f} {row['falls']:3d}/{row['trials']:<2d} "
                f"{row['max_tilt_deg']:6.1f} deg"
            )
        print(
            f"IK along the trot: {ik['ik_us_per_tick']:.1f} us per tick "
            f"(quadctl's robot {ik['quadctl_ik_us_per_tick']:.1f} us, "
            f"ratio {ik['ratio_to_quadctl']:.2f}), worst foot error {ik['ik_max_err_m']:.2e} m, "
            f"{ik['ik_qps_per_tick']:.1f} QPs per tick"
        )
        report["robots"][name] = {
            "mass_kg": robot.total_mass,
            "leg_reach_m": robot.leg_reach,
            "hip_height_m": robot.nominal_hip_height,
            "gait": gait.to_dict(),
            "notes": list(robot.notes),
            "walking": rows,
            "walking_wall_s": wall,
            "ik": ik,
            "sources": [list(s) for s in robot.spec.sources],
        }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(report, indent=2))
    print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
