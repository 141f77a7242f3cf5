"""Does a perceptive policy use its height scan? The same trials with the scan, and with it set to 0.

    python examples/scan_ablation.py                      # policies/adaptive_suite_perceptive: docs/suite.md's rows
    python examples/scan_ablation.py --rows stairs_up:2 --trials 5

Each row (``kind:level``) runs the policy on validation terrains (seeds from 10000, one per trial;
reset seeds 1000 + i) twice: as trained, and with every height-scan entry of its observation set to
0, what flat ground under a trunk standing at the nominal height reads
(:mod:`quadctl.envs.height_scan`). Same terrains and starts both times; distances along the start
heading in simulated time. Writes ``--json`` (runs/scan_ablation.json) and prints a table.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np

from quadctl.cli import ArgumentParser, command, output_path, positive_float, positive_int
from quadctl.envs.walk import QuadrupedWalkEnv
from quadctl.evaluation import RowSummary, run_trial
from quadctl.fileio import write_json_atomic
from quadctl.splits import split_seeds
from quadctl.terrain import KINDS, LEVEL_RANGE
from quadctl.training import load_policy

REPO = Path(__file__).resolve().parent.parent
#: The rows of docs/suite.md (Height scan).
DEFAULT_ROWS = ("bumps:3", "blocks:3", "stairs_up:2", "stairs_down:1", "slopes:3")


def parse_row(text: str) -> tuple[str, int]:
    """``"kind:level"`` as (kind, level) (an argument type)."""
    kind, _, level = text.partition(":")
    if kind not in KINDS or not level.isdigit() or int(level) not in LEVEL_RANGE:
        allowed = f"kind:level, kind one of {list(KINDS)}, level 0-5"
        raise argparse.ArgumentTypeError(f"{text!r} is invalid; allowed: {allowed}")
    return kind, int(level)


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--model", type=Path, default=REPO / "policies" / "adaptive_suite_perceptive", help="policy")
    p.add_argument(
        "--rows", nargs="+", type=parse_row, default=[parse_row(r) for r in DEFAULT_ROWS], help="kind:level rows"
    )
    p.add_argument("--trials", type=positive_int, default=10, help="trials per row and variant")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--json", type=output_path, default=Path("runs/scan_ablation.json"), help="where to write the rows")
    args = p.parse_args(argv)
    rows = args.rows
    trained = load_policy(args.model)
    scan = trained.env.height_scan
    if scan is None:
        p.error(f"--model {args.model}: not a policy trained with a height scan")

    def zero_scan(obs: np.ndarray) -> np.ndarray:
        seen = obs.copy()
        seen[-scan.size :] = 0.0
        return trained.policy(seen)

    seeds = split_seeds("validation", args.trials)
    out = []
    print("| Terrain | Scan | Distance [95% CI] | Falls | Completed |\n|---|---|---|---|---|")
    for kind, level in rows:
        env = QuadrupedWalkEnv(trained.env.for_trials(args.seconds, seeds=tuple(seeds), kind=kind, level=level))
        for variant, policy in (("as trained", trained.policy), ("set to 0", zero_scan)):
            trials = [run_trial(env, policy, args.seconds, seed=1000 + i, terrain_seed=s) for i, s in enumerate(seeds)]
            r = RowSummary.from_trials(variant, f"{kind} L{level}", trials, env.robot.nominal_hip_height)
            done = sum(bool(t.completed) for t in trials)
            print(
                f"| {kind} L{level} | {variant} | {r.distance_mean:.2f} [{r.distance_ci_low:.2f}, "
                f"{r.distance_ci_high:.2f}] m | {r.falls}/{r.trials} | {done}/{r.trials} |"
            )
            out.append({"kind": kind, "level": level, "scan": variant, "completed": done, **asdict(r)})
        env.close()
    write_json_atomic(args.json, {"model": str(args.model), "seeds": list(seeds), "rows": out})
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
