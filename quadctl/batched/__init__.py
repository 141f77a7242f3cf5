"""Batched controllers: N environments' gait, IK and controller stepped at once, vectorised with
NumPy across environments and legs, bitwise equal to N independent scalar controllers.

:class:`BatchedAdaptiveController` is N :class:`quadctl.controller.AdaptiveController` instances
fed the same inputs; :class:`BatchedTrotGait` and :class:`BatchedWholeLegIK` are its two stages.
Every floating-point operation is the scalar code's operation in the same order (no reductions
that could reassociate a sum), so a VecEnv built on them reproduces the single environments
exactly, open loop or under per-environment commands and gait patterns. Pinocchio has no batch
API: :class:`quadctl.batched.kinematics.BatchedLegKinematics` computes the legs' kinematics of
all environments in NumPy, Pinocchio's to the bit (checked on the robot at construction, else
Pinocchio is asked per environment); each environment keeps its own
:class:`quadctl.kinematics.LegKinematics` for the scalar code paths, and its own persistent QP
backend, because OSQP's warm start makes an answer depend on that backend's history.
"""

from __future__ import annotations

from quadctl.batched.controller import BatchedAdaptiveController, BatchedControlOutput
from quadctl.batched.gait import BatchedGaitTargets, BatchedTrotGait
from quadctl.batched.ik import BatchedIKResult, BatchedWholeLegIK, closed_form_steps, jacobian_columns
from quadctl.batched.kinematics import BatchedLegKinematics

__all__ = [
    "BatchedAdaptiveController",
    "BatchedControlOutput",
    "BatchedGaitTargets",
    "BatchedIKResult",
    "BatchedLegKinematics",
    "BatchedTrotGait",
    "BatchedWholeLegIK",
    "closed_form_steps",
    "jacobian_columns",
]
