"""ResidualWalkEnv: the policy adds foot residuals to a trot with fixed gait parameters."""

from __future__ import annotations

from typing import ClassVar

from quadctl.envs.base import QuadrupedWalkEnv


class ResidualWalkEnv(QuadrupedWalkEnv):
    """Trot on rough terrain with learned foot residuals; the gait parameters stay fixed.

    Action (12,), in [-1, 1], clipped: foot offsets (legs FL, FR, RL, RR; x, y, z in the body
    frame) scaled by ``residual_scale``. Observation (65,) with the default
    observation="reference": the AdaptiveGaitEnv layout without the gait parameters.

    Arguments: see :class:`~quadctl.envs.base.QuadrupedWalkEnv`.
    """

    adaptive: ClassVar[bool] = False
