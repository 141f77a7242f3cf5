"""Train PPO on the walking environment of a preset.

    python training/train_ppo.py                      # the preset of the shipped policy (adaptive)
    python training/train_ppo.py --config quick       # a few minutes
    python training/train_ppo.py --env residual       # residual-only, same budget
    python training/train_ppo.py --resume runs/NAME   # continue from the newest checkpoint that verifies
    python training/train_ppo.py --resume runs/NAME --extend 1000000   # a finished run, 1M more steps
    python training/train_ppo.py --seeds 5 --ray      # 5 seeds as Ray tasks on a local instance
    python training/train_ppo.py --seeds 5 --ray ray://head:10001   # ... on a Ray cluster

Presets live in quadctl/training/presets/ (any YAML path works too). Everything of a run goes to
runs/<name>/ (see quadctl.training.records); with --seeds K, runs/<name>-seed<S>/ for the K seeds
from the preset's seed on (one after another, or as parallel Ray tasks with --ray: pip install
quadctl[ray]).

A run survives a kill at any moment: --resume continues it from its newest checkpoint that
verifies (newer ones that do not are named, with the reason, and set aside as .rejected), with
the learning curve and the wall time restored from that checkpoint and the session log
(sessions.jsonl), so timing.json counts the work redone after the kill. A finished run is not
resumed unless --extend STEPS raises its budget.
"""

from __future__ import annotations

import json
import logging
import sys
import time
from pathlib import Path

from quadctl.cli import ArgumentParser, add_ray_argument, command, plain_name, positive_int
from quadctl.envs.config import ACTION_MODES, OBSERVATIONS
from quadctl.errors import UsageError
from quadctl.parallel import make_executor
from quadctl.training import command_line, load_config, preset_names, read_run_config, train
from quadctl.training.config import VEC_ENVS
from quadctl.training.fanout import train_seeds
from quadctl.training.records import process_started_at


def parse_args(argv: list[str] | None = None):
    p = ArgumentParser(description=__doc__)
    p.add_argument("--config", help=f"preset ({', '.join(preset_names())}) or a YAML path (default: adaptive)")
    p.add_argument("--env", choices=sorted(ACTION_MODES), help="override the environment's action mode")
    p.add_argument("--name", type=plain_name, help="run name (default: <config>-<action>-<time>)")
    p.add_argument("--runs-dir", type=Path, help="parent directory of the run (default: runs)")
    p.add_argument("--steps", type=positive_int, help="override total_timesteps (with --resume: of an unfinished run)")
    p.add_argument("--seed", type=int, help="override the seed")
    p.add_argument("--n-envs", type=positive_int, help="override n_envs")
    p.add_argument("--vec-env", choices=VEC_ENVS, help="override vec_env")
    p.add_argument("--observation", choices=OBSERVATIONS, help="override the observation layout")
    p.add_argument("--resume", type=Path, metavar="RUN_DIR", help="continue a run from its newest verified checkpoint")
    p.add_argument(
        "--extend",
        type=positive_int,
        metavar="STEPS",
        help="with --resume: raise the run's budget (total_timesteps) by STEPS; needed to continue a finished run",
    )
    p.add_argument(
        "--seeds", type=positive_int, metavar="K", help="train K seeds (seed, seed + 1, ...) as separate runs"
    )
    add_ray_argument(p, "the seeds of --seeds")
    p.add_argument("--threads", type=positive_int, help="override the CPU threads of each run")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.ray is not None and args.seeds is None:
        p.error("--ray needs --seeds K")
    if args.seeds is not None and args.resume is not None:
        p.error("--seeds and --resume exclude each other (resume each run directory)")
    if args.extend is not None and args.resume is None:
        p.error("--extend needs --resume RUN_DIR (it raises the budget of an existing run)")
    if args.extend is not None and args.steps is not None:
        p.error("--extend and --steps exclude each other (--extend adds to the budget, --steps sets it)")
    if args.resume is not None:
        overrides = ("config", "env", "seed", "n_envs", "vec_env", "observation", "name", "runs_dir")
        given = [f"--{k.replace('_', '-')}" for k in overrides if getattr(args, k) is not None]
        if given:
            p.error(f"--resume takes the run's stored configuration; {', '.join(given)} cannot change it")
    else:
        args.config = "adaptive" if args.config is None else args.config
        args.runs_dir = Path("runs") if args.runs_dir is None else args.runs_dir
    return args


@command
def main(argv: list[str] | None = None) -> int:
    started_at = process_started_at() or time.time()
    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    if args.resume is not None:
        run_dir = args.resume
        if not run_dir.is_dir():
            raise UsageError(f"--resume {run_dir}: no such run directory; allowed: a directory train_ppo.py wrote")
        config = read_run_config(run_dir)
        if args.extend is not None:
            config = config.with_overrides(total_timesteps=config.total_timesteps + args.extend)
        else:
            config = config.with_overrides(total_timesteps=args.steps)
        config = config.with_overrides(threads=args.threads)
    else:
        config = load_config(args.config).with_overrides(
            env_action=args.env,
            total_timesteps=args.steps,
            seed=args.seed,
            n_envs=args.n_envs,
            vec_env=args.vec_env,
            env_observation=args.observation,
            threads=args.threads,
        )
        name = args.name or f"{Path(args.config).stem}-{config.env.action}-{time.strftime('%Y%m%d-%H%M%S')}"
        run_dir = args.runs_dir / name
        if args.seeds is not None:
            seeds = list(range(config.seed, config.seed + args.seeds))
            runs = train_seeds(config, seeds, args.runs_dir, name, command_line(), make_executor(args.ray))
            print("run directories:", ", ".join(str(r) for r in runs))
            return 0
    summary = train(
        config,
        run_dir,
        resume=args.resume is not None,
        progress_bar=not args.no_progress,
        extend=args.extend is not None,
        started_at=started_at,
    )
    print(json.dumps({k: v for k, v in summary.items() if k not in ("curve", "sessions")}, indent=2))
    print(f"run directory: {run_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
