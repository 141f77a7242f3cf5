"""The URDF (Pinocchio) and MJCF (MuJoCo) files describe the same robot, and loading checks it."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from quadctl import paths
from quadctl.errors import ModelMismatchError, ModelStructureError, UnknownNameError
from quadctl.robot import FOOT_FRAMES, JOINT_NAMES, check_agreement, load_robot


def test_foot_positions_agree_at_random_configurations():
    pin_model = pin.buildModelFromUrdf(str(paths.URDF_PATH))
    mj_model = mujoco.MjModel.from_xml_path(str(paths.ROBOT_MJCF_PATH))
    worst = check_agreement(pin_model, mj_model, samples=200, seed=7)
    assert worst < 1e-6


def test_joint_limits_equal_in_both_files(robot):
    mj_model = mujoco.MjModel.from_xml_path(str(paths.ROBOT_MJCF_PATH))
    for k, name in enumerate(JOINT_NAMES):
        jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert jid >= 0
        np.testing.assert_allclose(mj_model.jnt_range[jid], [robot.q_min[k], robot.q_max[k]], atol=1e-12)


def test_robot_facts_come_from_the_files(robot):
    assert robot.pin_model.nq == 12
    assert 1.0 <= robot.total_mass <= 3.0
    for leg in robot.legs:
        assert 0.08 <= leg.thigh_length <= 0.16
        assert 0.08 <= leg.shank_length <= 0.16
    assert np.all(robot.effort_limit > 0) and np.all(robot.velocity_limit > 0)
    mj_model = mujoco.MjModel.from_xml_path(str(paths.ROBOT_MJCF_PATH))
    for name in FOOT_FRAMES:
        assert mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0
        assert robot.pin_model.existFrame(name)
    # Actuator torque limits in the MJCF equal the URDF efforts.
    for k, name in enumerate(JOINT_NAMES):
        aid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        np.testing.assert_allclose(mj_model.actuator_forcerange[aid], [-robot.effort_limit[k], robot.effort_limit[k]])


def _write_modified_urdf(tmp_path, old, new):
    text = paths.URDF_PATH.read_text()
    assert old in text
    p = tmp_path / "robot.urdf"
    p.write_text(text.replace(old, new, 1))
    return p


def test_mismatched_link_length_is_reported(tmp_path):
    urdf = _write_modified_urdf(
        tmp_path, '<origin xyz="0 0 -0.12" rpy="0 0 0"/>', '<origin xyz="0 0 -0.1201" rpy="0 0 0"/>'
    )
    with pytest.raises(ModelMismatchError, match="position of FL_foot"):
        load_robot(urdf_path=urdf)


def test_mismatched_joint_limit_is_reported(tmp_path):
    urdf = _write_modified_urdf(tmp_path, 'lower="-0.6" upper="0.6"', 'lower="-0.6" upper="0.61"')
    with pytest.raises(ModelMismatchError, match="limits of joint FL_hip_abd"):
        load_robot(urdf_path=urdf)


def test_missing_foot_frame_is_reported(tmp_path):
    text = paths.URDF_PATH.read_text().replace('"RR_foot"', '"RR_toe"')
    p = tmp_path / "robot.urdf"
    p.write_text(text)
    with pytest.raises(ModelStructureError, match="RR_foot"):
        load_robot(urdf_path=p)


def test_broken_mjcf_is_reported_with_its_path(tmp_path):
    text = paths.ROBOT_MJCF_PATH.read_text().replace('<site name="RR_foot"', '<site name="RR_toe"')
    p = tmp_path / "robot.xml"
    p.write_text(text)
    with pytest.raises(ModelStructureError, match=r"robot\.xml.*RR_foot"):
        load_robot(mjcf_path=p)


def test_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nothing\.urdf"):
        load_robot(urdf_path=tmp_path / "nothing.urdf")


def test_unknown_leg_lists_valid_names(robot):
    with pytest.raises(UnknownNameError, match="FL, FR, RL, RR"):
        robot.leg_index("XX")


def test_servo_model_is_the_urdf_servo(robot):
    """MJCF servo: torque clamp = URDF effort, back-EMF damping = effort / URDF velocity limit."""
    mj_model = mujoco.MjModel.from_xml_path(str(paths.ROBOT_MJCF_PATH))
    for k, name in enumerate(JOINT_NAMES):
        jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
        dof = mj_model.jnt_dofadr[jid]
        np.testing.assert_allclose(mj_model.dof_damping[dof], robot.effort_limit[k] / robot.velocity_limit[k])


def test_servo_cannot_drive_a_joint_past_its_no_load_speed(robot):
    """Full torque on a free-spinning leg: the joint speed saturates at the URDF velocity limit."""
    world = f'<mujoco><include file="{paths.ROBOT_MJCF_PATH}"/><option gravity="0 0 0"/></mujoco>'
    model = mujoco.MjModel.from_xml_string(world)
    data = mujoco.MjData(model)
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "FL_knee")
    aid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "FL_knee")
    model.jnt_range[jid] = [-100.0, 100.0]  # let it spin
    model.jnt_limited[jid] = 0
    model.actuator_ctrlrange[aid] = [-1e3, 1e3]
    data.qpos[2] = 1.0
    data.ctrl[aid] = 1e3  # saturates the servo at its stall torque
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "root")
    speeds = []
    for _ in range(4000):
        data.qvel[model.jnt_dofadr[root] : model.jnt_dofadr[root] + 6] = 0.0  # hold the trunk
        mujoco.mj_step(model, data)
        speeds.append(data.qvel[model.jnt_dofadr[jid]])
    assert max(speeds) <= robot.velocity_limit[2] * 1.001
    assert speeds[-1] >= 0.95 * robot.velocity_limit[2]
