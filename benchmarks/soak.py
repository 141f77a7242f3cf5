"""Soak run: many environment steps with random actions on the hardest terrain level.

Checks that no exception escapes and no NaN reaches an observation or a reward, and counts
divergences, IK failures and falls. Prints and writes JSON.

    python benchmarks/soak.py [--steps 200000] [--json benchmarks/results/soak.json]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from quadctl.cli import ArgumentParser, command, nonnegative_int, output_path, positive_int
from quadctl.envs import AdaptiveGaitEnv
from quadctl.fileio import write_json_atomic
from quadctl.terrain import HARDEST_LEVEL


def soak(steps: int, seed: int = 0, level: int = HARDEST_LEVEL) -> dict:
    env = AdaptiveGaitEnv(terrain_seeds=list(range(50_000, 50_050)), terrain_level=level)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    counts = {
        "steps": 0,
        "episodes": 0,
        "terminated": 0,
        "truncated": 0,
        "divergences": 0,
        "ik_failures": 0,
        "non_finite_obs": 0,
        "non_finite_reward": 0,
        "exceptions": 0,
    }
    reasons: dict[str, int] = {}
    t = time.perf_counter()
    for _ in range(steps):
        try:
            obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 16))
        except Exception as exc:  # the soak records any escape instead of stopping
            counts["exceptions"] += 1
            reasons[f"exception:{type(exc).__name__}"] = reasons.get(f"exception:{type(exc).__name__}", 0) + 1
            obs, _ = env.reset()
            continue
        counts["steps"] += 1
        counts["non_finite_obs"] += int(not np.isfinite(obs).all())
        counts["non_finite_reward"] += int(not np.isfinite(reward))
        if info["diverged"]:
            counts["divergences"] += 1
            key = info.get("divergence_reason", "?")
            reasons[key] = reasons.get(key, 0) + 1
        if terminated or truncated:
            counts["terminated"] += int(terminated)
            counts["truncated"] += int(truncated)
            counts["ik_failures"] += info["ik_failures"]
            counts["episodes"] += 1
            obs, _ = env.reset()
    wall = time.perf_counter() - t
    return {
        **counts,
        "divergence_reasons": reasons,
        "level": level,
        "wall_s": wall,
        "steps_per_s": counts["steps"] / wall,
        "sim_s": counts["steps"] * env.dt_policy,
    }


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--steps", type=positive_int, default=200_000, help="random-action environment steps")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the actions and the resets")
    p.add_argument(
        "--json", type=output_path, default=Path("benchmarks/results/soak.json"), help="where to write the figures"
    )
    args = p.parse_args(argv)
    result = soak(args.steps, args.seed)
    write_json_atomic(args.json, result)
    print(json.dumps(result, indent=2))
    ok = result["exceptions"] == 0 and result["non_finite_obs"] == 0 and result["non_finite_reward"] == 0
    print("soak:", "clean" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
