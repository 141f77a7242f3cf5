"""Tune the nominal gait parameters offline (CasADi + IPOPT), save them, and check them in MuJoCo.

    python examples/tune_gait.py                          # level 4, cost of transport at 0.4 m/s
    python examples/tune_gait.py --objective speed        # the fastest feasible gait
    python examples/tune_gait.py --trials 10 --no-verify
    python examples/tune_gait.py --suite                  # a calibrated gait per suite kind and level

The tuned parameters are saved as a named gait configuration (default gaits/tuned.yaml) that
BaselineController(params=load_gait(...)), the environments (``EnvConfig(gait=...)``, or
``gait="gaits/tuned.yaml"`` as a keyword) and training presets (``env: {gait: gaits/tuned.yaml}``) load.
The MuJoCo check uses terrain seeds 30000 and up, outside the train/validation/test split of
quadctl.splits: it compares two fixed gaits and chooses nothing.

--suite: for every terrain kind and level of the suite, the speed-optimal gait under the servo's
real limits and the course's clearance, calibrated in MuJoCo on training terrain within 2 % of the
simulated seconds the fixed-gait search (training/search_gait.py) spent on it
(quadctl.tuning_calibration); saved as gaits/casadi/<kind>_L<level>.yaml.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import yaml

from quadctl.cli import ArgumentParser, command, nonnegative_int, output_path, plain_name, positive_float, positive_int
from quadctl.envs.config import EnvConfig
from quadctl.evaluation import RowSummary, evaluate_row, trial_specs
from quadctl.fileio import write_text_atomic
from quadctl.gait import PARAM_NAMES, GaitParams, save_gait
from quadctl.robot import load_robot
from quadctl.splits import split_seeds
from quadctl.suite import SUITE_LEVELS, suite_terrain
from quadctl.terrain import DEFAULT_LEVEL, KINDS, LEVEL_RANGE
from quadctl.tuning import TuningConfig, tune_gait
from quadctl.tuning_calibration import CalibrationConfig, calibrated_gait


def verify(params: GaitParams, trials: int, seconds: float, level: int, seed_start: int) -> dict[str, RowSummary]:
    """The baseline with these parameters: ``trials`` trials on flat ground and on rough terrain."""
    config = EnvConfig(gait=params).replace(terrain_level=level)
    seeds = list(range(seed_start, seed_start + trials))
    flat, _ = evaluate_row(
        config.for_trials(seconds, world="flat"), None, trial_specs(None, trials, 0), seconds, "", "flat"
    )
    rough, _ = evaluate_row(
        config.for_trials(seconds, seeds=tuple(seeds)),
        None,
        trial_specs(seeds, trials, 0),
        seconds,
        "",
        f"rough L{level}",
    )
    return {"flat": flat, "rough": rough}


REPO = Path(__file__).resolve().parent.parent


def suite(args: argparse.Namespace) -> int:
    """A calibrated CasADi gait per suite kind and level, within 2 % of the search's simulated seconds."""
    robot = load_robot()
    for kind in args.kinds:
        for level in args.levels:
            search_file = REPO / "gaits" / "search" / f"{kind}_L{level}.yaml"
            if not search_file.is_file():
                print(f"{kind} L{level}: no {search_file} (run training/search_gait.py first): skipped")
                continue
            search_s = float(yaml.safe_load(search_file.read_text())["source"]["search_sim_seconds"])
            budget = 0.02 * search_s
            base = EnvConfig(terrain=suite_terrain(kind, level, split_seeds("train", 1)))
            t0 = time.perf_counter()
            result = calibrated_gait(robot, base, CalibrationConfig(budget_s=budget))
            p = result.params
            source = {
                "tool": "examples/tune_gait.py --suite",
                "kind": kind,
                "level": level,
                "calibration_sim_seconds": result.sim_seconds,
                "search_sim_seconds": search_s,
                "share_of_search": result.sim_seconds / search_s,
                "candidates": len(result.history),
                "calibration_speed": result.speed,
                "calibration_falls": result.falls,
                "calibration_max_tilt_deg": result.max_tilt_deg,
                "calibration_safe": result.safe,
            }
            path = save_gait(REPO / "gaits" / "casadi" / f"{kind}_L{level}.yaml", f"casadi_{kind}_L{level}", p, source)
            print(
                f"{kind:11s} L{level}: h {p.step_height:.3f} L {p.step_length:.3f} T {p.cycle_time:.3f} "
                f"b {p.body_height:.3f}, {result.speed:.3f} m/s, falls {result.falls} in calibration; "
                f"{result.sim_seconds:.0f} sim-s = {100 * result.sim_seconds / search_s:.1f} % of the search's, "
                f"{time.perf_counter() - t0:.0f} s wall; wrote {path}",
                flush=True,
            )
    return 0


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--level", type=int, choices=LEVEL_RANGE, default=DEFAULT_LEVEL, help="terrain level (sets the swing clearance)"
    )
    p.add_argument(
        "--objective", choices=("cot", "speed"), default="cot", help="cost of transport at --speed, or top speed"
    )
    p.add_argument("--speed", type=positive_float, default=0.4, help="required nominal speed for --objective cot [m/s]")
    p.add_argument("--clearance", type=positive_float, help="swing clearance [m] (default: bump height + 1 cm)")
    p.add_argument(
        "--name", type=plain_name, default="tuned", help="name of the gait (and of its file, gaits/<name>.yaml)"
    )
    p.add_argument("--out", type=output_path, help="gait YAML (default gaits/<name>.yaml)")
    p.add_argument("--trials", type=positive_int, default=5, help="MuJoCo trials per row")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per MuJoCo trial")
    p.add_argument(
        "--terrain-seed-start", type=nonnegative_int, default=30_000, help="held-out terrain seeds for the check"
    )
    p.add_argument("--no-verify", action="store_true", help="skip the MuJoCo check of the tuned gait")
    p.add_argument("--json", type=output_path, default=Path("runs/tune_gait.json"), help="where to write the report")
    p.add_argument("--suite", action="store_true", help="a calibrated gait for every suite kind and level")
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="with --suite: terrain kinds")
    p.add_argument(
        "--levels", nargs="+", type=int, choices=LEVEL_RANGE, default=list(SUITE_LEVELS), help="with --suite: levels"
    )
    args = p.parse_args(argv)
    if args.suite:
        return suite(args)

    robot = load_robot()
    config = TuningConfig(
        level=args.level, objective=args.objective, required_speed=args.speed, clearance=args.clearance
    )
    result = tune_gait(robot, config)
    d, t = result.default, result.params
    print(
        f"IPOPT: {result.status} in {result.iterations} iterations, {result.solve_time_s:.3f} s; "
        f"max constraint violation (checked with Pinocchio, all legs): {result.max_violation:.2e}"
    )
    print(f"\n{'parameter':14s} {'default':>10s} {'tuned':>10s}")
    for name in PARAM_NAMES:
        print(f"{name:14s} {getattr(d, name):10.4f} {getattr(t, name):10.4f}")
    print(f"{'nominal speed':14s} {d.nominal_speed():10.4f} {t.nominal_speed():10.4f}  [m/s]")
    print("\nactive constraints:")
    for line in result.active:
        print(f"  {line}")
    out = args.out or Path("gaits") / f"{args.name}.yaml"
    source = {
        "tool": "examples/tune_gait.py",
        "objective": args.objective,
        "level": args.level,
        "required_speed": args.speed if args.objective == "cot" else None,
        "ipopt_status": result.status,
        "max_violation": result.max_violation,
    }
    save_gait(out, args.name, t, source)
    print(f"\nsaved {out}")
    report = {
        "default": d.to_dict(),
        "tuned": t.to_dict(),
        "solve_time_s": result.solve_time_s,
        "iterations": result.iterations,
        "status": result.status,
        "max_violation": result.max_violation,
        "active": result.active,
    }
    if not args.no_verify:
        print(
            f"\nMuJoCo check: {args.trials} trials x {args.seconds:g} s per row (rough terrain seeds "
            f"{args.terrain_seed_start}..., level {args.level})"
        )
        rows = {
            "default": verify(d, args.trials, args.seconds, args.level, args.terrain_seed_start),
            "tuned": verify(t, args.trials, args.seconds, args.level, args.terrain_seed_start),
        }
        print(f"{'gait':8s} {'terrain':10s} {'distance':>9s} {'speed':>7s} {'falls':>5s} {'max tilt':>8s}")
        for g, by_terrain in rows.items():
            for terrain, r in by_terrain.items():
                print(
                    f"{g:8s} {terrain:10s} {r.distance_mean:8.3f}m {r.speed_mean:6.3f} {r.falls:5d} "
                    f"{r.max_tilt_deg:7.1f}"
                )
        for terrain in ("flat", "rough"):
            ratio = rows["tuned"][terrain].speed_mean / rows["default"][terrain].speed_mean
            print(
                f"tuned / default speed on {terrain}: {ratio:.2f}x; falls {rows['tuned'][terrain].falls} vs "
                f"{rows['default'][terrain].falls}"
            )
            report[f"speed_ratio_{terrain}"] = ratio
        report["rows"] = {g: {k: vars(v) for k, v in r.items()} for g, r in rows.items()}
    write_text_atomic(args.json, json.dumps(report, indent=2, default=float))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
