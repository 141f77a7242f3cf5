"""The terrain-suite evaluation.

    python training/evaluate_suite.py                   # every kind, levels 1-5, 20 trials a row
    python training/evaluate_suite.py --kinds stairs_up --levels 3 --trials 5
    python training/evaluate_suite.py --ray             # the rows as Ray tasks

Rows per kind and level on test terrains: the default gait, the tuned fixed gait
(gaits/search/, training/search_gait.py), the CasADi gait (gaits/casadi/, examples/tune_gait.py
--suite), the tuned fixed gait with foothold heights from the terrain map
(gaits/search_footholds/, training/search_gait.py --footholds; --no-footholds leaves it out), and
the learned policies (--model, the blind adaptive policy; --residual-model, the blind residual
policy: foot residuals on the default gait; --perceptive-model, an adaptive policy with a height
scan; --extra-model LABEL=PATH, any number, each a row LABEL).
Writes JSON, a Markdown table and a PNG with the 95 % intervals (quadctl.suite_report).
``training/evaluate.py --suite`` runs this script.

The results are on test terrain (``--split test``, from its first seed). ``--split validation``
with ``--seed-offset`` and ``--reset-seed-start`` runs the same rows on validation terrain, for
choices that must not see the test trials (the distillation's teachers per kind and level).
"""

from __future__ import annotations

import argparse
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
from quadctl.errors import UsageError
from quadctl.footholds import Footholds
from quadctl.gait import GaitParams, load_gait
from quadctl.parallel import make_executor
from quadctl.suite import CASADI_ROW, SUITE_LEVELS
from quadctl.suite_report import FOOTHOLD_ROW, RESET_SEED_START, run_suite, write_report
from quadctl.terrain import KINDS, LEVEL_RANGE
from quadctl.training import load_policy, require_policy_kind

REPO = Path(__file__).resolve().parent.parent
POLICY_DIR = REPO / "policies"
GAITS = REPO / "gaits"


def _gait_files(directory: Path):
    def gait_of(kind: str, level: int) -> GaitParams | None:
        path = directory / f"{kind}_L{level}.yaml"
        return load_gait(path) if path.is_file() else None

    return gait_of


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The suite's options."""
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="terrain kinds of the suite")
    p.add_argument(
        "--levels", nargs="+", type=int, choices=LEVEL_RANGE, default=list(SUITE_LEVELS), help="levels of the suite"
    )
    p.add_argument("--suite-json", type=output_path, default=Path("runs/suite.json"), help="where to write the rows")
    p.add_argument("--suite-table", type=output_path, default=Path("runs/suite.md"), help="where to write the table")
    p.add_argument("--suite-plot", type=output_path, default=Path("runs/suite.png"), help="where to write the plot")


def labelled_path(text: str) -> tuple[str, Path]:
    """``LABEL=PATH`` (an existing path) as (label, path), for ``--extra-model``."""
    label, sep, path = text.partition("=")
    if not sep or not label.strip() or not path:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed: LABEL=PATH, e.g. 'Perceptive, z 4 cm=runs/X/selected'")
    if not Path(path).exists():
        raise argparse.ArgumentTypeError(f"{text!r}: {path}: no such file or directory")
    return label.strip(), Path(path)


def run(args: argparse.Namespace) -> int:
    """Run the suite with parsed arguments (model, perceptive_model, residual_model, trials,
    seconds, ray and the suite's own options)."""
    gaits = {
        "Default gait": lambda kind, level: GaitParams(),
        "Tuned fixed gait": _gait_files(GAITS / "search"),
        CASADI_ROW: _gait_files(GAITS / "casadi"),
    }
    footholds = {}
    if not getattr(args, "no_footholds", False):
        gaits[FOOTHOLD_ROW] = _gait_files(GAITS / "search_footholds")
        footholds[FOOTHOLD_ROW] = Footholds()
    policies = {}
    # (row, option, policy path, the action and height scan the row's label promises)
    rows_of = (
        ("Residual RL", "--residual-model", args.residual_model, "residual", False),
        ("Adaptive RL", "--model", args.model, "adaptive", False),
        ("Perceptive adaptive RL", "--perceptive-model", args.perceptive_model, "adaptive", True),
    )
    for name, option, path, action, perceptive in rows_of:
        if path is not None:  # a missing path was refused by path_or_none
            trained = load_policy(Path(path))
            policies[name] = require_policy_kind(trained, option, action=action, perceptive=perceptive)
    for name, path in getattr(args, "extra_model", None) or []:
        if name in policies or name in gaits:
            taken = [*gaits, *policies]
            raise UsageError(f"--extra-model {name}={path}: the label is taken; taken labels: {taken}")
        policies[name] = load_policy(path)
    trial_seeds = {
        "split": getattr(args, "split", "test"),
        "seed_offset": getattr(args, "seed_offset", 0),
        "reset_seed_start": getattr(args, "reset_seed_start", RESET_SEED_START),
    }
    rows, missing = run_suite(
        args.kinds,
        args.levels,
        args.trials,
        args.seconds,
        gaits,
        policies,
        make_executor(args.ray, args.workers),
        footholds,
        **trial_seeds,
    )
    meta = {
        "trials": args.trials,
        "seconds": args.seconds,
        "kinds": args.kinds,
        "levels": args.levels,
        **trial_seeds,
        "policies": {name: str(p.directory) for name, p in policies.items()},
    }
    table = write_report(rows, missing, meta, args.suite_json, args.suite_table, args.suite_plot)
    print(table)
    for line in missing:
        print(f"missing row: {line}")
    print(f"wrote {args.suite_json}, {args.suite_table}, {args.suite_plot}")
    return 0


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--model",
        type=path_or_none,
        default=POLICY_DIR / "adaptive_suite",  # a Path: checked when loaded, not when parsed
        help="adaptive policy ('none' to skip)",
    )
    p.add_argument(
        "--perceptive-model",
        type=path_or_none,
        default=None,
        help="an adaptive policy with a height scan for a side-by-side row (default: none)",
    )
    p.add_argument(
        "--residual-model",
        type=path_or_none,
        default=POLICY_DIR / "residual_suite",
        help="residual-only policy: 12 foot residuals on the default gait ('none' to skip)",
    )
    p.add_argument(
        "--extra-model",
        type=labelled_path,
        action="append",
        metavar="LABEL=PATH",
        help="one more learned policy, as rows LABEL (repeatable)",
    )
    p.add_argument(
        "--no-footholds",
        action="store_true",
        help=f"leave out the {FOOTHOLD_ROW!r} rows (gaits/search_footholds, training/search_gait.py --footholds)",
    )
    p.add_argument("--trials", type=positive_int, default=20, help="trials per row")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument(
        "--split", choices=("test", "validation"), default="test", help="terrain seeds of the trials (default test)"
    )
    p.add_argument(
        "--seed-offset", type=nonnegative_int, default=0, help="trial i walks seed OFFSET + i of the split (default 0)"
    )
    p.add_argument(
        "--reset-seed-start",
        type=nonnegative_int,
        default=RESET_SEED_START,
        help=f"trial i starts from reset seed START + i (default {RESET_SEED_START})",
    )
    add_ray_argument(p, "the rows")
    add_workers_argument(p, "the rows")
    add_arguments(p)
    return run(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
