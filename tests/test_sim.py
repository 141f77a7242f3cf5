"""Simulation layer: spawning, sensors, divergence detection, and the baseline walking."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import quadctl.sim as sim_module
from quadctl import paths
from quadctl.controller import BaselineController
from quadctl.envs import AdaptiveGaitEnv
from quadctl.errors import ActionError, SimulationDivergedError
from quadctl.evaluation import run_trial, zero_policy
from quadctl.gait import GaitParams
from quadctl.sim import PACKED_SIZE, Simulation, finish_packed, quat_to_rpy, sensors_are_stateless
from quadctl.terrain import HARDEST_LEVEL
from quadctl.worlds import build_world, load_world


def _standing_sim(robot, world):
    sim = Simulation(world.model, robot, world.heightfield, substeps_per_control=10)
    c = BaselineController(robot)
    q0 = c.standing_targets().q_target
    return sim, c, q0


def test_robot_spawns_above_the_terrain(robot):
    world = build_world(seed=4, level=HARDEST_LEVEL)
    sim, _, q0 = _standing_sim(robot, world)
    for x in (0.0, 2.5, 7.0):
        sim.reset(q0, x=x, y=0.3, yaw=0.4)
        d = sim.data
        # No penetration at spawn: every contact the collision detector reports is a near miss.
        assert all(d.contact[i].dist > -1e-4 for i in range(d.ncon))
        feet = sim.read().foot_pos
        for p in feet:
            assert p[2] - robot.foot_radius > sim.terrain_height(p[0], p[1]) - 1e-4


def test_sensors_hold_the_simulator_state(robot):
    world = load_world(paths.WORLD_FLAT_PATH)
    sim, _c, q0 = _standing_sim(robot, world)
    sim.reset(q0, yaw=0.3)
    sim.step(50)
    r = sim.read()
    d = sim.data
    np.testing.assert_allclose(r.body_pos, d.xpos[sim.trunk_id], atol=1e-12)
    np.testing.assert_allclose(r.body_quat, d.xquat[sim.trunk_id] / np.linalg.norm(d.xquat[sim.trunk_id]), atol=1e-9)
    np.testing.assert_allclose(r.q, d.qpos[7:19], atol=1e-12)
    np.testing.assert_allclose(r.dq, d.qvel[6:18], atol=1e-12)
    for k, name in enumerate(("FL_foot", "FR_foot", "RL_foot", "RR_foot")):
        sid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_SITE, name)
        np.testing.assert_allclose(r.foot_pos[k], d.site_xpos[sid], atol=1e-12)
    assert r.foot_contact.tolist() == [1.0, 1.0, 1.0, 1.0]  # standing
    assert quat_to_rpy(r.body_quat)[2] == pytest.approx(0.3, abs=0.02)


def test_divergence_is_reported_not_reset(robot):
    world = build_world(seed=0)
    sim, _, q0 = _standing_sim(robot, world)
    sim.reset(q0)
    sim.data.qvel[:] = 1e12
    with pytest.raises(SimulationDivergedError, match=r"BADQ|non-finite"):
        sim.step()
    assert sim.time > 0  # not silently reset to t = 0
    with pytest.raises(SimulationDivergedError, match="reset first"):
        sim.step()


def test_nan_state_is_caught(robot):
    world = build_world(seed=0)
    sim, _, q0 = _standing_sim(robot, world)
    sim.reset(q0)
    sim.data.qpos[0] = np.nan
    with pytest.raises(SimulationDivergedError, match=r"BADQ|non-finite"):
        sim.step()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_joint_target_is_refused_and_the_previous_targets_stay(robot, bad):
    """MuJoCo clamps an infinite control to the servo's range and answers a NaN by zeroing every
    control: both would walk on silently."""
    world = build_world(seed=0)
    sim, _, q0 = _standing_sim(robot, world)
    sim.reset(q0)
    sim.set_joint_targets(q0)
    before = sim.data.ctrl.copy()
    targets = q0.copy()
    targets[4] = bad
    with pytest.raises(ActionError, match=r"joint targets must be finite; got \["):
        sim.set_joint_targets(targets)
    np.testing.assert_array_equal(sim.data.ctrl, before)


def test_non_finite_control_written_past_the_setter_is_caught_not_zeroed(robot):
    world = build_world(seed=0)
    sim, _, q0 = _standing_sim(robot, world)
    sim.reset(q0)
    sim.set_joint_targets(q0)
    sim.data.ctrl[4] = np.nan
    with pytest.raises(SimulationDivergedError, match="BADCTRL"):
        sim.step()


def test_baseline_moves_forward_on_flat_ground(robot):
    world = load_world(paths.WORLD_FLAT_PATH)
    sim, c, q0 = _standing_sim(robot, world)
    sim.reset(q0)
    c.reset(q0)
    x0 = sim.read().body_pos[0]
    for _ in range(150):  # 3 s at 50 Hz
        out = c.step(sim.dt_control, sim.body_rpy())
        sim.set_joint_targets(out.q_target)
        sim.step()
    assert sim.read().body_pos[0] - x0 > 0.5


def test_baseline_walks_30_s_on_flat_ground_straight_at_half_nominal_speed_or_more(robot):
    env = AdaptiveGaitEnv(terrain_world="flat", episode_seconds=31.0)
    trial = run_trial(env, zero_policy(env), seconds=30.0, seed=0, randomize=False)
    assert not trial.fell
    assert trial.duration == pytest.approx(30.0, abs=0.05)
    assert trial.speed >= 0.5 * GaitParams().nominal_speed()
    assert trial.lateral_drift <= 0.05 * trial.distance


def test_baseline_does_not_fall_on_default_rough_terrain_in_10_trials():
    env = AdaptiveGaitEnv(terrain_seeds=list(range(1000, 1010)), episode_seconds=18.0)
    speeds = []
    for i in range(10):
        trial = run_trial(env, zero_policy(env), seconds=17.0, seed=i, terrain_seed=1000 + i)
        assert not trial.fell, f"fell on terrain {1000 + i}"
        speeds.append(trial.speed)
    assert min(speeds) > 0.05  # it walks; the speed itself is reported by examples/walk_baseline.py


def _walk(robot, world, reuse_forward, nudge_at=None):
    sim, c, q0 = _standing_sim(robot, world)
    sim.reuse_forward = reuse_forward
    sim.reset(q0)
    c.reset(q0)
    rng = np.random.default_rng(3)
    for i in range(150):
        r = sim.read()
        if nudge_at is not None and i == nudge_at:
            sim.data.qvel[0] += 0.3  # a push written straight into the state after the read
        sim.set_joint_targets(c.step(sim.dt_control, quat_to_rpy(r.body_quat)).q_target + rng.normal(0, 0.05, 12))
        sim.step()
    # The switch is what it says: the fast path ran at every step after a read, or never.
    # (Not at the first: the reset's own forward pass is not a read's.)
    assert sim.forward_reuses == (149 - (nudge_at is not None) if reuse_forward else 0)
    return sim.data.qpos.copy(), sim.data.qvel.copy()


def test_reusing_the_read_forward_pass_is_bitwise_mj_step(robot):
    world = load_world(paths.WORLD_TRAIN_PATH)
    for a, b in zip(_walk(robot, world, True), _walk(robot, world, False), strict=True):
        np.testing.assert_array_equal(a, b)
    # A state written after the read is noticed: the step then recomputes everything.
    for a, b in zip(_walk(robot, world, True, nudge_at=40), _walk(robot, world, False, nudge_at=40), strict=True):
        np.testing.assert_array_equal(a, b)


def _walk_states(robot, world, skip_inner_sensors, reuse_forward, meter_work=False):
    """qpos, qvel and sensordata after every step of a noisy trot on rough ground (substep counts
    10, 1 and 2 in turn), every reading, the simulation and the controls of every step."""
    sim, c, q0 = _standing_sim(robot, world)
    sim.skip_inner_sensors = skip_inner_sensors
    sim.reuse_forward = reuse_forward
    sim.meter_work = meter_work
    sim.reset(q0)
    c.reset(q0)
    rng = np.random.default_rng(5)
    states, readings, controls = [], [], []
    for i in range(120):
        r = sim.read()
        readings.append(r.packed.copy())
        sim.set_joint_targets(c.step(sim.dt_control, quat_to_rpy(r.body_quat)).q_target + rng.normal(0, 0.05, 12))
        controls.append(sim.data.ctrl.copy())
        sim.step((None, 1, 2)[i % 3])
        states.append(np.concatenate([sim.data.qpos, sim.data.qvel, sim.data.sensordata]))
    return np.array(states), np.array(readings), sim, controls


@pytest.mark.parametrize("reuse_forward", [True, False])
def test_skipping_the_inner_steps_sensors_changes_no_bit(robot, reuse_forward):
    world = load_world(paths.WORLD_TRAIN_PATH)
    assert Simulation(world.model, robot).skip_inner_sensors  # the default, on this world
    fast, fast_readings, *_ = _walk_states(robot, world, True, reuse_forward)
    plain, plain_readings, *_ = _walk_states(robot, world, False, reuse_forward)
    # The state after every step, and what the sensors hold right after it (the last substep's
    # values, which feet_xy and the ROS 2 bridge read without a forward pass), and every reading.
    np.testing.assert_array_equal(fast, plain)
    np.testing.assert_array_equal(fast_readings, plain_readings)
    assert np.ptp(plain_readings[:, 61:65], axis=0).max() == 1.0  # the feet touched down and lifted
    assert world.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_SENSOR == 0  # restored


@pytest.mark.parametrize("reuse_forward", [True, False])
def test_the_work_meter_changes_no_bit_and_counts_every_physics_step(robot, reuse_forward):
    world = load_world(paths.WORLD_TRAIN_PATH)
    plain_states, plain_readings, plain, _ = _walk_states(robot, world, True, reuse_forward)
    states, readings, sim, controls = _walk_states(robot, world, True, reuse_forward, meter_work=True)
    np.testing.assert_array_equal(states, plain_states)
    np.testing.assert_array_equal(readings, plain_readings)
    assert plain.work_abs == plain.work_positive == 0.0  # off: nothing counted
    # The same controls replayed with plain mj_step, one physics step at a time: the work of a step
    # is its actuator forces times the joint velocities it integrated the positions with.
    replay, _, q0 = _standing_sim(robot, world)
    replay.reset(q0)
    m, d = world.model, replay.data
    act, dof, dt = sim._act, sim._vadr, m.opt.timestep
    work_abs = work_positive = 0.0
    for i, ctrl in enumerate(controls):
        d.ctrl[:] = ctrl
        for _ in range((10, 1, 2)[i % 3]):
            mujoco.mj_step(m, d)
            p = d.actuator_force[act] * d.qvel[dof]
            work_abs += float(np.abs(p).sum()) * dt
            work_positive += float(np.maximum(p, 0.0).sum()) * dt
    np.testing.assert_array_equal(d.qpos, sim.data.qpos)
    # (The meter sums each call's steps at once: another order of the same terms.)
    assert sim.work_abs == pytest.approx(work_abs, rel=1e-12)
    assert sim.work_positive == pytest.approx(work_positive, rel=1e-12)
    assert work_abs > 1.0 and 0.3 * work_abs < work_positive < work_abs


def test_finished_raw_rows_are_the_readings(robot):
    """read_raw + finish_packed (the batched environment's way) gives read()'s values to the bit."""
    world = load_world(paths.WORLD_TRAIN_PATH)
    sim, c, q0 = _standing_sim(robot, world)
    sim.reset(q0)
    c.reset(q0)
    raw, packed = [], []
    for _ in range(60):
        row = np.empty(PACKED_SIZE)
        sim.read_raw(row)
        raw.append(row)
        r = sim.read()
        packed.append(r.packed)
        sim.set_joint_targets(c.step(sim.dt_control, quat_to_rpy(r.body_quat)).q_target)
        sim.step()
    raw, packed = np.array(raw), np.array(packed)
    assert not np.array_equal(raw, packed)  # raw forces and an unnormalised quaternion
    assert set(np.unique(packed[:, 61:65])) == {0.0, 1.0}  # feet in contact and in the air
    finish_packed(raw)
    np.testing.assert_array_equal(raw, packed)


@pytest.mark.parametrize(
    "sensor",
    ['<jointpos joint="j" delay="0.01" nsample="5"/>', '<jointpos joint="j" interval="0.01"/>', '<user dim="1"/>'],
)
def test_sensors_that_keep_state_are_computed_at_every_step(robot, sensor, monkeypatch):
    """A delayed, sampled or user sensor would change if inner steps skipped it: such a model is
    not stateless, and a simulation of a world that is not steps every sensor, whatever is asked."""
    xml = '<mujoco><worldbody><body><joint name="j"/><geom size="0.1"/></body></worldbody><sensor>{}</sensor></mujoco>'
    assert sensors_are_stateless(mujoco.MjModel.from_xml_string(xml.format('<jointpos joint="j"/>')))
    assert not sensors_are_stateless(mujoco.MjModel.from_xml_string(xml.format(sensor)))
    world = load_world(paths.WORLD_TRAIN_PATH)
    monkeypatch.setattr(sim_module, "sensors_are_stateless", lambda model: False)
    assert not Simulation(world.model, robot, skip_inner_sensors=True).skip_inner_sensors


@pytest.mark.parametrize("name", ["go1", "solo12"])
def test_a_robot_loaded_from_its_urdf_alone_stands_senses_and_trots(name):
    """Go1 and Solo12 (generated MJCF): the sensors hold the simulator state under the robot's own
    names, and the baseline trot with the robot-scaled gait walks forward on flat ground."""
    from quadctl.gait import GaitRanges
    from quadctl.robot import load_robot
    from quadctl.robots import RobotDataMissingError
    from quadctl.robots.builtin import example_robot_data_dir

    try:
        example_robot_data_dir(name)
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")
    robot = load_robot(name)
    world = build_world(level=0, robot=robot)
    sim = Simulation(world.model, robot, None, substeps_per_control=10)
    ranges = GaitRanges.for_robot(robot)
    c = BaselineController(robot, params=ranges.defaults(), ranges=ranges)
    q0 = c.standing_targets().q_target
    sim.reset(q0)
    c.reset(q0)
    sim.step(250)
    r = sim.read()
    d = sim.data
    assert r.foot_contact.tolist() == [1.0, 1.0, 1.0, 1.0]
    for k, site in enumerate(robot.mj.foot_sites):
        sid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_SITE, site)
        np.testing.assert_allclose(r.foot_pos[k], d.site_xpos[sid], atol=1e-12)
    for i, joint in enumerate(robot.joint_names):
        jid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        assert r.q[i] == d.qpos[sim.model.jnt_qposadr[jid]]
    assert r.body_pos[2] == pytest.approx(robot.nominal_hip_height + robot.foot_radius, abs=0.03)
    x0 = r.body_pos[0]
    for _ in range(150):  # 3 s
        out = c.step(sim.dt_control, sim.body_rpy())
        sim.set_joint_targets(out.q_target)
        sim.step()
    r = sim.read()
    assert np.degrees(np.abs(quat_to_rpy(r.body_quat)[:2])).max() < 20
    assert r.body_pos[0] - x0 > 0.5 * ranges.defaults().nominal_speed() * 3.0
