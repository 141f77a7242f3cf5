"""Standard ROS 2 messages built from the robot's state, with rosbags' type store.

The message definitions are those of the ROS 2 Jazzy store that rosbags ships
(``rosbags.typesys.Stores.ROS2_JAZZY``): every type name, field and serialisation below is
rosbags', so a bag or a DDS sample made from them is what a ROS 2 Jazzy node reads.

Two steps, so each can be tested alone:

1. :class:`StateReader` gathers, once per controller tick, every number the messages carry into a
   :class:`RobotState` (one float64 vector; the named fields are views of it), doing all frame
   conversions there: MuJoCo's [w, x, y, z] quaternions become ROS's [x, y, z, w], the trunk's
   world velocity becomes its body-frame twist, the feet become poses in the trunk frame. It does
   so in two halves a publisher thread can split: a :class:`StateSnapshot` copied from the
   simulation, then the conversions from that copy alone.
2. The builders in :data:`BUILDERS` (one per topic of :mod:`quadctl.ros2.topics`) put those
   numbers, unchanged, into rosbags message objects. They copy and never compute, which is what
   lets :mod:`quadctl.ros2.cdr` compile them into a fast encoder.

Stamps are simulated time (``data.time``) as ``builtin_interfaces/msg/Time``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import mujoco
import numpy as np

from quadctl.errors import ActionError, ModelStructureError
from quadctl.robot import FOOT_FRAMES, JOINT_NAMES, LEG_NAMES
from quadctl.ros2 import topics
from quadctl.ros2.errors import Ros2DependencyError, StaleReadingError
from quadctl.ros2.topics import FRAME_ODOM, FRAME_TRUNK, stamp_ns
from quadctl.sim import PACKED_SIZE, SensorReading, Simulation

try:
    from rosbags.typesys import Stores, get_typestore
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise Ros2DependencyError("rosbags", "quadctl.ros2.messages") from exc

#: The rosbags type store whose definitions every message and DDS type follows.
STORE = Stores.ROS2_JAZZY
TYPESTORE = get_typestore(STORE)

_Time = TYPESTORE.types["builtin_interfaces/msg/Time"]
_Header = TYPESTORE.types["std_msgs/msg/Header"]
_Vector3 = TYPESTORE.types["geometry_msgs/msg/Vector3"]
_Point = TYPESTORE.types["geometry_msgs/msg/Point"]
_Quaternion = TYPESTORE.types["geometry_msgs/msg/Quaternion"]
_Pose = TYPESTORE.types["geometry_msgs/msg/Pose"]
_PoseWithCovariance = TYPESTORE.types["geometry_msgs/msg/PoseWithCovariance"]
_Twist = TYPESTORE.types["geometry_msgs/msg/Twist"]
_TwistWithCovariance = TYPESTORE.types["geometry_msgs/msg/TwistWithCovariance"]
_TwistStamped = TYPESTORE.types["geometry_msgs/msg/TwistStamped"]
_Transform = TYPESTORE.types["geometry_msgs/msg/Transform"]
_TransformStamped = TYPESTORE.types["geometry_msgs/msg/TransformStamped"]
_JointState = TYPESTORE.types["sensor_msgs/msg/JointState"]
_Imu = TYPESTORE.types["sensor_msgs/msg/Imu"]
_Odometry = TYPESTORE.types["nav_msgs/msg/Odometry"]
_TFMessage = TYPESTORE.types["tf2_msgs/msg/TFMessage"]
_Clock = TYPESTORE.types["rosgraph_msgs/msg/Clock"]

#: Covariance of a field a message does not provide (REP 145): -1 in element 0.
_NOT_PROVIDED_3X3 = np.array([-1.0, 0, 0, 0, 0, 0, 0, 0, 0])
_EMPTY = np.zeros(0)


class VelocityCommand(NamedTuple):
    """A body-frame velocity command, as ``geometry_msgs/Twist`` on ``/cmd_vel`` carries it (REP 103:
    x forward, y left, z up).

    Attributes:
        vx: forward speed [m/s]. vy: leftward speed [m/s]. yaw_rate: turn rate about z [rad/s].
    """

    vx: float
    vy: float
    yaw_rate: float


def as_command(value: VelocityCommand | tuple[float, float, float] | None) -> VelocityCommand | None:
    """``value`` as a :class:`VelocityCommand` (None stays None).

    Raises:
        ActionError: ``value`` is not three finite numbers.
    """
    if value is None or isinstance(value, VelocityCommand):
        return value
    try:
        vx, vy, yaw_rate = (float(c) for c in value)
    except (TypeError, ValueError) as exc:
        raise ActionError(f"a velocity command is three numbers (vx, vy, yaw_rate); got {value!r}") from exc
    if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(yaw_rate)):
        raise ActionError(f"a velocity command must be finite; got {value!r}")
    return VelocityCommand(vx, vy, yaw_rate)


# Layout of RobotState.values: (field, size), in order.
_LAYOUT: tuple[tuple[str, int], ...] = (
    ("p_trunk_in_odom", 3),
    ("quat_trunk_in_odom", 4),
    ("v_trunk_in_trunk", 3),
    ("w_trunk_in_trunk", 3),
    ("q", 12),
    ("dq", 12),
    ("tau", 12),
    ("q_target", 12),
    ("p_foot_in_trunk", 12),
    ("quat_foot_in_trunk", 16),
    ("contact", 4),
    ("contact_force", 4),
    ("command", 3),
)
_SLICES: dict[str, slice] = {}
_offset = 0
for _name, _size in _LAYOUT:
    _SLICES[_name] = slice(_offset, _offset + _size)
    _offset += _size
#: Length of RobotState.values.
STATE_SIZE = _offset


class RobotState(NamedTuple):
    """Every number the ROS messages of one instant carry.

    Attributes:
        stamp_ns: simulated time [ns].
        command: the velocity command in force, or None.
        values: (STATE_SIZE,) float64; the properties below are views of it:

    ========================= ======= ==============================================================
    property                  shape   content
    ========================= ======= ==============================================================
    ``p_trunk_in_odom``       (3,)    trunk position in ``odom`` (= world) [m]
    ``quat_trunk_in_odom``    (4,)    trunk orientation in ``odom``, [x, y, z, w]
    ``v_trunk_in_trunk``      (3,)    trunk linear velocity in the trunk frame [m/s]
    ``w_trunk_in_trunk``      (3,)    trunk angular velocity in the trunk frame [rad/s]
    ``q``, ``dq``             (12,)   joint positions [rad], velocities [rad/s] (``JOINT_NAMES``)
    ``tau``                   (12,)   actuator forces [N m]
    ``q_target``              (12,)   position-servo targets [rad]
    ``p_foot_in_trunk``       (4, 3)  foot positions in the trunk frame [m] (``LEG_NAMES``)
    ``quat_foot_in_trunk``    (4, 4)  foot-frame orientations in the trunk frame, [x, y, z, w]
    ``contact``               (4,)    1.0 where the foot is in contact, else 0.0
    ``contact_force``         (4,)    normal force of each foot's touch sensor [N]
    ``command_values``        (3,)    vx [m/s], vy [m/s], yaw rate [rad/s]; zeros without command
    ========================= ======= ==============================================================
    """

    stamp_ns: int
    command: VelocityCommand | None
    values: np.ndarray

    @property
    def stamp(self) -> tuple[int, int]:
        """(sec, nanosec) of ``builtin_interfaces/Time``."""
        sec, nanosec = divmod(self.stamp_ns, 1_000_000_000)
        return sec, nanosec

    def _field(self, name: str) -> np.ndarray:
        return self.values[_SLICES[name]]

    p_trunk_in_odom = property(lambda self: self._field("p_trunk_in_odom"))
    quat_trunk_in_odom = property(lambda self: self._field("quat_trunk_in_odom"))
    v_trunk_in_trunk = property(lambda self: self._field("v_trunk_in_trunk"))
    w_trunk_in_trunk = property(lambda self: self._field("w_trunk_in_trunk"))
    q = property(lambda self: self._field("q"))
    dq = property(lambda self: self._field("dq"))
    tau = property(lambda self: self._field("tau"))
    q_target = property(lambda self: self._field("q_target"))
    p_foot_in_trunk = property(lambda self: self._field("p_foot_in_trunk").reshape(4, 3))
    quat_foot_in_trunk = property(lambda self: self._field("quat_foot_in_trunk").reshape(4, 4))
    contact = property(lambda self: self._field("contact"))
    contact_force = property(lambda self: self._field("contact_force"))
    command_values = property(lambda self: self._field("command"))


def state_from_values(stamp: int, values: np.ndarray, command: VelocityCommand | None = None) -> RobotState:
    """A :class:`RobotState` from a (STATE_SIZE,) vector (for tests and replay)."""
    v = np.array(values, dtype=float)
    if v.shape != (STATE_SIZE,):
        raise ActionError(f"RobotState values must have shape ({STATE_SIZE},); got {v.shape}")
    if command is not None:
        v[_SLICES["command"]] = command
    return RobotState(int(stamp), command, v)


def _id(model: mujoco.MjModel, objtype: mujoco.mjtObj, name: str) -> int:
    idx = mujoco.mj_name2id(model, objtype, name)
    if idx < 0:
        raise ModelStructureError(f"world has no {objtype.name[6:].lower()} named {name!r}")
    return idx


def _conj_left_rows() -> np.ndarray:
    """(4, 16) C such that, for [w, x, y, z] quaternions p and q (rows), ``q @ (p @ C).reshape(4, 4)``
    is ``conj(p) * q`` in [x, y, z, w] order."""
    c = np.zeros((4, 4, 4))
    for k in range(4):
        w, x, y, z = np.eye(4)[k] * [1.0, -1.0, -1.0, -1.0]  # conj of the k-th basis quaternion
        left = np.array([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])  # conj(p) * q = left @ q
        c[k] = left.T[:, [1, 2, 3, 0]]
    return c.reshape(4, 16)


_CONJ_LEFT_ROWS = _conj_left_rows()

#: Layout of SensorReading.packed (quadctl.sim): (field, size), in order.
_PACKED_LAYOUT = (
    ("body_pos", 3),
    ("body_quat", 4),
    ("body_linvel", 3),
    ("body_angvel", 3),
    ("q", 12),
    ("dq", 12),
    ("foot_pos", 12),
    ("foot_vel", 12),
    ("foot_contact", 4),
)
_PACKED = {}
_offset = 0
for _name, _size in _PACKED_LAYOUT:
    _PACKED[_name] = np.arange(_offset, _offset + _size)
    _offset += _size
if _offset != PACKED_SIZE:  # pragma: no cover - a change of quadctl.sim's layout
    raise ModelStructureError(f"SensorReading.packed has {PACKED_SIZE} values; this module expects {_offset}")


def _span(name: str) -> np.ndarray:
    return np.arange(_SLICES[name].start, _SLICES[name].stop)


class StateSnapshot(NamedTuple):
    """The simulation's numbers at one instant that a :class:`RobotState` is computed from, copied
    out of MuJoCo's live arrays so the simulation may step on while another thread computes
    (:meth:`StateReader.snapshot`, then :meth:`StateReader.state`).

    Attributes:
        time: simulated time [s].
        packed: (PACKED_SIZE,) the sensor reading's ``packed`` values (held, not copied:
            ``Simulation.read`` makes a new array for every reading).
        raw: float64 copies of MuJoCo's arrays, whole (a few hundred values; one copy each is
            cheaper than picking from them): the joint targets [rad] (12, ``JOINT_NAMES``), then
            ``data.actuator_force`` [N m], ``data.sensordata``, the trunk's ``data.xmat`` (body to
            world, row-major) and ``data.xquat`` ([w, x, y, z], every body). Only the reader
            that made it knows where each value is.
        command: the velocity command in force, or None.
    """

    time: float
    packed: np.ndarray
    raw: np.ndarray
    command: VelocityCommand | None


class StateReader:
    """Reads the :class:`RobotState` of one simulation, once per controller tick.

    :meth:`read` does it in one call; :meth:`snapshot` (a copy of the simulation's numbers, a few
    microseconds) and :meth:`state` (the frame conversions, from the copy alone) split it for a
    publisher that computes on another thread. Both give bitwise the same state.

    Args:
        sim: the simulation. Its robot's MuJoCo names (``sim.robot.mj``) give the actuators, foot
            sites and foot touch sensors read, in role order; the messages name the joints, legs
            and foot frames with quadctl's role names (``JOINT_NAMES``, ``LEG_NAMES``,
            ``FOOT_FRAMES``) whatever the robot.

    Raises:
        ModelStructureError: the world lacks one of those names.
    """

    def __init__(self, sim: Simulation) -> None:
        m, d = sim.model, sim.data
        names = sim.robot.mj
        self.sim = sim
        self._act = np.array([_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names.joints])
        sites = [_id(m, mujoco.mjtObj.mjOBJ_SITE, f) for f in names.foot_sites]
        touch = [_id(m, mujoco.mjtObj.mjOBJ_SENSOR, n) for n in names.foot_touch_sensors]
        trunk = sim.trunk_id
        foot_bodies = np.array([m.site_bodyid[i] for i in sites])
        # Orientation of each foot site in its body, as the right factor of q_body * q_site
        # (identity in models/robot.xml, where the product is skipped).
        site_quat = np.array([m.site_quat[i] for i in sites])
        self._site_right = None
        if not np.allclose(site_quat, [1.0, 0.0, 0.0, 0.0]):
            self._site_right = np.array(
                [[[w, -x, -y, -z], [x, w, z, -y], [y, -z, w, x], [z, y, -x, w]] for w, x, y, z in site_quat]
            )
        # Live views of MuJoCo's arrays (an attribute access costs as much as the gather itself),
        # copied whole into StateSnapshot.raw in this order, after the 12 joint targets.
        self._data = d
        self._ctrl = d.ctrl
        self._live = (d.actuator_force, d.sensordata, d.xmat[trunk], d.xquat.reshape(-1))
        force_at, sensor_at = 12, 12 + m.nu
        xmat_at = sensor_at + m.nsensordata
        xquat_at = xmat_at + 9
        self._r_q_target = slice(0, 12)
        self._r_tau = force_at + self._act
        self._r_force = sensor_at + np.array([m.sensor_adr[i] for i in touch])
        self._r_xmat = slice(xmat_at, xmat_at + 9)
        self._r_quat_trunk = xquat_at + 4 * trunk + np.arange(4)
        self._r_quat_feet = (xquat_at + 4 * foot_bodies[:, None] + np.arange(4)).ravel()
        # What is copied from SensorReading.packed, in one gather (the quaternion reordered to
        # [x, y, z, w]).
        quat = _PACKED["body_quat"]
        self._dst = np.concatenate([_span(n) for n in ("p_trunk_in_odom", "quat_trunk_in_odom", "w_trunk_in_trunk")])
        self._dst = np.concatenate([self._dst, _span("q"), _span("dq"), _span("contact")])
        self._src = np.concatenate(
            [_PACKED["body_pos"], quat[[1, 2, 3, 0]], _PACKED["body_angvel"], _PACKED["q"], _PACKED["dq"]]
        )
        self._src = np.concatenate([self._src, _PACKED["foot_contact"]])
        # Rows rotated into the trunk frame: trunk linear velocity, foot positions, trunk position.
        self._rows = np.concatenate([_PACKED["body_linvel"], _PACKED["foot_pos"], _PACKED["body_pos"]])
        s = _SLICES
        self._s_tau, self._s_q_target, self._s_force = s["tau"], s["q_target"], s["contact_force"]
        self._s_vel, self._s_feet, self._s_foot_quat = (
            s["v_trunk_in_trunk"],
            s["p_foot_in_trunk"],
            s["quat_foot_in_trunk"],
        )
        self._s_command = s["command"]

    def snapshot(
        self,
        reading: SensorReading | None = None,
        q_target: np.ndarray | None = None,
        command: VelocityCommand | None = None,
    ) -> StateSnapshot:
        """A copy of the simulation's numbers now, from which :meth:`state` computes the state.

        Args:
            reading: the simulation's sensors at its current state (``sim.read()`` when None).
            q_target: (12,) joint targets [rad]; the actuators' ``data.ctrl`` when None.
            command: the velocity command in force, if any.

        Raises:
            StaleReadingError: ``reading`` is not of the simulation's current time.
            ActionError: ``q_target`` is not of shape (12,).
        """
        if reading is None:
            reading = self.sim.read()
        elif reading.time != self._data.time:
            raise StaleReadingError(reading.time, float(self._data.time))
        if q_target is None:
            qt = self._ctrl[self._act]
        else:
            qt = np.asarray(q_target, dtype=float)
            if qt.shape != (12,):
                raise ActionError(f"q_target must have shape (12,); got {qt.shape}")
        return StateSnapshot(reading.time, reading.packed, np.concatenate((qt, *self._live)), command)

    def state(self, snapshot: StateSnapshot) -> RobotState:
        """The :class:`RobotState` of a :meth:`snapshot` (touches nothing of the simulation)."""
        packed, raw, command = snapshot.packed, snapshot.raw, snapshot.command
        v = np.empty(STATE_SIZE)
        v[self._dst] = packed[self._src]
        v[self._s_tau] = raw[self._r_tau]
        v[self._s_q_target] = raw[self._r_q_target]
        v[self._s_force] = raw[self._r_force]
        # Trunk velocity and foot positions into the trunk frame: world rows times R (body to world).
        rows = packed[self._rows].reshape(6, 3) @ raw[self._r_xmat].reshape(3, 3)
        v[self._s_vel] = rows[0]
        v[self._s_feet] = (rows[1:5] - rows[5]).ravel()
        # Foot orientations in the trunk frame, conj(q_trunk) * q_foot as [x, y, z, w].
        q_feet = raw[self._r_quat_feet].reshape(4, 4)
        if self._site_right is not None:
            q_feet = np.einsum("nij,nj->ni", self._site_right, q_feet)
        v[self._s_foot_quat] = (q_feet @ (raw[self._r_quat_trunk] @ _CONJ_LEFT_ROWS).reshape(4, 4)).ravel()
        v[self._s_command] = command if command is not None else 0.0
        return RobotState(stamp_ns(snapshot.time), command, v)

    def read(
        self,
        reading: SensorReading | None = None,
        q_target: np.ndarray | None = None,
        command: VelocityCommand | None = None,
    ) -> RobotState:
        """The state now: :meth:`state` of :meth:`snapshot` (same arguments, same errors)."""
        return self.state(self.snapshot(reading, q_target, command))


# Builders: RobotState -> rosbags message. They copy values and never compute (see the module doc).


def _time(s: RobotState) -> Any:
    sec, nanosec = s.stamp
    return _Time(sec=sec, nanosec=nanosec)


def _header(s: RobotState, frame_id: str) -> Any:
    return _Header(stamp=_time(s), frame_id=frame_id)


def _vector3(a: np.ndarray) -> Any:
    return _Vector3(x=float(a[0]), y=float(a[1]), z=float(a[2]))


def _quaternion(a: np.ndarray) -> Any:
    return _Quaternion(x=float(a[0]), y=float(a[1]), z=float(a[2]), w=float(a[3]))


def _command_twist(s: RobotState) -> Any:
    c = s.command_values
    return _Twist(
        linear=_Vector3(x=float(c[0]), y=float(c[1]), z=0.0),
        angular=_Vector3(x=0.0, y=0.0, z=float(c[2])),
    )


def clock(s: RobotState) -> Any:
    """``rosgraph_msgs/Clock``: the simulated time."""
    return _Clock(clock=_time(s))


def joint_states(s: RobotState) -> Any:
    """``sensor_msgs/JointState``: positions [rad], velocities [rad/s], actuator efforts [N m]."""
    return _JointState(
        header=_header(s, ""),
        name=list(JOINT_NAMES),
        position=s.q.copy(),
        velocity=s.dq.copy(),
        effort=s.tau.copy(),
    )


def joint_targets(s: RobotState) -> Any:
    """``sensor_msgs/JointState``: the position-servo targets [rad], positions only."""
    return _JointState(
        header=_header(s, ""), name=list(JOINT_NAMES), position=s.q_target.copy(), velocity=_EMPTY, effort=_EMPTY
    )


def imu(s: RobotState) -> Any:
    """``sensor_msgs/Imu`` in frame ``trunk``: orientation in ``odom``, body angular velocity [rad/s].

    The robot model has no accelerometer, so linear acceleration is not provided: zeros with -1 in
    element 0 of its covariance (REP 145). The other covariances are zero: the values are the
    simulation's exact state.
    """
    return _Imu(
        header=_header(s, FRAME_TRUNK),
        orientation=_quaternion(s.quat_trunk_in_odom),
        orientation_covariance=np.zeros(9),
        angular_velocity=_vector3(s.w_trunk_in_trunk),
        angular_velocity_covariance=np.zeros(9),
        linear_acceleration=_Vector3(x=0.0, y=0.0, z=0.0),
        linear_acceleration_covariance=_NOT_PROVIDED_3X3.copy(),
    )


def odometry(s: RobotState) -> Any:
    """``nav_msgs/Odometry`` ``odom`` -> ``trunk`` (REP 105): pose in ``odom`` [m], twist in ``trunk``.

    Covariances are zero: ground truth from the simulation.
    """
    return _Odometry(
        header=_header(s, FRAME_ODOM),
        child_frame_id=FRAME_TRUNK,
        pose=_PoseWithCovariance(
            pose=_Pose(
                position=_Point(
                    x=float(s.p_trunk_in_odom[0]), y=float(s.p_trunk_in_odom[1]), z=float(s.p_trunk_in_odom[2])
                ),
                orientation=_quaternion(s.quat_trunk_in_odom),
            ),
            covariance=np.zeros(36),
        ),
        twist=_TwistWithCovariance(
            twist=_Twist(linear=_vector3(s.v_trunk_in_trunk), angular=_vector3(s.w_trunk_in_trunk)),
            covariance=np.zeros(36),
        ),
    )


def tf(s: RobotState) -> Any:
    """``tf2_msgs/TFMessage``: ``odom`` -> ``trunk``, then ``trunk`` -> ``<leg>_foot`` per leg."""
    transforms = [
        _TransformStamped(
            header=_header(s, FRAME_ODOM),
            child_frame_id=FRAME_TRUNK,
            transform=_Transform(translation=_vector3(s.p_trunk_in_odom), rotation=_quaternion(s.quat_trunk_in_odom)),
        )
    ]
    p, quat = s.p_foot_in_trunk, s.quat_foot_in_trunk
    for i, frame in enumerate(FOOT_FRAMES):
        transforms.append(
            _TransformStamped(
                header=_header(s, FRAME_TRUNK),
                child_frame_id=frame,
                transform=_Transform(translation=_vector3(p[i]), rotation=_quaternion(quat[i])),
            )
        )
    return _TFMessage(transforms=transforms)


def foot_contacts(s: RobotState) -> Any:
    """``sensor_msgs/JointState`` on ``/foot_contacts``: name = leg, position = contact flag (1.0 or
    0.0), effort = normal force [N], velocity empty (see :mod:`quadctl.ros2.topics`)."""
    return _JointState(
        header=_header(s, ""),
        name=list(LEG_NAMES),
        position=s.contact.copy(),
        velocity=_EMPTY,
        effort=s.contact_force.copy(),
    )


def cmd_vel(s: RobotState) -> Any:
    """``geometry_msgs/Twist``: the velocity command (body frame)."""
    return _command_twist(s)


def cmd_vel_in_force(s: RobotState) -> Any:
    """``geometry_msgs/TwistStamped`` in frame ``trunk``: the command in force at the stamp."""
    return _TwistStamped(header=_header(s, FRAME_TRUNK), twist=_command_twist(s))


#: The builder of each topic of :data:`quadctl.ros2.topics.TOPICS`.
BUILDERS: dict[str, Callable[[RobotState], Any]] = {
    topics.CLOCK.name: clock,
    topics.JOINT_STATES.name: joint_states,
    topics.JOINT_TARGETS.name: joint_targets,
    topics.IMU.name: imu,
    topics.ODOM.name: odometry,
    topics.TF.name: tf,
    topics.FOOT_CONTACTS.name: foot_contacts,
    topics.CMD_VEL.name: cmd_vel,
    topics.CMD_VEL_IN_FORCE.name: cmd_vel_in_force,
}


def build(topic: str, state: RobotState) -> Any:
    """The rosbags message of ``topic`` for ``state``."""
    return BUILDERS[topic](state)


def serialize(topic: str, state: RobotState) -> bytes:
    """rosbags' little-endian CDR serialisation of the message of ``topic`` (4-byte header included)."""
    spec = topics.TOPIC_BY_NAME[topic]
    return bytes(TYPESTORE.serialize_cdr(build(topic, state), spec.msgtype, little_endian=True))
