"""quadctl: quadruped locomotion joining a model-based trot controller with reinforcement learning.

The controller pipeline (each stage its own module)::

    gait (quadctl.gait)        -> nominal foot targets (4, 3), body frame, + swing flags
    policy action              -> gait-parameter deltas (4) + foot residuals (4, 3)
    controller (quadctl.controller) -> clamped parameters, final foot targets
    IK (quadctl.ik)            -> joint targets (12) + status
    simulation (quadctl.sim)   -> MuJoCo position servos, physics substeps, sensors

Typical use::

    import quadctl
    robot = quadctl.load_robot()
    controller = quadctl.BaselineController(robot)
    out = controller.step(0.02)          # joint targets in out.q_target

Importing quadctl registers its Gymnasium environments (``quadctl/AdaptiveGait-v0``,
``quadctl/ResidualWalk-v0``, ``quadctl/CommandWalk-v0``). The names below are imported on first
use, so ``import quadctl`` stays cheap (MuJoCo and Pinocchio load with the first name that needs them).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from quadctl.registration import register_envs

__version__ = "0.20.0"

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "analytic_ik": "quadctl.analytic_ik",
    "analytic_leg_ik": "quadctl.analytic_ik",
    "AdaptiveController": "quadctl.controller",
    "BaselineController": "quadctl.controller",
    "ControlOutput": "quadctl.controller",
    "EnvConfig": "quadctl.envs.config",
    "TerrainConfig": "quadctl.envs.config",
    "make_env": "quadctl.envs.walk",
    "ActionError": "quadctl.errors",
    "CheckpointError": "quadctl.errors",
    "ConfigError": "quadctl.errors",
    "IKInputError": "quadctl.errors",
    "InfeasibleGaitError": "quadctl.errors",
    "ModelMismatchError": "quadctl.errors",
    "ModelStructureError": "quadctl.errors",
    "QuadctlError": "quadctl.errors",
    "SimulationDivergedError": "quadctl.errors",
    "SolverError": "quadctl.errors",
    "UnknownNameError": "quadctl.errors",
    "PARAM_NAMES": "quadctl.gait",
    "GaitParams": "quadctl.gait",
    "GaitRanges": "quadctl.gait",
    "ParamRange": "quadctl.gait",
    "TrotGait": "quadctl.gait",
    "IKConfig": "quadctl.ik",
    "IKResult": "quadctl.ik",
    "WholeLegIK": "quadctl.ik",
    "LegKinematics": "quadctl.kinematics",
    "forward_kinematics": "quadctl.kinematics",
    "FOOT_FRAMES": "quadctl.robot",
    "JOINT_NAMES": "quadctl.robot",
    "LEG_NAMES": "quadctl.robot",
    "Robot": "quadctl.robot",
    "load_robot": "quadctl.robot",
}

__all__ = sorted([*_EXPORTS, "register_envs"])


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'quadctl' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from quadctl.analytic_ik import analytic_ik, analytic_leg_ik
    from quadctl.controller import AdaptiveController, BaselineController, ControlOutput
    from quadctl.envs.config import EnvConfig, TerrainConfig
    from quadctl.envs.walk import make_env
    from quadctl.errors import (
        ActionError,
        CheckpointError,
        ConfigError,
        IKInputError,
        InfeasibleGaitError,
        ModelMismatchError,
        ModelStructureError,
        QuadctlError,
        SimulationDivergedError,
        SolverError,
        UnknownNameError,
    )
    from quadctl.gait import PARAM_NAMES, GaitParams, GaitRanges, ParamRange, TrotGait
    from quadctl.ik import IKConfig, IKResult, WholeLegIK
    from quadctl.kinematics import LegKinematics, forward_kinematics
    from quadctl.robot import FOOT_FRAMES, JOINT_NAMES, LEG_NAMES, Robot, load_robot

register_envs()
