"""Foot positions and joint Jacobians of n leg configurations at once, bitwise Pinocchio's.

:class:`quadctl.kinematics.LegKinematics` asks Pinocchio for one configuration at a time
(``computeJointJacobians`` and ``updateFramePlacements``, then copies of its live views): about
4 us per environment, called two to three times per environment and controller tick by the batched
IK. :class:`BatchedLegKinematics` computes the same quantities for all of them with NumPy, the
four legs and the n configurations in each array operation:

- a revolute joint about axis ``a`` at angle ``q`` is the rotation with ``cos q`` on the diagonal
  of the plane ``(i, j)`` it turns (``(y, z)``, ``(z, x)`` or ``(x, y)``), ``-sin q`` at
  ``(i, j)``, ``sin q`` at ``(j, i)`` and ``1`` on the axis;
- the joint's placement in its parent, ``liMi = placement * M(q)``: ``R = R_p @ R(q)``, ``p = p_p``;
- its world placement, ``oMi = oMi[parent] * liMi``: ``R = R_parent @ R_l``,
  ``p = p_parent + R_parent @ p_l``, or ``liMi`` itself on the trunk (the model has a fixed base);
- its Jacobian column (world frame), ``(p x w, w)`` with ``w`` the axis column of ``R``;
- each foot at ``p + R @ p_f`` of its leg's last joint, ``p_f`` the foot frame's translation.

Each 3x3 product is summed ``a0 * b0 + a1 * b1 + a2 * b2``, left to right. That is not how
Pinocchio and Eigen evaluate every product (on this machine's wheel Eigen sums the third row of a
matrix-vector product the other way round, and Pinocchio builds one column of a revolute joint's
rotation as the cross product of the other two), so the bits agree only where the model makes
the order irrelevant: where no sum has more than two nonzero terms, as with joint placements
without rotation and axis-aligned joints (quadctl's robot, Go1 and Solo12). Whether the result is
Pinocchio's to the last bit (the sign of a zero included, and the platform's ``sin`` and ``cos``)
is therefore checked on the robot itself: :meth:`BatchedLegKinematics.for_robot` compares seeded
random configurations within the joint limits, plus the zero, nominal and limit configurations,
and returns None where any differs, or where the model is not four chains of three revolute
joints about x, y or z with the same axis at each depth; callers then keep Pinocchio
(:class:`quadctl.batched.BatchedWholeLegIK` does). A robot with, say, three nonzero components in
a foot offset gets None and Pinocchio's per-environment path: slower, never different.
"""

from __future__ import annotations

import numpy as np

from quadctl.errors import ModelStructureError
from quadctl.kinematics import LegKinematics
from quadctl.robot import Robot

#: Pinocchio's revolute joint models and their axes.
_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
#: Random configurations of the :meth:`BatchedLegKinematics.for_robot` check (besides the special ones).
CHECK_SAMPLES = 256


class BatchedLegKinematics:
    """Foot positions and world-frame joint Jacobians of n configurations of ``robot``.

    Build with :meth:`for_robot` (None where the robot's model is not supported or the result would
    not be Pinocchio's to the bit); the constructor raises
    :class:`~quadctl.errors.ModelStructureError` for an unsupported model.
    """

    def __init__(self, robot: Robot) -> None:
        model = robot.pin_model
        self.robot = robot
        # Per depth d (0: the joint at the trunk): the axis shared by the four legs, and the
        # legs' joint placements in their parents, legs on the last axis.
        self._axes: list[int] = []
        self._placement_rotations: list[np.ndarray] = []  # (3, 3, 4, 1)
        self._placement_translations: list[np.ndarray] = []  # (3, 4, 1)
        ids = [[int(model.getJointId(robot.joint_names[3 * k + d])) for k in range(4)] for d in range(3)]
        for d in range(3):
            kinds = {model.joints[j].shortname() for j in ids[d]}
            if len(kinds) != 1 or next(iter(kinds)) not in _AXES:
                raise ModelStructureError(
                    f"leg joints at depth {d} are {sorted(kinds)}; supported: one of {sorted(_AXES)}"
                )
            for k, j in enumerate(ids[d]):
                parent = int(model.parents[j])
                if parent != (0 if d == 0 else ids[d - 1][k]):
                    raise ModelStructureError(
                        f"joint {model.names[j]} hangs from {model.names[parent]}, not its leg's chain"
                    )
            self._axes.append(_AXES[next(iter(kinds))])
            self._placement_rotations.append(
                np.stack([model.jointPlacements[j].rotation for j in ids[d]], axis=-1)[..., None]
            )
            self._placement_translations.append(
                np.stack([model.jointPlacements[j].translation for j in ids[d]], axis=-1)[..., None]
            )
        frames = [model.frames[int(f)] for f in robot.pin_foot_frame_ids]
        for k, f in enumerate(frames):
            if int(f.parentJoint) != ids[2][k]:
                raise ModelStructureError(f"foot frame {f.name} is not on its leg's last joint")
        self._foot_translations = np.stack([f.placement.translation for f in frames], axis=-1)[..., None]

    @classmethod
    def for_robot(cls, robot: Robot, samples: int = CHECK_SAMPLES, seed: int = 0) -> BatchedLegKinematics | None:
        """The batched kinematics of ``robot`` if its model is supported and :meth:`matches_pinocchio`
        holds on ``samples`` seeded random configurations (and the special ones); else None."""
        try:
            kin = cls(robot)
        except ModelStructureError:
            return None
        rng = np.random.default_rng(seed)
        q_min, q_max = robot.q_min, robot.q_max
        special = [np.zeros(12), robot.q_nominal(), np.clip(robot.q_nominal(), q_min, q_max), q_min, q_max]
        q = np.vstack([*special, rng.uniform(q_min, q_max, size=(samples, 12))])
        return kin if kin.matches_pinocchio(q) else None

    def matches_pinocchio(self, q: np.ndarray) -> bool:
        """Whether :meth:`compute` gives :class:`LegKinematics`' joint Jacobians and foot positions,
        bit for bit, at every configuration of ``q`` (m, 12) [rad], role order."""
        jac, p_feet = self.compute(np.ascontiguousarray(q.T))
        ref = LegKinematics(self.robot)
        for e, q_e in enumerate(q):
            ref.update(q_e)
            if (
                np.ascontiguousarray(jac[:, :, e]).tobytes() != np.ascontiguousarray(ref.joint_jacobians).tobytes()
                or np.ascontiguousarray(p_feet[:, e]).tobytes() != ref.foot_positions().reshape(12).tobytes()
            ):
                return False
        return True

    def compute(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint Jacobians and foot positions at configurations ``q`` (12, n) [rad], role order,
        configurations last.

        Returns:
            (6, 12, n) world-frame (body-frame) joint Jacobians, linear rows first, columns in role
            order [m/rad, 1] (:attr:`LegKinematics.joint_jacobians` of each configuration), and
            (12, n) foot positions in the body frame, leg-major x y z [m].
        """
        n = q.shape[1]
        angles = q.reshape(4, 3, n)
        jac = np.empty((6, 4, 3, n))
        rot = pos = None
        for d, axis in enumerate(self._axes):
            c, s = np.cos(angles[:, d]), np.sin(angles[:, d])  # (4, n)
            i, j = ((1, 2), (2, 0), (0, 1))[axis]  # the plane the joint turns
            r_joint = np.zeros((3, 3, 4, n))
            r_joint[axis, axis] = 1.0
            r_joint[i, i] = c
            r_joint[j, j] = c
            r_joint[i, j] = -s
            r_joint[j, i] = s
            r_p, p_p = self._placement_rotations[d], self._placement_translations[d]
            r_local = _matmul(r_p, r_joint)
            if rot is None:  # on the trunk: oMi = liMi
                rot, pos = r_local, np.array(np.broadcast_to(p_p, (3, 4, n)))  # a copy: -0.0 stays
            else:
                pos = pos + _matvec(rot, p_p)
                rot = _matmul(rot, r_local)
            w = rot[:, axis]  # (3, 4, n)
            jac[0, :, d] = pos[1] * w[2] - pos[2] * w[1]
            jac[1, :, d] = pos[2] * w[0] - pos[0] * w[2]
            jac[2, :, d] = pos[0] * w[1] - pos[1] * w[0]
            jac[3:, :, d] = w
        feet = pos + _matvec(rot, self._foot_translations)  # (3, 4, n)
        return jac.reshape(6, 12, n), feet.transpose(1, 0, 2).reshape(12, n)


def _matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` of stacked 3x3 matrices (3, 3, ...), each entry summed left to right."""
    return a[:, 0, None] * b[None, 0] + a[:, 1, None] * b[None, 1] + a[:, 2, None] * b[None, 2]


def _matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``a @ v`` of stacked 3x3 matrices (3, 3, ...) and vectors (3, ...), summed left to right."""
    return a[:, 0] * v[0] + a[:, 1] * v[1] + a[:, 2] * v[2]
