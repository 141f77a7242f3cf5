"""Loading a robot: the URDF (Pinocchio) and MJCF (MuJoCo) describe the same robot, the spec's legs
fit the URDF's tree, a mismatched MJCF is refused, and other robots (legs declared in another order,
Unitree Go1, Solo12) load and work through the kinematics, the IK and the simulation."""

from __future__ import annotations

import inspect

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import load_script

from quadctl import paths
from quadctl.analytic_ik import AnalyticIKUnsupportedError, analytic_ik
from quadctl.errors import ModelMismatchError, ModelStructureError, UnknownNameError
from quadctl.ik import WholeLegIK
from quadctl.kinematics import LegKinematics, forward_kinematics
from quadctl.robot import FOOT_FRAMES, JOINT_NAMES, check_agreement, load_robot
from quadctl.robots import JOINT_ROLES, LEG_ROLES, RobotDataMissingError, RobotSpec, ServoSpec, builtin_spec
from quadctl.robots.builtin import example_robot_data_dir, srdf_pose
from quadctl.sim import Simulation
from quadctl.worlds import build_world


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


def test_quadctl_robot_names_and_neutral_stance(robot):
    assert robot.name == "quadctl" and robot.mjcf_path == paths.ROBOT_MJCF_PATH and robot.mjcf_xml is None
    assert robot.joint_names == JOINT_NAMES and robot.foot_frames == FOOT_FRAMES and robot.trunk_body == "trunk"
    np.testing.assert_array_equal(robot.pin_joint_ids, np.arange(12))
    # The neutral points under the hip flexion joints, to the last bit (the gait and the shipped
    # results depend on them); the standing pose is the middle of the ranges.
    for k, leg in enumerate(robot.legs):
        expected = leg.p_hip_in_body + leg.hip_offset
        assert robot.p_neutral[k].tolist() == [expected[0], expected[1], 0.0]
    assert robot.q_nominal().tolist() == (0.5 * (robot.q_min + robot.q_max)).tolist()
    assert robot.nominal_hip_height == 0.17


def _write_modified(tmp_path, source, old, new, name):
    text = source.read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


def test_mismatched_link_length_is_reported(tmp_path):
    urdf = _write_modified(
        tmp_path,
        paths.URDF_PATH,
        '<origin xyz="0 0 -0.12" rpy="0 0 0"/>',
        '<origin xyz="0 0 -0.1201" rpy="0 0 0"/>',
        "robot.urdf",
    )
    with pytest.raises(ModelMismatchError, match="position of FL_foot"):
        load_robot(urdf_path=urdf)


def test_mismatched_joint_limit_is_reported(tmp_path):
    urdf = _write_modified(tmp_path, paths.URDF_PATH, 'lower="-0.6" upper="0.6"', 'lower="-0.6" upper="0.61"', "r.urdf")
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


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            '<position name="FL_knee" joint="FL_knee" class="quadruped"/>',
            '<position name="FL_knee" joint="FL_knee" class="quadruped" kp="25"/>',
            "servo kp of joint FL_knee",
        ),
        (
            '<position name="RR_knee" joint="RR_knee" class="quadruped"/>',
            '<position name="RR_knee" joint="RR_knee" class="quadruped" forcerange="-4 4"/>',
            "servo torque limit of joint RR_knee",
        ),
        (
            '<joint name="FR_hip_flex" axis="0 1 0" range="-1.2 2.4"/>',
            '<joint name="FR_hip_flex" axis="0 1 0" range="-1.2 2.4" damping="0.1"/>',
            "servo damping of joint FR_hip_flex",
        ),
        (
            '<jointpos name="FL_knee_pos" joint="FL_knee"/>',
            '<jointpos name="FL_knee_pos" joint="FL_hip_flex"/>',
            "sensor FL_knee_pos",
        ),
        ('size="0.015"', 'size="0.016"', "foot radius of FL_foot_geom"),
        (
            '<inertial pos="0 0 0" mass="1.4"',
            '<inertial pos="0 0 0" mass="1.5"',
            "total mass",
        ),
    ],
)
def test_an_mjcf_that_disagrees_with_its_urdf_and_spec_is_refused(tmp_path, old, new, message):
    mjcf = _write_modified(tmp_path, paths.ROBOT_MJCF_PATH, old, new, "robot.xml")
    with pytest.raises(ModelMismatchError, match=message):
        load_robot(mjcf_path=mjcf)


def test_there_is_no_switch_that_accepts_a_mismatched_mjcf():
    assert "check" not in inspect.signature(load_robot).parameters
    with pytest.raises(TypeError):
        load_robot(check=False)


def test_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nothing\.urdf"):
        load_robot(urdf_path=tmp_path / "nothing.urdf")


def test_unknown_leg_lists_valid_names(robot):
    with pytest.raises(UnknownNameError, match="FL, FR, RL, RR"):
        robot.leg_index("XX")


def test_unknown_robot_lists_the_built_in_ones():
    with pytest.raises(UnknownNameError, match="quadctl, go1, solo12"):
        load_robot("spot")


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


# --------------------------------------------------------------------------- legs in another order

#: quadctl's own URDF with the legs renamed ANYmal's way: LF, RF, LH, RH in the roles FL, FR, RL, RR.
#: Pinocchio orders a URDF's joints by name, so this URDF's joints come as LF, LH, RF, RH.
ANYMAL_NAMES = {"FL": "LF", "FR": "RF", "RL": "LH", "RR": "RH"}
#: Joint box of quadctl's walking workspace (as tests/test_ik.py samples it).
WALK_LO = np.tile([-0.45, -0.6, -2.4], 4)
WALK_HI = np.tile([0.45, 1.8, -0.5], 4)


def lf_lh_spec(tmp_path) -> RobotSpec:
    """quadctl's robot with its legs declared LF, LH, RF, RH (and its MJCF generated)."""
    text = paths.URDF_PATH.read_text()
    for old, new in ANYMAL_NAMES.items():
        text = text.replace(f'"{old}_', f'"{new}_')
    urdf = tmp_path / "lf_lh.urdf"
    urdf.write_text(text)
    legs = tuple(ANYMAL_NAMES[r] for r in LEG_ROLES)
    return builtin_spec("quadctl").replace(
        name="lf_lh",
        urdf=urdf,
        mjcf=None,
        trunk_body=None,
        leg_names=legs,
        joint_names=tuple(tuple(f"{leg}_{j}" for j in JOINT_ROLES) for leg in legs),
        foot_frames=tuple(f"{leg}_foot" for leg in legs),
    )


@pytest.fixture(scope="module")
def lf_lh_robot(tmp_path_factory):
    return load_robot(lf_lh_spec(tmp_path_factory.mktemp("lf_lh")))


def test_legs_declared_lf_lh_rf_rh_are_mapped_to_their_roles(robot, lf_lh_robot):
    r = lf_lh_robot
    assert r.leg_names == ("LF", "RF", "LH", "RH")
    # URDF order LF, LH, RF, RH: the rear-left leg's joints (role 2) come second in Pinocchio.
    assert r.pin_joint_ids.tolist() == [0, 1, 2, 6, 7, 8, 3, 4, 5, 9, 10, 11]
    assert LegKinematics(r).mapped and not LegKinematics(robot).mapped
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = robot.random_configuration(rng)
        np.testing.assert_allclose(forward_kinematics(r, q), forward_kinematics(robot, q), rtol=0, atol=1e-15)


def test_ik_solves_the_targets_of_a_robot_with_legs_in_another_order(robot, lf_lh_robot):
    """Listing the feet in quadctl's order against the URDF's joint order would make every solve
    fail; with the joint map each solve is the one quadctl's robot makes (the same status and
    angles), and 99 % or more of the random reachable targets converge from a cold start."""
    ik, ik_ref = WholeLegIK(lf_lh_robot), WholeLegIK(robot)
    rng = np.random.default_rng(11)
    converged = 0
    for _ in range(200):
        target = np.zeros((4, 3))
        while not np.all(target[:, 2] < -0.06):  # the walking workspace: feet well below the hips
            target = forward_kinematics(robot, rng.uniform(WALK_LO, WALK_HI))
        res = ik.solve(target, q_current=lf_lh_robot.q_nominal())
        ref = ik_ref.solve(target, q_current=robot.q_nominal())
        assert res.status == ref.status
        np.testing.assert_allclose(res.q, ref.q, rtol=0, atol=1e-9)
        converged += res.converged
        if res.converged:
            np.testing.assert_allclose(forward_kinematics(lf_lh_robot, res.q), target, atol=1e-4)
    assert converged >= 198


def test_jacobians_of_a_robot_with_legs_in_another_order_match_finite_differences(lf_lh_robot):
    r = lf_lh_robot
    kin = LegKinematics(r)
    rng = np.random.default_rng(5)
    eps = 1e-6
    for _ in range(20):
        q = r.random_configuration(rng)
        kin.update(q)
        jac = kin.stacked_jacobian().copy()
        blocks = kin.leg_jacobians()
        columns = np.array(kin.jacobian_columns(kin.foot_positions_flat()))
        fd = np.zeros((12, 12))
        for i in range(12):
            dq = np.zeros(12)
            dq[i] = eps
            fd[:, i] = (forward_kinematics(r, q + dq) - forward_kinematics(r, q - dq)).ravel() / (2 * eps)
        np.testing.assert_allclose(jac, fd, atol=1e-8)
        for k in range(4):
            np.testing.assert_allclose(blocks[k], fd[3 * k : 3 * k + 3, 3 * k : 3 * k + 3], atol=1e-8)
            np.testing.assert_allclose(columns[3 * k : 3 * k + 3].T, blocks[k], atol=1e-12)
        np.testing.assert_allclose(kin.frame_jacobian(2)[:3], fd[6:9], atol=1e-8)


def test_a_robot_with_legs_in_another_order_simulates_in_role_order(lf_lh_robot):
    r = lf_lh_robot
    world = build_world(level=0, robot=r)
    sim = Simulation(world.model, r, None, substeps_per_control=10)
    q = r.q_nominal() + np.linspace(-0.05, 0.05, 12)
    sim.reset(q)
    reading = sim.read()
    for i, name in enumerate(r.joint_names):
        jid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert reading.q[i] == sim.data.qpos[sim.model.jnt_qposadr[jid]] == q[i]
    rot = sim.body_rotation()
    p_body = (reading.foot_pos - reading.body_pos) @ rot
    np.testing.assert_allclose(p_body, forward_kinematics(r, q), atol=1e-9)


# --------------------------------------------------------------------------- tree structure


def test_a_foot_hanging_from_another_leg_is_refused_naming_the_joint(tmp_path):
    urdf = _write_modified(
        tmp_path,
        paths.URDF_PATH,
        '<parent link="FL_shank"/>\n    <child link="FL_foot"/>',
        '<parent link="FR_shank"/>\n    <child link="FL_foot"/>',
        "crossed.urdf",
    )
    with pytest.raises(ModelStructureError, match=r"foot 'FL_foot' \(leg FL\) depends on joint 'FR_hip_abd' of leg FR"):
        load_robot(urdf_path=urdf)


def test_a_foot_moved_by_a_joint_outside_the_legs_is_refused_naming_the_joint(tmp_path):
    ankle = (
        '<joint name="FL_ankle" type="revolute">\n    <parent link="FL_shank"/>\n    <child link="FL_ankle_link"/>\n'
        '    <origin xyz="0 0 -0.06" rpy="0 0 0"/>\n    <axis xyz="0 1 0"/>\n'
        '    <limit lower="-1" upper="1" effort="3" velocity="12"/>\n  </joint>\n'
        '  <link name="FL_ankle_link">\n    <inertial>\n      <mass value="0.001"/>\n'
        '      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>\n    </inertial>\n  </link>\n  '
    )
    text = paths.URDF_PATH.read_text()
    old = '<joint name="FL_foot_fixed" type="fixed">\n    <parent link="FL_shank"/>'
    assert old in text
    text = text.replace(old, ankle + '<joint name="FL_foot_fixed" type="fixed">\n    <parent link="FL_ankle_link"/>')
    p = tmp_path / "ankle.urdf"
    p.write_text(text)
    with pytest.raises(ModelStructureError, match="joint 'FL_ankle', which is not one of the 12 leg joints"):
        load_robot(urdf_path=p)


def test_a_leg_listed_out_of_chain_order_is_refused(robot):
    spec = builtin_spec("quadctl")
    joints = (("FL_hip_flex", "FL_hip_abd", "FL_knee"), *spec.joint_names[1:])
    with pytest.raises(ModelStructureError, match="not listed from the trunk outwards"):
        load_robot(spec.replace(joint_names=joints))


@pytest.mark.parametrize(
    ("perm", "role", "leg", "hip"),
    [
        ((1, 0, 3, 2), "FL", "FR", "x = 0.12 m, y = -0.05 m"),  # the Unitree SDK's order FR, FL, RR, RL
        ((2, 1, 0, 3), "FL", "RL", "x = -0.12 m, y = 0.05 m"),  # front and rear swapped
        ((0, 1, 3, 2), "RL", "RR", "x = -0.12 m, y = -0.05 m"),
    ],
)
def test_legs_listed_in_the_wrong_roles_are_refused_naming_the_leg_and_its_hip(perm, role, leg, hip):
    spec = builtin_spec("quadctl")
    pose = spec.standing_pose
    wrong = spec.replace(
        mjcf=None,
        leg_names=tuple(spec.leg_names[k] for k in perm),
        joint_names=tuple(spec.joint_names[k] for k in perm),
        foot_frames=tuple(spec.foot_frames[k] for k in perm),
        standing_pose=None if pose is None else tuple(v for k in perm for v in pose[3 * k : 3 * k + 3]),
    )
    message = (
        rf"leg '{leg}' \(joint '{leg}_hip_abd'\) is listed in role {role}, but its hip sits at {hip} in the body "
        r"frame; allowed: a hip in its role's quadrant \(FL \+x \+y, FR \+x -y, RL -x \+y, RR -x -y\)"
    )
    with pytest.raises(ModelStructureError, match=message):
        load_robot(wrong)


def test_an_unknown_joint_lists_the_urdf_joints():
    spec = builtin_spec("quadctl")
    joints = (("FL_hip_abd", "FL_hip_flex", "FL_ankle"), *spec.joint_names[1:])
    with pytest.raises(UnknownNameError, match=r"URDF joint 'FL_ankle'.*FL_knee"):
        load_robot(spec.replace(joint_names=joints))


# --------------------------------------------------------------------------- generated MJCF


def test_quadctl_robot_from_its_urdf_alone_matches_its_hand_written_twin(robot):
    """The MJCF generated from quadctl's URDF has robot.xml's servos and feet, and stands alike."""
    gen = load_robot(builtin_spec("quadctl").replace(mjcf=None))
    assert gen.mjcf_path is None and gen.mjcf_xml.startswith("<mujoco")
    for a, b in zip(gen.servo, robot.servo, strict=True):
        np.testing.assert_array_equal(a, b)
    assert gen.foot_radius == robot.foot_radius and gen.foot_friction == robot.foot_friction
    heights = []
    for r in (robot, gen):
        sim = Simulation(build_world(level=0, robot=r).model, r, None, substeps_per_control=10)
        sim.reset(r.q_nominal())
        sim.set_joint_targets(r.q_nominal())
        sim.step(500)
        heights.append(float(sim.read().body_pos[2]))
        assert sim.read().foot_contact.tolist() == [1.0, 1.0, 1.0, 1.0]
    assert heights[1] == pytest.approx(heights[0], abs=1e-3)


# --------------------------------------------------------------------------- Go1 and Solo12


def _robot_data():
    """example-robot-data's robots directory, or skip the test."""
    try:
        return example_robot_data_dir()
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")


def _builtin(name):
    _robot_data()
    return load_robot(name)


@pytest.fixture(scope="module", params=["go1", "solo12"])
def other_robot(request):
    return _builtin(request.param)


def test_other_robots_fk_matches_mujoco_foot_sites_at_random_configurations(other_robot):
    r = other_robot
    model = build_world(level=0, robot=r).model
    data = mujoco.MjData(model)
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, r.trunk_body)
    root_qadr = model.jnt_qposadr[model.body_jntadr[trunk]]
    qadr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in r.joint_names]
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f) for f in r.foot_frames]
    rng = np.random.default_rng(17)
    worst = 0.0
    for _ in range(100):
        q = r.random_configuration(rng)
        data.qpos[:] = model.qpos0
        data.qpos[root_qadr : root_qadr + 7] = [0, 0, 0, 1, 0, 0, 0]
        data.qpos[qadr] = q
        mujoco.mj_kinematics(model, data)
        worst = max(worst, float(np.abs(data.site_xpos[sites] - forward_kinematics(r, q)).max()))
    assert worst < 1e-6


def test_generated_mjcf_has_the_servos_sensors_and_feet_of_the_spec(other_robot):
    r = other_robot
    model = mujoco.MjModel.from_xml_string(r.mjcf_xml)
    spec = r.spec
    for i, name in enumerate(r.joint_names):
        servo = spec.servos[i % 3]
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        aid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        dof = model.jnt_dofadr[jid]
        assert model.actuator_trnid[aid, 0] == jid
        assert model.actuator_gainprm[aid, 0] == r.servo.kp[i] == model.actuator_biasprm[aid, 1] * -1
        if servo.kp is not None:
            assert r.servo.kp[i] == servo.kp
        torque = servo.torque_limit if servo.torque_limit is not None else r.pin_model.effortLimit[r.pin_joint_vids[i]]
        speed = servo.speed_limit if servo.speed_limit is not None else r.pin_model.velocityLimit[r.pin_joint_vids[i]]
        assert model.actuator_forcerange[aid].tolist() == [-torque, torque]
        assert model.actuator_ctrlrange[aid].tolist() == model.jnt_range[jid].tolist() == [r.q_min[i], r.q_max[i]]
        assert model.dof_damping[dof] == pytest.approx(torque / speed, rel=1e-12)  # back-EMF
        assert model.dof_armature[dof] == servo.armature and model.dof_frictionloss[dof] == servo.frictionloss
    names = r.mj
    dims = dict(zip(names.trunk_sensors, (3, 4, 3, 3, 3), strict=True))
    dims |= {n: 1 for n in (*names.joint_pos_sensors, *names.joint_vel_sensors, *names.foot_touch_sensors)}
    dims |= {n: 3 for n in (*names.foot_pos_sensors, *names.foot_vel_sensors)}
    for name, dim in dims.items():
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        assert sid >= 0 and model.sensor_dim[sid] == dim, name
    assert model.nsensor == len(r.mj.sensors()) and model.nu == 12
    # Contacts: the feet (the spec's spheres) and the trunk only.
    foot_geoms = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in r.mj.foot_geoms}
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, r.trunk_body)
    for g in range(model.ngeom):
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        assert model.geom_conaffinity[g] == 0
        if g in foot_geoms:
            assert model.geom_size[g, 0] == r.foot_radius
            assert model.geom_friction[g].tolist() == list(spec.foot.friction)
            continue
        b = model.geom_bodyid[g]
        while b != trunk:  # a trunk geom: fixed to the trunk, no joint on the way
            assert model.body_jntnum[b] == 0
            b = model.body_parentid[b]


def test_go1_and_solo12_numbers_come_from_their_files_and_sources():
    go1 = _builtin("go1")
    np.testing.assert_array_equal(go1.effort_limit[:3], [23.7, 23.7, 35.55])  # URDF: knee has a 1.5:1 extra reduction
    np.testing.assert_array_equal(go1.velocity_limit[:3], [30.1, 30.1, 20.06])
    assert go1.q_nominal()[:3].tolist() == [0.0, 0.8, -1.853]  # SRDF 'standing'
    assert go1.foot_radius == 0.02 and go1.nominal_hip_height == pytest.approx(0.2538, abs=1e-4)
    assert any("'base'" in note for note in go1.notes)  # its 1e-6 kg link's singular inertia, repaired
    solo = _builtin("solo12")
    np.testing.assert_allclose(solo.effort_limit, 2.7)
    np.testing.assert_array_equal(solo.velocity_limit, 80.0)
    np.testing.assert_array_equal(solo.q_max[:3], [1.2, 1.7, 3.4])  # ODRI's limits, not the URDF's 10 rad
    assert solo.leg_names == ("FL", "FR", "HL", "HR") and solo.leg_index("HL") == solo.leg_index("RL") == 2
    assert 0.014 < solo.foot_radius < 0.018  # from its foot collision mesh


def test_analytic_ik_solves_go1_and_refuses_solo12():
    go1 = _builtin("go1")
    q = go1.q_nominal() + 0.1
    np.testing.assert_allclose(analytic_ik(go1, forward_kinematics(go1, q)), q, atol=1e-9)
    solo = _builtin("solo12")
    with pytest.raises(AnalyticIKUnsupportedError, match=r"leg FL.*thigh.*not straight.*WholeLegIK"):
        analytic_ik(solo, forward_kinematics(solo, solo.q_nominal()))


def test_anymal_legs_in_urdf_order_lf_lh_rf_rh_load_and_solve():
    root = _robot_data() / "anymal_b_simple_description"
    legs = ("LF", "RF", "LH", "RH")
    joints = tuple(tuple(f"{leg}_{j}" for j in ("HAA", "HFE", "KFE")) for leg in legs)
    spec = RobotSpec(
        name="anymal",
        urdf=root / "robots" / "anymal.urdf",
        leg_names=legs,
        joint_names=joints,
        foot_frames=tuple(f"{leg}_FOOT" for leg in legs),
        standing_pose=srdf_pose(root / "srdf" / "anymal.srdf", "standing", tuple(j for leg in joints for j in leg)),
        servos=ServoSpec(kp=None, kv=None),  # the URDF's 80 N m, 15 rad/s
    )
    r = load_robot(spec)
    assert r.pin_joint_ids.tolist() == [0, 1, 2, 6, 7, 8, 3, 4, 5, 9, 10, 11]
    assert r.foot_radius == 0.031  # its foot collision sphere
    with pytest.raises(AnalyticIKUnsupportedError, match="leg FL"):
        analytic_ik(r, forward_kinematics(r, r.q_nominal()))
    ik = WholeLegIK(r)
    rng = np.random.default_rng(2)
    solved = 0
    for _ in range(100):
        q = np.clip(r.q_nominal() + rng.uniform(-0.3, 0.3, 12), r.q_min, r.q_max)
        solved += ik.solve(forward_kinematics(r, q), q_current=r.q_nominal()).converged
    assert solved >= 99


def test_visual_meshes_are_found_from_their_package_paths_and_unreadable_ones_are_noted():
    _robot_data()
    solo = load_robot(builtin_spec("solo12").replace(visual=True))
    model = mujoco.MjModel.from_xml_string(solo.mjcf_xml)
    assert model.nmesh == 18 and not solo.notes  # base, 4 hips, 4 upper, 4 lower legs, 4 feet; the base collides too
    visual = [g for g in range(model.ngeom) if model.geom_group[g] == 2]
    assert len(visual) == 17 and all(model.geom_contype[g] == 0 for g in visual)
    go1 = load_robot(builtin_spec("go1").replace(visual=True))
    assert any("trunk.dae (.dae) is not a format MuJoCo reads" in note for note in go1.notes)


def test_other_robots_example_refuses_ik_timing_runs_of_20_ticks_or_fewer(tmp_path, capsys, robot):
    """``--ticks`` must leave ticks to time after the first 20 (warm-up): 20 or fewer is one usage
    line and exit status 2 before anything runs; 21 gives the figures of one timed tick."""
    other = load_script("examples/other_robots.py")
    out = tmp_path / "o.json"
    fast = ["--robots", "quadctl", "--trials", "1", "--seconds", "0.1", "--repeats", "1", "--json", str(out)]
    for ticks in ("20", "5", "x"):
        assert other.main([*fast, "--ticks", ticks]) == 2
        assert capsys.readouterr().err.splitlines() == [
            f"other_robots.py: error: argument --ticks: {ticks!r} is invalid; allowed: an integer > 20 "
            "(the first 20 ticks are not timed) (see other_robots.py --help)"
        ]
    assert not out.exists()
    us, worst, qps = other.time_ik(robot, other.gait_targets(robot, 21))
    assert us > 0 and worst < 1e-3 and qps >= 1
