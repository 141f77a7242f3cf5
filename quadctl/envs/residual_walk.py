"""ResidualWalkEnv: the policy adds foot residuals to a trot with fixed gait parameters."""

from __future__ import annotations

from typing import ClassVar

from quadctl.envs.base import QuadrupedWalkEnv


class ResidualWalkEnv(QuadrupedWalkEnv):
    """Trot on rough terrain with learned foot residuals; the gait parameters stay fixed.

    Action (12,), in [-1, 1], clipped: foot offsets (legs FL, FR, RL, RR; x, y, z in the body
    frame) scaled by ``residual_scale``. Observation (65,) with the default
    observation="reference": the AdaptiveGaitEnv layout without the gait parameters.

    Arguments:

    ===================== ============================ ==================================================
    argument              default                      meaning
    ===================== ============================ ==================================================
    ``model_path``        ``models/world_train.xml``   world XML including ``models/robot.xml``
    ``gait_params``       robot defaults               nominal gait: GaitParams, dict or YAML path
    ``residual_scale``    0.01                         foot residual per unit action [m]
    ``max_episode_steps`` None                         episode length in policy steps (overrides seconds)
    ``episode_seconds``   30.0                         episode length in simulated seconds
    ``settle_steps``      250                          physics steps standing still after reset
    ``seed``              None                         seed (resets once at construction when given)
    ``terrain_seeds``     None                         a seed or pool of generated terrains, drawn per reset
    ``terrain_level``     4                            level of generated terrains (0 flat ... 5)
    ``policy_dt``         0.02                         policy period [s]
    ``control_dt``        0.02                         controller (gait + IK) period [s]
    ``physics_dt``        world file (0.002)           physics time step [s]
    ``reward``            ``"reference"``              named reward set (``REWARD_SETS``)
    ``reward_weights``    None                         per-term overrides of the reward set
    ``observation``       ``"reference"``              ``"reference"`` or ``"local"`` (see base module)
    ``randomize``         False                        perturb start x, y (+-0.2 m) and yaw (+-0.2 rad)
    ``render_mode``       None                         ``"rgb_array"`` (headless with MUJOCO_GL)
    ===================== ============================ ==================================================

    ``reset(options={"randomize": True})`` perturbs one episode; ``options={"terrain_seed": s}``
    picks a terrain. Episodes end ``terminated`` when |roll| or |pitch| exceeds 60 deg or the
    physics diverges (``info["diverged"]``), and ``truncated`` at the time limit.
    """

    adaptive: ClassVar[bool] = False
