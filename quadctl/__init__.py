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
"""

from quadctl.analytic_ik import analytic_ik, analytic_leg_ik
from quadctl.controller import AdaptiveController, BaselineController, ControlOutput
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

__version__ = "0.1.0"

__all__ = [
    "FOOT_FRAMES",
    "JOINT_NAMES",
    "LEG_NAMES",
    "PARAM_NAMES",
    "ActionError",
    "AdaptiveController",
    "BaselineController",
    "CheckpointError",
    "ConfigError",
    "ControlOutput",
    "GaitParams",
    "GaitRanges",
    "IKConfig",
    "IKInputError",
    "IKResult",
    "InfeasibleGaitError",
    "LegKinematics",
    "ModelMismatchError",
    "ModelStructureError",
    "ParamRange",
    "QuadctlError",
    "Robot",
    "SimulationDivergedError",
    "SolverError",
    "TrotGait",
    "UnknownNameError",
    "WholeLegIK",
    "analytic_ik",
    "analytic_leg_ik",
    "forward_kinematics",
    "load_robot",
]
