"""ROS 2 interfaces: bags read back with rosbags, DDS wire bytes against rosbags' CDR, and the live
bridge in a separate process on loopback-only DDS."""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
import time

import mujoco
import numpy as np
import pytest
import yaml
from conftest import REPO_ROOT, load_script

pytest.importorskip("rosbags")
pytest.importorskip("cyclonedds")

from rosbags.rosbag2 import Reader
from rosbags.typesys.base import Nodetype

from quadctl import paths
from quadctl.envs import EnvConfig, make_env
from quadctl.errors import ActionError, ConfigError, UnknownNameError
from quadctl.evaluation import run_trials, trial_specs, zero_policy
from quadctl.robot import FOOT_FRAMES, JOINT_NAMES, LEG_NAMES, load_robot
from quadctl.ros2 import topics
from quadctl.ros2.__main__ import parser
from quadctl.ros2.bag import BagRecorder, TrialBags
from quadctl.ros2.bridge import BaselineDriver, Bridge, StoredCommand, make_simulation
from quadctl.ros2.cdr import FrameEncoder
from quadctl.ros2.dds import LOOPBACK_CONFIG, DdsNode, loopback_environment
from quadctl.ros2.errors import RecordingError, StaleReadingError
from quadctl.ros2.idl import dds_topic_name, dds_type, dds_type_name
from quadctl.ros2.messages import TYPESTORE, StateReader, VelocityCommand, build, serialize
from quadctl.ros2.topics import RateSchedule
from quadctl.sim import CONTACT_FORCE_THRESHOLD
from quadctl.worlds import load_world

DT_NS = 20_000_000  # the 50 Hz controller period [ns]
#: The shipped policies evaluate.py runs by default.
SHIPPED = ("adaptive_gait", "residual_walk")
#: A DDS domain of this test process (other test runs on this machine use other domains).
DOMAIN = 120 + os.getpid() % 100


def _pad4(data: bytes) -> bytes:
    return data + b"\0" * (-len(data) % 4)


@pytest.fixture
def walking(robot):
    """A flat-ground simulation with the baseline trot, reset and settled."""
    sim = make_simulation(load_world(paths.WORLD_FLAT_PATH), robot)
    driver = BaselineDriver(robot)
    driver.reset(sim)
    return sim, driver


def _tick(sim, driver):
    reading = sim.read()
    q_target = driver.step(sim, reading)
    sim.set_joint_targets(q_target)
    return reading, q_target


def _to_idl(value, desc):
    """A cyclonedds sample of a rosbags message, built field by field from the type store (an
    independent path to the sample, not through any serialiser)."""
    kind, arg = desc
    if kind == Nodetype.NAME:
        _, fields = TYPESTORE.fielddefs[arg]
        return dds_type(arg)(**{name: _to_idl(getattr(value, name), d) for name, d in fields})
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return [_to_idl(v, arg[0]) for v in value]
    return value.item() if isinstance(value, np.generic) else value


def test_bag_round_trip(tmp_path, walking, robot):
    sim, driver = walking
    path = tmp_path / "walk"
    command = VelocityCommand(0.3, 0.0, 0.2)
    expected = []  # (stamp [ns], reading, q_target, command) per tick
    with BagRecorder(path, rates={"/tf": 25.0}) as bag:
        for k in range(100):  # 2 s at 50 Hz
            reading, q_target = _tick(sim, driver)
            cmd = command if k >= 50 else None
            bag.record(sim, reading, q_target, cmd)
            expected.append((round(reading.time * 1e9), reading, q_target.copy(), cmd))
            sim.step()
    stamps = [e[0] for e in expected]

    metadata = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert (metadata["version"], metadata["storage_identifier"]) == (9, "mcap")
    assert metadata["relative_file_paths"] == ["walk.mcap"]
    with Reader(path) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == {t.name: t.msgtype for t in topics.BAG_TOPICS}
        messages: dict[str, list] = {t.name: [] for t in topics.BAG_TOPICS}
        for conn, bag_time, raw in reader.messages():
            messages[conn.topic].append((bag_time, TYPESTORE.deserialize_cdr(raw, conn.msgtype)))

    counts = {name: len(ms) for name, ms in messages.items()}
    assert counts == {
        "/clock": 100,
        "/joint_states": 100,
        "/joint_targets": 100,
        "/imu": 100,
        "/odom": 100,
        "/tf": 50,
        "/foot_contacts": 100,
        "/cmd_vel": 50,
        "/cmd_vel_in_force": 50,
    }
    assert counts == bag.counts

    def header_ns(msg):
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec

    # Stamps: simulated time, strictly increasing at the recorded rate, equal to the bag's time.
    for name, ms in messages.items():
        bag_times = [t for t, _ in ms]
        assert all(b > a for a, b in itertools.pairwise(bag_times)), name
        step = 2 * DT_NS if name == "/tf" else DT_NS
        assert set(np.diff(bag_times).tolist()) == {step}, name
    assert [t for t, _ in messages["/clock"]] == stamps
    assert [m.clock.sec * 1_000_000_000 + m.clock.nanosec for _, m in messages["/clock"]] == stamps
    assert [header_ns(m) for _, m in messages["/joint_states"]] == stamps
    assert [t for t, _ in messages["/cmd_vel"]] == stamps[50:]
    assert [header_ns(m.transforms[0]) for _, m in messages["/tf"]] == stamps[::2]

    # Joint states: names, positions [rad], velocities [rad/s], efforts [N m] within the limits.
    for (_, js), (_, reading, _, _) in zip(messages["/joint_states"], expected, strict=True):
        assert js.name == list(JOINT_NAMES)
        np.testing.assert_array_equal(js.position, reading.q)
        np.testing.assert_array_equal(js.velocity, reading.dq)
        assert np.all(np.abs(js.effort) <= robot.effort_limit + 1e-9)
    assert max(np.abs(js.effort).max() for _, js in messages["/joint_states"]) > 0.1  # torques, not zeros
    for (_, jt), (_, _, q_target, _) in zip(messages["/joint_targets"], expected, strict=True):
        assert jt.name == list(JOINT_NAMES)
        np.testing.assert_array_equal(jt.position, q_target)
        assert len(jt.velocity) == len(jt.effort) == 0

    # Odometry odom -> trunk: pose in odom, twist in the trunk frame; the TF agrees with it.
    for (_, od), (_, tf), (_, reading, _, _) in zip(
        messages["/odom"][::2], messages["/tf"], expected[::2], strict=True
    ):
        assert (od.header.frame_id, od.child_frame_id) == ("odom", "trunk")
        p = od.pose.pose.position
        np.testing.assert_array_equal([p.x, p.y, p.z], reading.body_pos)
        o = od.pose.pose.orientation
        w, x, y, z = reading.body_quat
        np.testing.assert_array_equal([o.x, o.y, o.z, o.w], [x, y, z, w])
        r = _rotation(reading.body_quat)
        v = od.twist.twist.linear
        np.testing.assert_allclose([v.x, v.y, v.z], r.T @ reading.body_linvel, atol=1e-12)
        a = od.twist.twist.angular
        np.testing.assert_array_equal([a.x, a.y, a.z], reading.body_angvel)
        frames = [(t.header.frame_id, t.child_frame_id) for t in tf.transforms]
        assert frames == [("odom", "trunk")] + [("trunk", f) for f in FOOT_FRAMES]
        for i, t in enumerate(tf.transforms[1:]):
            tr = t.transform.translation
            np.testing.assert_allclose([tr.x, tr.y, tr.z], r.T @ (reading.foot_pos[i] - reading.body_pos), atol=1e-12)
            q = t.transform.rotation
            assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 1e-9

    # IMU: frame trunk, the trunk's orientation and body rates; no linear acceleration (REP 145).
    for (_, imu), (_, reading, _, _) in zip(messages["/imu"], expected, strict=True):
        assert imu.header.frame_id == "trunk"
        np.testing.assert_array_equal(
            [imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z], reading.body_angvel
        )
        assert imu.linear_acceleration_covariance[0] == -1.0
        assert imu.orientation_covariance[0] == 0.0

    # Foot contacts: per-leg flag and normal force [N], consistent with the threshold.
    for (_, fc), (_, reading, _, _) in zip(messages["/foot_contacts"], expected, strict=True):
        assert fc.name == list(LEG_NAMES)
        np.testing.assert_array_equal(fc.position, reading.foot_contact)
        assert np.all(fc.effort >= 0.0)
        np.testing.assert_array_equal(fc.effort > CONTACT_FORCE_THRESHOLD, fc.position == 1.0)
    assert 0 < sum(fc.position.sum() for _, fc in messages["/foot_contacts"]) < 400  # a trot: some feet up

    # The command, while in force.
    for (_, tw), (_, ts) in zip(messages["/cmd_vel"], messages["/cmd_vel_in_force"], strict=True):
        assert (tw.linear.x, tw.linear.y, tw.angular.z) == tuple(command)
        assert ts.twist == tw and ts.header.frame_id == "trunk"


def _rotation(quat_wxyz):
    w, x, y, z = quat_wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_bag_rejects_time_going_back_and_existing_dirs(tmp_path, walking):
    sim, _ = walking
    with pytest.raises(RecordingError, match="exists"):
        BagRecorder(tmp_path)
    bag = BagRecorder(tmp_path / "b", storage="sqlite3")
    bag.record(sim)
    with pytest.raises(RecordingError, match="went from"):
        bag.record(sim)  # same simulated time
    stale = sim.read()
    sim.step()
    with pytest.raises(StaleReadingError):
        bag.record(sim, stale)
    with pytest.raises(ActionError):
        bag.record(sim, q_target=np.zeros(3))
    bag.close()
    with Reader(tmp_path / "b") as reader:
        assert reader.message_count == 7
    assert (tmp_path / "b" / "b.db3").is_file()
    with pytest.raises(RecordingError, match="closed"):
        bag.record(sim)


def test_state_reader_frames_match_mujoco(walking):
    """Trunk twist and foot poses in the trunk frame against MuJoCo's own frames, with the
    model's unrotated foot sites and with rotated ones."""
    sim, driver = walking
    for _ in range(20):
        _tick(sim, driver)
        sim.step()
    m, d = sim.model, sim.data
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f) for f in FOOT_FRAMES]
    for rotated in (False, True):
        if rotated:
            rng = np.random.default_rng(3)
            for site in sites:
                q = rng.normal(size=4)
                m.site_quat[site] = q / np.linalg.norm(q)
                m.site_sameframe[site] = 0  # else MuJoCo keeps the compiled "site frame = body frame"
            mujoco.mj_forward(m, d)
        state = StateReader(sim).read()
        r = d.xmat[sim.trunk_id].reshape(3, 3)
        np.testing.assert_allclose(state.v_trunk_in_trunk, r.T @ sim.read().body_linvel, atol=1e-12)
        for i, site in enumerate(sites):
            np.testing.assert_allclose(
                state.p_foot_in_trunk[i], r.T @ (d.site_xpos[site] - d.xpos[sim.trunk_id]), atol=1e-12
            )
            wxyz = np.empty(4)
            mujoco.mju_mat2Quat(wxyz, (r.T @ d.site_xmat[site].reshape(3, 3)).ravel())
            xyzw = np.r_[wxyz[1:], wxyz[0]]
            got = state.quat_foot_in_trunk[i]
            assert min(np.abs(got - xyzw).max(), np.abs(got + xyzw).max()) < 1e-9, (rotated, i)


def test_encoder_bytes_equal_rosbags_and_cyclonedds_serialisation(walking):
    """The fast encoder's bytes equal rosbags' CDR of the builders' messages, and a cyclonedds
    sample of the same message (generated type, built field by field) serialises to those bytes:
    what the bridge sends is what a ROS 2 node decodes."""
    sim, driver = walking
    for _ in range(30):
        reading, q_target = _tick(sim, driver)
        sim.step()
    reading, q_target = _tick(sim, driver)
    state = StateReader(sim).read(reading, q_target, VelocityCommand(0.25, -0.05, 0.4))
    encoder = FrameEncoder()
    encoder.encode(state)
    for spec in topics.TOPICS:
        rosbags_bytes = serialize(spec.name, state)
        assert bytes(encoder.payload(spec.name)) == rosbags_bytes, spec.name
        assert bytes(encoder.padded(spec.name)) == _pad4(rosbags_bytes)
        sample = _to_idl(build(spec.name, state), (Nodetype.NAME, spec.msgtype))
        assert type(sample).__idl_typename__ == dds_type_name(spec.msgtype)
        assert sample.serialize() == _pad4(rosbags_bytes), spec.name
        assert dds_type(spec.msgtype).deserialize(bytes(encoder.padded(spec.name))) == sample
    assert dds_type_name("sensor_msgs/msg/JointState") == "sensor_msgs::msg::dds_::JointState_"
    assert dds_topic_name("/joint_states") == "rt/joint_states"


def test_rate_schedule():
    s = RateSchedule(["/a", "/b"], {"/b": 30.0})
    due = [s.due(k * DT_NS) for k in range(500)]  # 10 s of 50 Hz calls
    assert sum("/a" in d for d in due) == 500
    assert sum("/b" in d for d in due) == 300  # 30 Hz on average
    with pytest.raises(UnknownNameError):
        RateSchedule(["/a"], {"/c": 1.0})
    with pytest.raises(ConfigError):
        RateSchedule(["/a"], {"/a": 0.0})


def test_stored_command_forwards_to_set_command():
    class Commandable:
        def __init__(self):
            self.calls = []

        def set_command(self, vx, vy, yaw_rate):
            self.calls.append((vx, vy, yaw_rate))

    c = Commandable()
    sink = StoredCommand(c)
    assert sink(VelocityCommand(0.1, 0.2, 0.3)) == (0.1, 0.2, 0.3)
    assert sink(None) is None
    assert c.calls == [(0.1, 0.2, 0.3), (0.0, 0.0, 0.0)]
    assert StoredCommand(object())(VelocityCommand(1, 2, 3)) == (1, 2, 3)  # stored only


def test_bridge_routes_commands_in_process(walking):
    """In one process: /cmd_vel reaches the sink, /cmd_vel_in_force shows what the sink accepted,
    and the command lapses after the timeout."""
    sim, driver = walking
    node = DdsNode(DOMAIN + 1, LOOPBACK_CONFIG)
    accepted = []

    def clamp(cmd):
        accepted.append(cmd)
        return None if cmd is None else cmd._replace(vx=min(cmd.vx, 0.2))

    try:
        bridge = Bridge(sim, driver, node=node, command_sink=clamp, command_timeout=0.3)
        idle = bridge.run(0.1, real_time_factor=None)  # no reader: nothing is built or written
        assert idle.ticks == 5 and idle.emit_seconds == 0.0
        assert set(bridge.subscribers.values()) == {0}
        cmd_writer = node.writer(topics.CMD_VEL)
        in_force = node.reader(topics.CMD_VEL_IN_FORCE, depth=1000)
        joint_states = node.reader(topics.JOINT_STATES, depth=1000)
        assert bridge.subscribers["/joint_states"] == 1 and bridge.subscribers["/imu"] == 0
        twist = TYPESTORE.types["geometry_msgs/msg/Twist"]
        vector3 = TYPESTORE.types["geometry_msgs/msg/Vector3"]
        msg = twist(linear=vector3(x=0.5, y=0.1, z=0.0), angular=vector3(x=0.0, y=0.0, z=0.3))
        cmd_writer.write(_pad4(bytes(TYPESTORE.serialize_cdr(msg, "geometry_msgs/msg/Twist"))))
        stats = bridge.run(0.2, real_time_factor=None)
        assert stats.ticks == 10 and stats.commands == 1
        assert accepted == [VelocityCommand(0.5, 0.1, 0.3)]
        got = in_force.take_messages()
        assert len(got) == 10
        assert [(m.twist.linear.x, m.twist.linear.y, m.twist.angular.z) for m in got] == [(0.2, 0.1, 0.3)] * 10
        assert len(joint_states.take()) == 10
        time.sleep(0.35)  # past the command timeout (wall clock)
        bridge.run(0.1, real_time_factor=None)
        assert accepted[-1] is None and bridge.command is None
        assert in_force.take() == []
        bridge.close()
    finally:
        node.close()


def test_cli_help_documents_the_bridge(capsys):
    with pytest.raises(SystemExit) as exc:
        parser().parse_args(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for word in ("/joint_states", "/cmd_vel", "/clock", "--fast", "--seconds", "--loopback", "--rate"):
        assert word in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--level", "9"], "argument --level: invalid choice: 9"),
        (["--seconds", "-1"], "argument --seconds: '-1' is invalid"),
        (["--rate", "tf25"], "argument --rate: expected TOPIC=HZ (e.g. /tf=25); got 'tf25'"),
        (["--world", "nope.xml"], "nope.xml"),
        (["--domain-id", "999"], "argument --domain-id: '999' is invalid; allowed: an integer in [0, 232]"),
        (["--domain-id", "-1"], "argument --domain-id: '-1' is invalid; allowed: an integer in [0, 232]"),
    ],
)
def test_bridge_cli_errors_are_one_line_and_status_2(args, message, capsys):
    from quadctl.ros2.__main__ import main

    assert main(args) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("python -m quadctl.ros2: error: ") and message in err[0], err


def test_import_quadctl_without_the_ros2_packages():
    code = (
        "import sys\n"
        "sys.modules['rosbags'] = None; sys.modules['cyclonedds'] = None\n"
        "import quadctl, quadctl.ros2\n"
        "from quadctl.errors import QuadctlError\n"
        "try:\n"
        "    quadctl.ros2.BagRecorder\n"
        "except QuadctlError as exc:\n"
        "    print(type(exc).__name__, exc)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True).stdout
    assert out.startswith("Ros2DependencyError") and "pip install quadctl[ros2]" in out


def _wait(predicate, timeout: float, poll: float = 0.01) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(poll)
    return False


def test_bridge_process_on_loopback(tmp_path):
    """The bridge CLI in its own process, real time, loopback-only DDS: /joint_states and /odom
    arrive at 50 Hz (by their stamps and by the count per wall second), the wire bytes are
    rosbags' CDR, and a /cmd_vel published here comes back as the command in force."""
    env = {**os.environ, **loopback_environment(tmp_path)}
    node = DdsNode(DOMAIN, LOOPBACK_CONFIG)
    proc = None
    try:
        joint_states = node.reader(topics.JOINT_STATES, depth=1000)
        odom = node.reader(topics.ODOM, depth=1000)
        in_force = node.reader(topics.CMD_VEL_IN_FORCE, depth=1000)
        cmd_writer = node.writer(topics.CMD_VEL)
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "quadctl.ros2",
                "--domain-id",
                str(DOMAIN),
                "--seconds",
                "6",
                "--command-timeout",
                "0",
            ],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        started = _wait(lambda: proc.poll() is not None or bool(joint_states.take()), timeout=40.0)
        assert started and proc.poll() is None, f"no /joint_states from the bridge: {proc.poll()=}"
        odom.take()

        # A window of wall time: every sample of it, with stamps and raw payloads.
        window = 2.0
        start = time.monotonic()
        js_raw: list[bytes] = []
        odom_raw: list[bytes] = []
        while time.monotonic() - start < window:
            js_raw += joint_states.take()
            odom_raw += odom.take()
            time.sleep(0.01)
        elapsed = time.monotonic() - start
        js_raw += joint_states.take()
        odom_raw += odom.take()
        for raw_list, msgtype in ((js_raw, "sensor_msgs/msg/JointState"), (odom_raw, "nav_msgs/msg/Odometry")):
            msgs = [TYPESTORE.deserialize_cdr(raw, msgtype) for raw in raw_list]
            stamps = [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in msgs]
            assert set(np.diff(stamps).tolist()) == {DT_NS}, msgtype  # 50 Hz in simulated time, none lost
            assert 0.8 * 50 * elapsed <= len(msgs) <= 1.2 * 50 * elapsed + 2, (msgtype, len(msgs), elapsed)
            for raw, msg in zip(raw_list[:5], msgs[:5], strict=True):  # the wire bytes are rosbags' CDR
                assert raw == _pad4(bytes(TYPESTORE.serialize_cdr(msg, msgtype)))
        js = TYPESTORE.deserialize_cdr(js_raw[-1], "sensor_msgs/msg/JointState")
        assert js.name == list(JOINT_NAMES) and len(js.position) == len(js.velocity) == len(js.effort) == 12
        decoded = dds_type("sensor_msgs/msg/JointState").deserialize(js_raw[-1])
        assert decoded.name == js.name and decoded.position == js.position.tolist()
        sent_after = stamps[-1]

        # A velocity command: the controller side reports it in force on /cmd_vel_in_force.
        assert _wait(lambda: cmd_writer.matched > 0, timeout=10.0), "the bridge does not subscribe to /cmd_vel"
        twist = TYPESTORE.types["geometry_msgs/msg/Twist"]
        vector3 = TYPESTORE.types["geometry_msgs/msg/Vector3"]
        msg = twist(linear=vector3(x=0.3, y=0.0, z=0.0), angular=vector3(x=0.0, y=0.0, z=0.2))
        data = _pad4(bytes(TYPESTORE.serialize_cdr(msg, "geometry_msgs/msg/Twist")))
        got: list = []

        def command_back() -> bool:
            cmd_writer.write(data)
            got.extend(in_force.take_messages())
            return bool(got)

        assert _wait(command_back, timeout=5.0, poll=0.1), "no /cmd_vel_in_force"
        m = got[0]
        assert (m.twist.linear.x, m.twist.linear.y, m.twist.angular.z) == (0.3, 0.0, 0.2)
        assert m.header.frame_id == "trunk"
        assert m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec > sent_after

        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0, out
        assert "done: 300 ticks, 6.00 s simulated" in out, out
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        node.close()


# ---------------------------------------------------------------------------------------------- --bag DIR of the tools
#: The topics of a bag recorded without a velocity command.
NO_COMMAND_TOPICS = {t.name for t in topics.BAG_TOPICS if not t.needs_command}
#: Topics whose messages carry a header stamp (``/tf``: each transform's).
_HEADER = {"/joint_states", "/joint_targets", "/imu", "/odom", "/foot_contacts", "/cmd_vel_in_force"}


def _load_tool(relative: str, name: str):
    return load_script(relative)


def _read_bag(path) -> dict[str, list]:
    """Every message of a bag by topic: (bag time [ns], message), in the bag's order."""
    messages: dict[str, list] = {}
    with Reader(path) as reader:
        for conn, bag_time, raw in reader.messages():
            messages.setdefault(conn.topic, []).append((bag_time, TYPESTORE.deserialize_cdr(raw, conn.msgtype)))
    return messages


def _stamp(t) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


def _message_stamps(topic: str, messages: list) -> list[int]:
    """The stamps inside the messages of ``topic`` (``/cmd_vel`` has none: its bag times)."""
    if topic == "/clock":
        return [_stamp(m.clock) for _, m in messages]
    if topic == "/tf":
        return [_stamp(m.transforms[0].header.stamp) for _, m in messages]
    if topic in _HEADER:
        return [_stamp(m.header.stamp) for _, m in messages]
    return [t for t, _ in messages]


def _assert_bag_at(path, stamps: list[int], topic_names=NO_COMMAND_TOPICS) -> dict[str, list]:
    """The bag at ``path`` holds exactly ``topic_names``, each with one message per stamp of
    ``stamps`` [ns] (simulated time, 50 Hz), bag times and message stamps both equal to them."""
    messages = _read_bag(path)
    assert set(messages) == set(topic_names), path
    assert all(b - a == DT_NS for a, b in itertools.pairwise(stamps))  # the expectation itself: 50 Hz
    for name, ms in messages.items():
        assert [t for t, _ in ms] == stamps, (path, name)
        assert _message_stamps(name, ms) == stamps, (path, name)
    js = messages["/joint_states"][-1][1]
    assert js.name == list(JOINT_NAMES) and len(js.position) == 12
    return messages


def _first_step(seed: int = 1000) -> tuple[float, np.ndarray]:
    """Simulated time right after a reset of the baseline on flat ground (the settling) [s], and
    the trunk position [m] after its first step, from reset seed ``seed`` (a perturbed start)."""
    env = make_env(EnvConfig().for_trials(1.0, world="flat"))
    env.reset(seed=seed, options={"randomize": True})
    t0 = env.sim.time
    env.step(zero_policy(env)(None))
    p = env.sim.read().body_pos.copy()
    env.close()
    return t0, p


def _tick_stamps(t_end: float, n: int) -> list[int]:
    """``n`` stamps 20 ms apart, the last at ``t_end`` [s]."""
    last = round(t_end * 1e9)
    return [last - (n - 1 - i) * DT_NS for i in range(n)]


def test_trial_bags_record_each_trial_with_the_environments_command(tmp_path):
    """One bag per trial name, and in an environment with commands /cmd_vel and
    /cmd_vel_in_force hold the command of every step (as sampled and resampled by the environment)."""
    from quadctl.envs.command_walk import CommandWalkEnv

    env = make_env(CommandWalkEnv.default_config.for_trials(0.5, world="flat"))
    commands: dict[str, list] = {}
    times: dict[str, list] = {}

    def on_step(e, trial):
        name = f"trial_{trial}"
        bags.on_step(e, name)
        commands.setdefault(name, []).append(tuple(e.commands.command))
        times.setdefault(name, []).append(round(e.sim.time * 1e9))

    with TrialBags(tmp_path / "bags", ["trial_0", "trial_1"]) as bags:
        run_trials(env, zero_policy(env), trial_specs(None, 2, 7), 0.5, on_step)
    env.close()
    assert bags.written == [tmp_path / "bags" / "trial_0", tmp_path / "bags" / "trial_1"]
    for name in ("trial_0", "trial_1"):
        assert len(times[name]) == 25
        messages = _assert_bag_at(tmp_path / "bags" / name, times[name], {t.name for t in topics.BAG_TOPICS})
        assert [(m.linear.x, m.linear.y, m.angular.z) for _, m in messages["/cmd_vel"]] == commands[name]
        assert [m.twist for _, m in messages["/cmd_vel_in_force"]] == [m for _, m in messages["/cmd_vel"]]
    assert commands["trial_0"][0] != commands["trial_1"][0]  # drawn per reset seed


def test_trial_bags_refuse_existing_bags_and_bad_names_before_recording(tmp_path):
    (tmp_path / "old").mkdir()
    with pytest.raises(RecordingError, match="exists already"):
        TrialBags(tmp_path, ["new", "old"])
    bags = TrialBags(tmp_path / "b")
    with pytest.raises(RecordingError, match="one path component"):
        bags.recorder("x/y")
    with pytest.raises(UnknownNameError, match="storage"):
        TrialBags(tmp_path / "c", storage="rosbag1")
    assert not (tmp_path / "b").exists() and not (tmp_path / "c").exists()


def test_evaluate_bag_records_the_first_trial_of_every_row(tmp_path):
    """``training/evaluate.py --bag DIR``: one bag per row, of its first trial only, 50 Hz in
    simulated time from the end of the reset's settling; the rows' results as without --bag."""
    evaluate = _load_tool("training/evaluate.py", "evaluate_bag")
    shipped = all((REPO_ROOT / "policies" / p / "policy" / "manifest.json").is_file() for p in SHIPPED)
    common = ["--trials", "2", "--seconds", "1", "--plot", str(tmp_path / "xt.png")]
    if not shipped:
        common += ["--model", "none", "--residual-model", "none"]
    assert evaluate.main([*common, "--json", str(tmp_path / "bag.json"), "--bag", str(tmp_path / "bags")]) == 0
    assert evaluate.main([*common, "--json", str(tmp_path / "plain.json")]) == 0
    with_bags = json.loads((tmp_path / "bag.json").read_text())
    assert with_bags == json.loads((tmp_path / "plain.json").read_text())

    names = ["0_baseline_flat", "1_baseline_rough_l4_held_out"]
    if shipped:
        names += ["2_adaptive_rl_rough_l4_held_out", "3_adaptive_rl_flat", "4_residual_rl_rough_l4_held_out"]
    assert sorted(p.name for p in (tmp_path / "bags").iterdir()) == names
    t0, p_first = _first_step(1000)
    for name, trials in zip(names, with_bags["trials_detail"].values(), strict=True):
        first = trials[0]
        assert not first["fell"] and abs(first["duration"] - 1.0) < 1e-9
        stamps = [round((t0 + 0.02 * (i + 1)) * 1e9) for i in range(50)]
        assert stamps[-1] == round((t0 + first["duration"]) * 1e9)
        messages = _assert_bag_at(tmp_path / "bags" / name, stamps)  # one trial, not two one after the other
        if name == "0_baseline_flat":  # the first trial's start (reset seed 1000), not the second's
            p = messages["/odom"][0][1].pose.pose.position
            assert [p.x, p.y, p.z] == p_first.tolist()
            assert not np.array_equal(p_first, _first_step(1001)[1])

    # An existing bag is refused before any trial runs; --bag with --ray is refused at the door.
    assert evaluate.main([*common, "--json", str(tmp_path / "again.json"), "--bag", str(tmp_path / "bags")]) == 2
    assert not (tmp_path / "again.json").exists()
    assert evaluate.main([*common, "--bag", str(tmp_path / "b2"), "--ray"]) == 2


def test_deploy_runner_bag_records_every_tick_of_the_runner(tmp_path):
    """``examples/deploy_runner.py --bag DIR``: the runner's trial at every controller tick, and
    evaluate.py's same trial beside it, on the same simulated-time stamps."""
    pytest.importorskip("onnxruntime")
    if not (REPO_ROOT / "policies" / "adaptive_gait" / "policy" / "policy.onnx").is_file():
        pytest.skip("no shipped ONNX policy")
    runner = _load_tool("examples/deploy_runner.py", "deploy_runner_bag")
    out = tmp_path / "result.json"
    assert runner.main(["--seconds", "1", "--bag", str(tmp_path / "bags"), "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    bags = [tmp_path / "bags" / "runner_000", tmp_path / "bags" / "evaluate_000"]
    assert result["bags"] == [str(p) for p in bags]
    assert not result["runner"]["fell"] and result["runner"]["time"] == result["evaluate"]["time"]
    stamps = _tick_stamps(result["runner"]["time"], 50)
    assert stamps[0] == round((_first_step()[0] + 0.02) * 1e9)
    by_runner = _assert_bag_at(bags[0], stamps)
    by_env = _assert_bag_at(bags[1], stamps)
    # The runner's joint targets are those the environment commands, to the ONNX/torch difference.
    targets = [np.array(m.position) for _, m in by_runner["/joint_targets"]]
    env_targets = [np.array(m.position) for _, m in by_env["/joint_targets"]]
    assert max(np.abs(a - b).max() for a, b in zip(targets, env_targets, strict=True)) < 1e-4
    assert max(np.abs(a - targets[0]).max() for a in targets) > 0.1  # they move: a walk, not a stand


def test_walk_baseline_bag_records_every_trial(tmp_path, capsys):
    """``examples/walk_baseline.py --bag DIR``: a bag per terrain and trial, 50 Hz in simulated time."""
    walk = _load_tool("examples/walk_baseline.py", "walk_baseline_bag")
    assert walk.main(["--seconds", "1", "--trials", "1", "--bag", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    stamps = [round((_first_step(0)[0] + 0.02 * (i + 1)) * 1e9) for i in range(50)]
    for name in ("flat_000", "rough_000"):
        _assert_bag_at(tmp_path / name, stamps)
        assert f"wrote bag {tmp_path / name}\n" in out


@pytest.mark.parametrize(
    ("tool", "args"),
    [
        ("training/evaluate.py", ["--model", "none", "--residual-model", "none"]),
        ("examples/deploy_runner.py", ["--no-compare"]),
    ],
)
def test_bag_without_rosbags_is_one_typed_line(tmp_path, tool, args):
    """Without the ros2 extra, ``--bag`` stops the tool before any trial with one line naming the
    option and the install command (a Ros2DependencyError), exit status 2."""
    path = str(REPO_ROOT / tool)
    argv = [path, *args, "--seconds", "1", "--json", str(tmp_path / "out.json"), "--bag", str(tmp_path / "bags")]
    code = (
        "import runpy, sys\n"
        "sys.modules['rosbags'] = None\n"
        f"sys.argv = {argv!r}\n"
        f"runpy.run_path({path!r}, run_name='__main__')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    name = tool.split("/")[1]
    assert done.stderr.splitlines() == [
        f"{name}: error: --bag needs the 'rosbags' package, which is not installed: pip install quadctl[ros2] "
        "(run with --debug for the traceback)"
    ]
    assert not (tmp_path / "bags").exists() and not (tmp_path / "out.json").exists()


def test_bag_of_another_robot_reads_its_own_mujoco_names(tmp_path):
    """A Go1 bag: the state is read through the robot's MuJoCo names (robot.mj), so joint states,
    targets, efforts and foot contact forces are the Go1's own, in role order."""
    from quadctl.robots import RobotDataMissingError
    from quadctl.worlds import world_for_robot

    try:
        go1 = load_robot("go1")
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")
    sim = make_simulation(world_for_robot("flat", go1), go1)
    driver = BaselineDriver(go1)
    driver.reset(sim)
    m = sim.model
    act = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in go1.mj.joints]
    touch = [m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n)] for n in go1.mj.foot_touch_sensors]
    expected = []  # (reading, q_target, actuator forces [N m], touch forces [N]) per tick
    path = tmp_path / "go1"
    with BagRecorder(path) as bag:
        for _ in range(20):
            reading, q_target = _tick(sim, driver)
            bag.record(sim, reading, q_target)
            expected.append((reading, q_target.copy(), sim.data.actuator_force[act].copy(), sim.data.sensordata[touch]))
            sim.step()
    with Reader(path) as reader:
        messages: dict[str, list] = {t.name: [] for t in topics.BAG_TOPICS}
        for conn, _, raw in reader.messages():
            messages[conn.topic].append(TYPESTORE.deserialize_cdr(raw, conn.msgtype))
    assert len(messages["/joint_states"]) == 20
    for js, jt, fc, (reading, q_target, tau, force) in zip(
        messages["/joint_states"], messages["/joint_targets"], messages["/foot_contacts"], expected, strict=True
    ):
        np.testing.assert_array_equal(js.position, reading.q)
        np.testing.assert_array_equal(js.effort, tau)
        np.testing.assert_array_equal(jt.position, q_target)
        np.testing.assert_array_equal(fc.effort, force)
        np.testing.assert_array_equal(fc.position, reading.foot_contact)
    assert max(float(fc.effort.max()) for fc in messages["/foot_contacts"]) > 10.0  # it stands on them [N]


def test_a_bag_whose_first_record_fails_leaves_no_directory(tmp_path, walking):
    sim, _ = walking
    bag = BagRecorder(tmp_path / "b")
    with pytest.raises(ActionError):
        bag.record(sim, q_target=np.zeros(3))
    bag.close()
    assert not (tmp_path / "b").exists()
    assert not bag.started
    with TrialBags(tmp_path / "bags", ["t"]) as bags:
        with pytest.raises(ActionError):
            bags.recorder("t").record(sim, q_target=np.zeros(3))
    assert bags.written == [] and not (tmp_path / "bags").exists()
    with TrialBags(tmp_path / "bags", ["t"]) as bags:  # the names are free: a second try records
        bags.recorder("t").record(sim)
    assert bags.written == [tmp_path / "bags" / "t"]
    with Reader(tmp_path / "bags" / "t") as reader:
        assert reader.message_count == 7
