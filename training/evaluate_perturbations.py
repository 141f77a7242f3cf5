"""Policies under perturbations they never trained on: the deployable policy's test.

    python training/evaluate_perturbations.py            # shipped deployable and reference policies
    python training/evaluate_perturbations.py --model runs/X --reference none --trials 5
    python training/evaluate_perturbations.py --ray      # the rows as Ray tasks

For every condition of :data:`quadctl.envs.randomization.PERTURBATIONS` (nominal; feet friction
x0.3; trunk mass +30 %; servo gain -30 %; 40 ms action latency; 0.5 m/s lateral pushes every 3 s;
all of them together), ``--trials`` trials of ``--seconds`` simulated seconds on held-out rough
terrain (test seeds, ``--level``, courses to ``--x-max``, 25 m by default, longer than any
controller here walks in 17 s; the same terrains and perturbed starts in every row) for the
policy under test (``--model``, by default the shipped deployable policy), the reference
adaptive policy (``--reference``), the model-based baseline (the default gait) and the tuned
fixed gait (``--tuned-gait``: by default the gait ``training/search_gait.py`` found on training
terrains of the same kind and level, ``gaits/search/bumps_L<level>.yaml``; the strongest
constant gait we have, so a learned policy's robustness is compared with it, not only with the
default gait). Each policy runs in the
environment stored with it, its training randomisation replaced by the condition's (no
observation noise: the conditions are the perturbations, nothing else). The latency delays the
policy's action; the controller's joint targets are not delayed, so the baseline (always the zero
action) walks its latency row exactly as its nominal one.

Reported per row: distance (mean, 95 % bootstrap interval), falls, trials that left their
terrain, and the distance as a share of the same controller's nominal row, as JSON and a Markdown
table.
"""

from __future__ import annotations

import sys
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
from quadctl.envs.randomization import PERTURBATIONS
from quadctl.evaluation import RowSummary, trial_specs
from quadctl.fileio import write_json_atomic, write_text_atomic
from quadctl.gait import load_gait
from quadctl.parallel import make_executor
from quadctl.splits import SPLITS, check_split
from quadctl.terrain import DEFAULT_LEVEL, LEVEL_RANGE
from quadctl.training import load_policy
from quadctl.training.fanout import RowJob, evaluate_rows, policy_files

REPO = Path(__file__).resolve().parent.parent
POLICY_DIR = REPO / "policies"
SEARCHED_GAITS = REPO / "gaits" / "search"
#: Reset seeds of the trials: trial i starts from reset seed RESET_SEED_START + i.
RESET_SEED_START = 1000


def table(rows: list[RowSummary], nominal: dict[str, float]) -> str:
    """The Markdown table of the rows (share of nominal against each controller's nominal row)."""
    lines = [
        "| Controller | Condition | Distance (95% CI) | Share of nominal | Falls | Left terrain |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        share = r.distance_mean / nominal[r.controller] if nominal[r.controller] > 0 else float("nan")
        lines.append(
            f"| {r.controller} | {r.terrain} | {r.distance_mean:.2f} m "
            f"({r.distance_ci_low:.2f}-{r.distance_ci_high:.2f}) "
            f"| {100 * share:.0f}% | {r.falls}/{r.trials} | {r.left_terrain} |"
        )
    return "\n".join(lines) + "\n"


def tuned_gait_path(text: str) -> Path | str | None:
    """``--tuned-gait``: ``auto`` (the searched gait of the level, if there is one), ``none``
    (no row), or a gait YAML file that must exist."""
    if text == "auto":
        return text
    return path_or_none(text)


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--model", type=Path, default=POLICY_DIR / "deployable", help="policy directory under test")
    p.add_argument(
        "--reference",
        type=path_or_none,
        default=POLICY_DIR / "adaptive_gait",  # a Path: checked when loaded, not when parsed
        help="reference policy directory reported beside it ('none' to skip)",
    )
    p.add_argument("--no-baseline", action="store_true", help="skip the model-based baseline rows")
    p.add_argument(
        "--tuned-gait",
        type=tuned_gait_path,
        default="auto",
        help="gait YAML of the 'Tuned fixed gait' rows ('auto': gaits/search/bumps_L<level>.yaml; 'none' to skip)",
    )
    p.add_argument("--conditions", nargs="+", choices=list(PERTURBATIONS), help="a subset of the conditions")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--trials", type=positive_int, default=20, help="trials per row")
    p.add_argument("--level", type=int, choices=LEVEL_RANGE, default=DEFAULT_LEVEL, help="rough terrain level")
    p.add_argument(
        "--x-max", type=positive_float, default=25.0, help="end of every row's course [m] (it starts at x = -1 m)"
    )
    p.add_argument(
        "--terrain-seed-start", type=nonnegative_int, default=SPLITS["test"].start, help="first test terrain seed"
    )
    p.add_argument("--json", type=output_path, default=Path("runs/perturbations.json"), help="where to write the rows")
    p.add_argument("--table", type=output_path, default=Path("runs/perturbations.md"), help="where to write the table")
    add_ray_argument(p, "the rows")
    add_workers_argument(p, "the rows")
    args = p.parse_args(argv)  # --trials and --seconds: positive_int and positive_float check them
    seeds = list(range(args.terrain_seed_start, args.terrain_seed_start + args.trials))
    check_split("evaluate_perturbations.py", "--terrain-seed-start", seeds, "test")
    specs = trial_specs(seeds, args.trials, RESET_SEED_START)
    conditions = args.conditions or list(PERTURBATIONS)
    if "nominal" not in conditions:
        conditions = ["nominal", *conditions]  # the share of nominal needs it

    controllers: list[tuple[str, EnvConfig, dict | None]] = []
    for label, path in (("Deployable RL", args.model), ("Reference adaptive RL", args.reference)):
        if path is None:
            continue
        trained = load_policy(Path(path))  # a CheckpointError (missing, unverified): one line, exit 2
        controllers.append((label, trained.env, policy_files(trained.data)))
    if not args.no_baseline:
        controllers.append(("Baseline", EnvConfig(), None))
    tuned = SEARCHED_GAITS / f"bumps_L{args.level}.yaml" if args.tuned_gait == "auto" else args.tuned_gait
    if tuned is not None and (args.tuned_gait != "auto" or tuned.is_file()):
        controllers.append(("Tuned fixed gait", EnvConfig(gait=load_gait(tuned)), None))  # ConfigFileError: exit 2

    jobs = []
    for label, env, files in controllers:
        course = env.replace(terrain_level=args.level, terrain_x_max=args.x_max)  # the same terrains in every row
        trials_env = course.for_trials(args.seconds, seeds=tuple(seeds))
        for condition in conditions:
            config = trials_env.replace(randomization=PERTURBATIONS[condition])
            jobs.append(RowJob(config.to_dict(), files, specs, args.seconds, label, condition))
    print(f"{len(controllers)} controllers x {len(conditions)} conditions, {args.trials} trials x {args.seconds:g} s")
    results = evaluate_rows(jobs, make_executor(args.ray, args.workers))
    rows = [row for row, _ in results]
    nominal = {r.controller: r.distance_mean for r in rows if r.terrain == "nominal"}
    for r in rows:
        print(f"  {r.controller:22s} {r.terrain:34s} {r.distance_mean:6.2f} m, falls {r.falls}/{r.trials}", flush=True)
    text = table(rows, nominal)
    print()
    print(text)
    write_json_atomic(
        args.json,
        {
            "seconds": args.seconds,
            "trials": args.trials,
            "terrain_level": args.level,
            "course_x_max": args.x_max,
            "terrain_seeds": seeds,
            "tuned_gait": None if tuned is None or not Path(tuned).is_file() else str(tuned),
            "conditions": {c: PERTURBATIONS[c].to_dict() for c in conditions},
            "rows": [vars(r) for r in rows],
            "share_of_nominal": {
                f"{r.controller} | {r.terrain}": r.distance_mean / nominal[r.controller] for r in rows
            },
            "trials_detail": {
                f"{row.controller} | {row.terrain}": [t.summary() for t in trials] for row, trials in results
            },
        },
    )
    write_text_atomic(args.table, text)
    print(f"wrote {args.json}, {args.table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
