"""Pinocchio leg kinematics: Jacobians against central finite differences at seeded configurations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from quadctl.kinematics import LegKinematics, forward_kinematics


def _fd_positions(robot, q, eps=1e-6):
    jac = np.zeros((12, 12))
    for i in range(12):
        dq = np.zeros(12)
        dq[i] = eps
        jac[:, i] = (forward_kinematics(robot, q + dq) - forward_kinematics(robot, q - dq)).ravel() / (2 * eps)
    return jac


def test_stacked_and_leg_jacobians_match_finite_differences(robot):
    rng = np.random.default_rng(0)
    kin = LegKinematics(robot)
    for _ in range(50):
        q = robot.random_configuration(rng)
        kin.update(q)
        jac = kin.stacked_jacobian().copy()
        fd = _fd_positions(robot, q)
        np.testing.assert_allclose(jac, fd, atol=1e-8)
        legs = kin.leg_jacobians()
        for k in range(4):
            np.testing.assert_allclose(legs[k], fd[3 * k : 3 * k + 3, 3 * k : 3 * k + 3], atol=1e-8)
            # A foot does not depend on the other legs' joints.
            others = np.delete(fd[3 * k : 3 * k + 3], np.s_[3 * k : 3 * k + 3], axis=1)
            assert np.abs(others).max() < 1e-9


def test_frame_jacobian_angular_rows_match_finite_differences(robot):
    rng = np.random.default_rng(1)
    kin = LegKinematics(robot)
    model, data = robot.pin_model, robot.pin_model.createData()
    eps = 1e-6
    for _ in range(20):
        q = robot.random_configuration(rng)
        kin.update(q)
        for k, fid in enumerate(robot.pin_foot_frame_ids):
            jac = kin.frame_jacobian(k)
            assert jac.shape == (6, 12)
            pin.framesForwardKinematics(model, data, q)
            rot0 = data.oMf[int(fid)].rotation.copy()
            for i in range(12):
                dq = np.zeros(12)
                dq[i] = eps
                pin.framesForwardKinematics(model, data, q + dq)
                w = pin.log3(data.oMf[int(fid)].rotation @ rot0.T) / eps
                np.testing.assert_allclose(jac[3:, i], w, atol=1e-5)


def test_foot_positions_are_in_the_body_frame(robot):
    q = np.tile([0.0, 0.8, -1.6], 4)  # symmetric knee-back stance: each foot under its hip flexion joint
    p = forward_kinematics(robot, q)
    for k, leg in enumerate(robot.legs):
        np.testing.assert_allclose(p[k, :2], (leg.p_hip_in_body + leg.hip_offset)[:2], atol=1e-12)
        assert p[k, 2] < -0.15


def test_list_accessors_equal_the_array_ones(robot):
    rng = np.random.default_rng(21)
    kin = LegKinematics(robot)
    for _ in range(20):
        kin.update(robot.random_configuration(rng))
        p = kin.foot_positions_flat()
        np.testing.assert_array_equal(p, kin.foot_positions().ravel())
        columns = np.array(kin.jacobian_columns(p))  # (12, 3): column j of leg j // 3's block
        blocks = kin.leg_jacobian_blocks()
        np.testing.assert_allclose(columns.reshape(4, 3, 3).transpose(0, 2, 1), blocks, rtol=0, atol=1e-15)
