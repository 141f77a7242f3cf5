"""BatchedLegKinematics: n configurations' joint Jacobians and foot positions in one NumPy pass, bit
for bit Pinocchio's (LegKinematics), and None wherever it would not be."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from conftest import load_script

from quadctl.batched.kinematics import BatchedLegKinematics
from quadctl.errors import ModelStructureError
from quadctl.kinematics import LegKinematics
from quadctl.robot import load_robot
from quadctl.robots import RobotDataMissingError


def assert_pinocchio_bitwise(kin: BatchedLegKinematics, robot, q: np.ndarray) -> None:
    """compute() at the rows of q (m, 12) equals LegKinematics at each, bit for bit (so -0.0 is
    not 0.0)."""
    jac, p_feet = kin.compute(np.ascontiguousarray(q.T))
    assert jac.shape == (6, 12, len(q)) and p_feet.shape == (12, len(q))
    ref = LegKinematics(robot)
    for e, q_e in enumerate(q):
        ref.update(q_e)
        expected = np.ascontiguousarray(ref.joint_jacobians)
        np.testing.assert_array_equal(np.ascontiguousarray(jac[:, :, e]).view(np.uint64), expected.view(np.uint64))
        np.testing.assert_array_equal(
            np.ascontiguousarray(p_feet[:, e]).view(np.uint64), ref.foot_positions().reshape(12).view(np.uint64)
        )


def test_quadctls_robot_is_pinocchio_to_the_bit(robot):
    """On this platform the check passes (else the batched IK silently falls back to Pinocchio per
    environment: this test says so), and it holds on configurations the check did not draw, one
    at a time and 300 at once, and beyond the joint limits."""
    kin = BatchedLegKinematics.for_robot(robot)
    assert kin is not None, "the NumPy kinematics is not Pinocchio's to the bit on this platform"
    rng = np.random.default_rng(11)
    q = rng.uniform(robot.q_min, robot.q_max, size=(300, 12))
    assert_pinocchio_bitwise(kin, robot, q)
    assert_pinocchio_bitwise(kin, robot, q[:1])
    assert_pinocchio_bitwise(kin, robot, rng.uniform(-4.0, 4.0, size=(50, 12)))


@pytest.mark.parametrize("name", ["go1", "solo12"])
def test_other_robots_are_pinocchio_to_the_bit(name):
    """Go1's URDF orders its legs FR, FL, RR, RL (role order maps them); Solo12's joints have
    other placements: the same bits as Pinocchio's."""
    try:
        robot = load_robot(name)
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")
    kin = BatchedLegKinematics.for_robot(robot)
    assert kin is not None
    q = np.random.default_rng(12).uniform(robot.q_min, robot.q_max, size=(100, 12))
    assert_pinocchio_bitwise(kin, robot, q)


def test_a_result_one_ulp_off_is_refused(robot):
    """The construction check compares bits: a foot one ulp away makes for_robot return None."""

    class OneUlpOff(BatchedLegKinematics):
        def compute(self, q):
            jac, p_feet = super().compute(q)
            p_feet[5, -1] = np.nextafter(p_feet[5, -1], np.inf)
            return jac, p_feet

    assert BatchedLegKinematics.for_robot(robot) is not None
    assert OneUlpOff.for_robot(robot) is None


def test_a_leg_that_is_not_a_chain_is_not_supported(robot):
    """Joints named out of their chain's order: the constructor
    raises ModelStructureError naming the joint, for_robot returns None."""
    names = list(robot.joint_names)
    names[1], names[2] = names[2], names[1]  # the front-left knee before its hip (both about y)
    shuffled = SimpleNamespace(
        pin_model=robot.pin_model,
        joint_names=names,
        pin_foot_frame_ids=robot.pin_foot_frame_ids,
        q_min=robot.q_min,
        q_max=robot.q_max,
        q_nominal=robot.q_nominal,
    )
    with pytest.raises(ModelStructureError, match="hangs from"):
        BatchedLegKinematics(shuffled)
    assert BatchedLegKinematics.for_robot(shuffled) is None


def test_a_negative_zero_in_a_placement_keeps_its_sign(robot):
    """Hip placements with z = -0.0 (Pinocchio keeps the sign on the trunk's joints, whose world
    placement is their placement): still Pinocchio's to the bit, so the NumPy pass is kept."""
    model = pin.Model(robot.pin_model)
    for name in robot.joint_names[0::3]:
        placement = model.jointPlacements[model.getJointId(name)]
        t = placement.translation.copy()
        t[2] = -0.0
        placement.translation = t
        model.jointPlacements[model.getJointId(name)] = placement
    signed = SimpleNamespace(
        **{
            k: getattr(robot, k)
            for k in (
                "joint_names",
                "pin_foot_frame_ids",
                "pin_joint_ids",
                "pin_joint_vids",
                "q_min",
                "q_max",
                "q_nominal",
            )
        },
        pin_model=model,
    )
    assert np.signbit(model.jointPlacements[model.getJointId(robot.joint_names[0])].translation[2])
    assert BatchedLegKinematics.for_robot(signed) is not None


def test_the_benchmarks_twins_step_the_same_observations(monkeypatch):
    """``bench.py``'s twins (NumPy kinematics, Pinocchio per environment) step the rough world
    with the same seeds and actions and report positive times (a short run of 4 environments);
    their observations are compared at every step: a NumPy pass one ulp off after its check makes
    the function raise."""
    bench = load_script("benchmarks/bench.py")
    out = bench.kinematics_twins(n_envs=4, steps=5)
    keys = ["batched_step_ms", "batched_controller_ms", "batched_step_ms_pinocchio", "batched_controller_ms_pinocchio"]
    assert all(out[k] > 0 for k in keys)
    assert out["batched_kinematics_step_gain"] == out["batched_step_ms_pinocchio"] / out["batched_step_ms"]
    compute = BatchedLegKinematics.compute

    def one_ulp_off(self, q):
        jac, p_feet = compute(self, q)
        return jac, np.nextafter(p_feet, np.inf)

    monkeypatch.setattr(BatchedLegKinematics, "compute", one_ulp_off)
    monkeypatch.setattr(BatchedLegKinematics, "matches_pinocchio", lambda self, q: True)
    with pytest.raises(RuntimeError, match="observations differ"):
        bench.kinematics_twins(n_envs=4, steps=5)
