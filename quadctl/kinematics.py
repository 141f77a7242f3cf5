"""Leg kinematics from the Pinocchio model: foot positions and Jacobians in the body frame.

All quantities are expressed in the body (trunk) frame, with the trunk treated as fixed: the
Pinocchio model has a fixed base, so ``q`` is the (12,) joint vector in ``JOINT_NAMES`` order.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from quadctl.robot import Robot

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class LegKinematics:
    """Forward kinematics and Jacobians of the four legs.

    Call :meth:`update` with a joint configuration, then read :meth:`foot_positions`,
    :meth:`leg_jacobians` or :meth:`frame_jacobian`. One instance owns one Pinocchio data
    object and is not thread-safe.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.pin_model
        self.data = self.model.createData()
        self._foot_ids = [int(i) for i in robot.pin_foot_frame_ids]
        # Live views: Pinocchio updates these (3,) translations in place on every
        # updateFramePlacements, so reading the feet costs four copies, not four SE3 objects.
        self._foot_translations = [self.data.oMf[fid].translation for fid in self._foot_ids]
        self._p_feet = np.empty((4, 3))
        self._jac = np.zeros((12, 12))
        self._blocks = np.empty((4, 3, 3))

    def update(self, q: np.ndarray) -> None:
        """Compute placements and joint Jacobians at ``q`` (12,) [rad]."""
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)

    def foot_positions(self) -> np.ndarray:
        """(4, 3) foot positions in the body frame [m], at the last :meth:`update`.

        The returned array is an internal buffer, overwritten by the next call: copy it to keep it.
        """
        p = self._p_feet
        t = self._foot_translations
        p[0], p[1], p[2], p[3] = t[0], t[1], t[2], t[3]
        return p

    def frame_jacobian(self, leg_index: int) -> np.ndarray:
        """(6, 12) Jacobian of a foot frame, linear rows first, body-aligned axes [m/rad, 1]."""
        return pin.getFrameJacobian(self.model, self.data, self._foot_ids[leg_index], _LWA)

    def stacked_jacobian(self) -> np.ndarray:
        """(12, 12) stacked foot-position Jacobians, rows ``3k:3k+3`` for leg ``k`` [m/rad].

        Block diagonal: a foot only depends on its own leg's joints. The returned array is an
        internal buffer, overwritten by the next call: copy it to keep it.
        """
        jac = self._jac
        for k, fid in enumerate(self._foot_ids):
            jac[3 * k : 3 * k + 3] = pin.getFrameJacobian(self.model, self.data, fid, _LWA)[:3]
        return jac

    def leg_jacobian_blocks(self) -> np.ndarray:
        """(4, 3, 3) Jacobians of each foot position with respect to its own leg's joints [m/rad].

        The diagonal blocks of :meth:`stacked_jacobian`. The returned array is an internal buffer,
        overwritten by the next call: copy it to keep it (or call :meth:`leg_jacobians`).
        """
        out = self._blocks
        for k, fid in enumerate(self._foot_ids):
            out[k] = pin.getFrameJacobian(self.model, self.data, fid, _LWA)[:3, 3 * k : 3 * k + 3]
        return out

    def leg_jacobians(self) -> np.ndarray:
        """A copy of :meth:`leg_jacobian_blocks`."""
        return self.leg_jacobian_blocks().copy()


def forward_kinematics(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(4, 3) foot positions in the body frame [m] at joint configuration ``q`` (12,) [rad]."""
    kin = LegKinematics(robot)
    kin.update(np.asarray(q, dtype=float))
    return kin.foot_positions().copy()
