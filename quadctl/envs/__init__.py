"""Gymnasium environments of quadctl, registered as ``quadctl/AdaptiveGait-v0`` and
``quadctl/ResidualWalk-v0``. Episodes are truncated by the environments themselves after
``episode_seconds`` of simulated time (30 s by default), reported as ``truncated``."""

from __future__ import annotations

import gymnasium as gym

from quadctl.envs.adaptive_gait import AdaptiveGaitEnv
from quadctl.envs.base import PARAM_DELTA_SCALES, REWARD_SETS, QuadrupedWalkEnv, RewardWeights
from quadctl.envs.residual_walk import ResidualWalkEnv

__all__ = [
    "PARAM_DELTA_SCALES",
    "REWARD_SETS",
    "AdaptiveGaitEnv",
    "QuadrupedWalkEnv",
    "ResidualWalkEnv",
    "RewardWeights",
    "register_envs",
]


def register_envs() -> None:
    """Register the environments with Gymnasium (idempotent)."""
    for env_id, entry in (
        ("quadctl/AdaptiveGait-v0", "quadctl.envs.adaptive_gait:AdaptiveGaitEnv"),
        ("quadctl/ResidualWalk-v0", "quadctl.envs.residual_walk:ResidualWalkEnv"),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)


register_envs()
