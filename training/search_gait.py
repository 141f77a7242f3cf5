"""Search the strongest fixed gait of each suite terrain kind and level, on training terrains.

    python training/search_gait.py                        # every kind, levels 1-5
    python training/search_gait.py --kinds stairs_up --levels 3
    python training/search_gait.py --ray                  # the candidates' rows as Ray tasks
    python training/search_gait.py --robot go1 --kinds bumps --levels 4   # another robot
    python training/search_gait.py --footholds --kinds stairs_up stairs_down   # with foothold heights

For each kind and level, quadctl.gait_search searches the four gait parameters of the baseline
controller in MuJoCo on training terrain seeds and picks by the checkpoint rule (fewest falls, then
the largest mean distance). Writes ``gaits/search/<kind>_L<level>.yaml`` (the chosen gait, with
the search's figures in its ``source``) and ``runs/gait_search/<kind>_L<level>.json`` (every
evaluated row). ``training/evaluate_suite.py`` walks the chosen gaits on the test terrains.

``--robot NAME`` searches a built-in robot's gait (within its own ranges,
``GaitRanges.for_robot``; terrain levels are relative to its hip height) and writes into
``gaits/search/<robot>/`` and ``runs/gait_search/<robot>/``; ``training/evaluate.py --gait`` walks
it beside that robot's policy.

``--footholds`` searches the gait of the baseline controller with foothold heights from the
terrain map (``EnvConfig.footholds``, quadctl.footholds, default settings) and writes into
``gaits/search_footholds/`` and ``runs/gait_search_footholds/``: the suite's "Tuned fixed gait +
footholds" rows.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from quadctl.cli import ArgumentParser, add_ray_argument, add_workers_argument, command, nonnegative_int
from quadctl.envs.config import EnvConfig
from quadctl.fileio import write_json_atomic
from quadctl.footholds import Footholds
from quadctl.gait import GaitRanges, save_gait
from quadctl.gait_search import SearchConfig, search_gait
from quadctl.parallel import make_executor
from quadctl.robot import load_robot
from quadctl.robots import BUILTIN_SPECS
from quadctl.splits import split_seeds
from quadctl.suite import SUITE_LEVELS, suite_terrain
from quadctl.terrain import KINDS, LEVEL_RANGE

GAIT_DIR = Path(__file__).resolve().parent.parent / "gaits" / "search"
#: Where ``--footholds`` writes its gaits.
FOOTHOLD_GAIT_DIR = GAIT_DIR.parent / "search_footholds"


def gait_path(kind: str, level: int, directory: Path = GAIT_DIR) -> Path:
    """Where the searched gait of ``kind`` at ``level`` is saved."""
    return directory / f"{kind}_L{level}.yaml"


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="terrain kinds to search")
    p.add_argument(
        "--levels", nargs="+", type=int, choices=LEVEL_RANGE, default=list(SUITE_LEVELS), help="levels to search"
    )
    p.add_argument(
        "--robot", choices=sorted(BUILTIN_SPECS), default="quadctl", help="the built-in robot whose gait is searched"
    )
    p.add_argument(
        "--out", type=Path, help="directory of the chosen gait files (default gaits/search, or gaits/search/<robot>)"
    )
    p.add_argument(
        "--json-dir",
        type=Path,
        help="directory of the search records (default runs/gait_search, or runs/gait_search/<robot>)",
    )
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the search's sampling")
    add_ray_argument(p, "the rows")
    p.add_argument(
        "--footholds",
        action="store_true",
        help="search with foothold heights from the terrain map (gaits/search_footholds, runs/gait_search_footholds)",
    )
    add_workers_argument(p, "the rows")
    args = p.parse_args(argv)
    own = args.robot == "quadctl"
    footholds = Footholds() if args.footholds else None
    gait_dir = FOOTHOLD_GAIT_DIR if footholds is not None else GAIT_DIR
    out = args.out if args.out is not None else gait_dir if own else gait_dir / args.robot
    json_dir = args.json_dir
    if json_dir is None:
        json_dir = Path("runs/gait_search_footholds" if footholds is not None else "runs/gait_search")
    if args.json_dir is None and not own:
        json_dir = json_dir / args.robot
    robot = load_robot(args.robot)
    executor = make_executor(args.ray, args.workers)
    config = SearchConfig(seed=args.seed)
    for kind in args.kinds:
        for level in args.levels:
            t0 = time.perf_counter()
            base = EnvConfig(
                robot=args.robot, terrain=suite_terrain(kind, level, split_seeds("train", 1)), footholds=footholds
            )
            result = search_gait(base, executor, config, ranges=GaitRanges.for_robot(robot))
            wall = time.perf_counter() - t0
            row = result.best_row
            source = {
                "tool": "training/search_gait.py",
                "robot": args.robot,
                "kind": kind,
                "level": level,
                "rule": "fewest falls, then largest mean distance (training terrains)",
                **({} if footholds is None else {"footholds": footholds.to_dict()}),
                "final_trials": row.trials,
                "final_distance_mean": row.distance_mean,
                "final_falls": row.falls,
                "search_sim_seconds": result.sim_seconds,
                "rows": len(result.rows),
            }
            name = f"search_{kind}_L{level}" if own else f"search_{args.robot}_{kind}_L{level}"
            if footholds is not None:
                name = name.replace("search_", "search_footholds_", 1)
            path = save_gait(gait_path(kind, level, out), name, result.best, source)
            write_json_atomic(
                json_dir / f"{kind}_L{level}.json",
                {"config": vars(config), "source": source, "best": result.best.to_dict(), "rows": result.rows},
            )
            print(
                f"{kind:11s} L{level}: step_height {result.best.step_height:.3f} step_length "
                f"{result.best.step_length:.3f} cycle {result.best.cycle_time:.3f} body {result.best.body_height:.3f}"
                f" -> {row.distance_mean:.2f} m, falls {row.falls}/{row.trials} on training terrain; "
                f"{result.sim_seconds:.0f} sim-s in {wall:.0f} s wall; wrote {path}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
