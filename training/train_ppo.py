"""Train PPO on AdaptiveGaitEnv (default) or ResidualWalkEnv.

    python training/train_ppo.py                      # the preset of the shipped policy
    python training/train_ppo.py --config quick       # a few minutes
    python training/train_ppo.py --env residual       # residual-only, same budget
    python training/train_ppo.py --resume runs/NAME   # continue from the last checkpoint

Everything of a run goes to runs/<name>/ (see quadctl.training).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from quadctl.training import load_config, train


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default="adaptive", help="preset in training/configs/ or a YAML path")
    p.add_argument("--env", choices=("adaptive", "residual"), help="override the preset's environment")
    p.add_argument("--name", help="run name (default: <config>-<env>-<time>)")
    p.add_argument("--runs-dir", default="runs", type=Path)
    p.add_argument("--steps", type=int, help="override total_timesteps")
    p.add_argument("--seed", type=int, help="override the seed")
    p.add_argument("--n-envs", type=int, help="override n_envs")
    p.add_argument("--vec-env", choices=("dummy", "subproc"), help="override vec_env")
    p.add_argument("--observation", choices=("reference", "local"), help="override the observation layout")
    p.add_argument("--resume", type=Path, metavar="RUN_DIR", help="continue a run from its last checkpoint")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.resume is not None:
        run_dir = args.resume
        config = load_config(run_dir / "config.yaml")
        config = config.with_overrides(total_timesteps=args.steps)
    else:
        config = load_config(args.config).with_overrides(
            env=args.env,
            total_timesteps=args.steps,
            seed=args.seed,
            n_envs=args.n_envs,
            vec_env=args.vec_env,
            observation=args.observation,
        )
        name = args.name or f"{Path(args.config).stem}-{config.env}-{time.strftime('%Y%m%d-%H%M%S')}"
        run_dir = args.runs_dir / name
    summary = train(config, run_dir, resume=args.resume is not None, progress_bar=not args.no_progress)
    print(json.dumps({k: v for k, v in summary.items() if k != "curve"}, indent=2))
    print(f"run directory: {run_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
