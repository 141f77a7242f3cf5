"""Trained policies side by side on the same validation trials, ranked by the checkpoint rule.

    python training/validate_policies.py policies/A policies/B runs/C --workers 2
    python training/validate_policies.py policies/A policies/B --json runs/validation.json --ray

Each directory (an exported policy or a run directory: its ``config.yaml`` and pickle-free
``policy/``) walks ``--trials`` validation terrains in its own environment (a curriculum run on
each of its kinds at the middle level), as ``training/select_checkpoint.py`` validates a
checkpoint, and the same rule ranks them: fewest falls, then the largest mean distance.

Policies that were each chosen on validation trials are best compared on trials none of them was
chosen on: the defaults (validation terrain seeds 10040 and up, reset seeds 5040 and up) follow
the two sets of 20 that ``select_checkpoint.py`` uses (from 10000 and 5000) and its ``--confirm``
(from 10020 and 5020).

Prints a table (falls and mean distance, per kind under a curriculum) and writes ``--json``: the
trial settings, every row (as select_checkpoint.py records them, named by directory) and the order.
"""

from __future__ import annotations

from pathlib import Path

from quadctl.cli import (
    ArgumentParser,
    add_ray_argument,
    add_workers_argument,
    command,
    nonnegative_int,
    output_path,
    positive_float,
    positive_int,
)
from quadctl.fileio import write_json_atomic
from quadctl.parallel import make_executor
from quadctl.policy_format import POLICY_DIR, read_policy_dir
from quadctl.splits import check_split
from quadctl.training import read_run_config
from quadctl.training.fanout import rank_key, validation_rows
from quadctl.training.policies import CONFIG_FILE, check_policy_env

#: The first validation terrain seed and reset seed: after select_checkpoint.py's first set of 20
#: trials (10000, 5000) and its confirmation's (10020, 5020).
SEED_START, RESET_SEED_START = 10_040, 5_040


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("policies", type=Path, nargs="+", help="policy or run directories")
    p.add_argument("--trials", type=positive_int, default=20, help="validation trials per policy (per kind)")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument("--seed-start", type=nonnegative_int, default=SEED_START, help="first validation terrain seed")
    p.add_argument("--reset-seed-start", type=nonnegative_int, default=RESET_SEED_START, help="first reset seed")
    p.add_argument("--json", type=output_path, help="where to write the rows")
    add_ray_argument(p, "the policies' trials")
    add_workers_argument(p, "the policies' trials")
    args = p.parse_args(argv)
    seeds = list(range(args.seed_start, args.seed_start + args.trials))
    check_split("validate_policies.py", "--seed-start", seeds, "validation")
    if len(set(args.policies)) != len(args.policies):
        p.error("a policy directory is named twice")
    configs = []
    for home in args.policies:  # every directory checked before any trial runs
        config = read_run_config(home)
        check_policy_env(read_policy_dir(home / POLICY_DIR), config.env, home / CONFIG_FILE, home / POLICY_DIR)
        if config.env.commands is not None:
            p.error(f"{home} was trained with commands: rank it with select_checkpoint.py's tracking rule")
        configs.append(config)
    executor = make_executor(args.ray, args.workers)
    envs = [c.env for c in configs]
    found = validation_rows(envs, args.policies, seeds, args.reset_seed_start, args.seconds, executor)
    rows = []
    for home, row in zip(args.policies, found, strict=True):
        rows.append({"policy": str(home), **row})
        kinds = " ".join(
            f"{label.split()[1]} {r['distance_mean']:.2f} m {r['falls']}/{r['trials']}"
            for label, r in row.get("per_terrain", {}).items()
        )
        print(
            f"{home}: falls {row['falls']}/{row['trials']}, distance {row['distance_mean']:.2f} m, "
            f"left the terrain {row['left_terrain']}/{row['trials']}" + (f" ({kinds})" if kinds else ""),
            flush=True,
        )
    order = sorted(range(len(rows)), key=lambda i: rank_key(rows[i]))
    print("ranked (fewest falls, then largest mean distance):")
    for place, i in enumerate(order, 1):
        print(f"  {place}. {rows[i]['policy']}: falls {rows[i]['falls']}, distance {rows[i]['distance_mean']:.2f} m")
    if args.json is not None:
        record = {
            "rule": "fewest falls, then largest mean distance",
            "validation_terrain_seeds": seeds,
            "reset_seed_start": args.reset_seed_start,
            "seconds": args.seconds,
            "rows": rows,
            "ranked": [rows[i]["policy"] for i in order],
        }
        write_json_atomic(args.json, record)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
