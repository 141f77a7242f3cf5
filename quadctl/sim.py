"""Simulation layer: owns the MuJoCo model and data, runs a controller over physics substeps,
reads the robot's sensors, and detects divergence.

Frames: positions and linear velocities are in the world frame unless a name says
``in_body``; the body angular velocity is the gyro's (body frame).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from quadctl.errors import ActionError, ConfigError, ModelStructureError, SimulationDivergedError
from quadctl.robot import Robot
from quadctl.terrain import Heightfield

#: A foot counts as in contact above this normal force [N].
CONTACT_FORCE_THRESHOLD = 0.5
#: MuJoCo's warnings that end a step with SimulationDivergedError. BADCTRL: a non-finite or
#: huge control, which MuJoCo answers by zeroing every control (the robot would go limp, silently).
_DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)
_DIVERGENCE_INDEX = tuple(int(w) for w in _DIVERGENCE_WARNINGS)
_SENSOR_BIT = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


class SensorReading(NamedTuple):
    """Robot state read from the MJCF sensors.

    Attributes:
        time: simulated time [s].
        body_pos: (3,) trunk position, world [m].
        body_quat: (4,) trunk orientation [w, x, y, z], normalised.
        body_linvel: (3,) trunk linear velocity, world [m/s].
        body_angvel: (3,) trunk angular velocity, body frame (gyro) [rad/s].
        q: (12,) joint positions [rad]. dq: (12,) joint velocities [rad/s].
        foot_pos: (4, 3) foot positions, world [m]. foot_vel: (4, 3) foot velocities, world [m/s].
        foot_contact: (4,) 1.0 where the foot's normal force exceeds the threshold, else 0.0.
        packed: (65,) every field above but ``time``, concatenated in this order; the fields are
            views of it.
    """

    time: float
    body_pos: np.ndarray
    body_quat: np.ndarray
    body_linvel: np.ndarray
    body_angvel: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    foot_pos: np.ndarray
    foot_vel: np.ndarray
    foot_contact: np.ndarray
    packed: np.ndarray


#: Length of SensorReading.packed.
PACKED_SIZE = 65


def sensors_are_stateless(model: mujoco.MjModel) -> bool:
    """True when every sensor of ``model`` is a function of the current state alone: no delay,
    interval or history, no plugin or user sensor (whose callback may keep its own)."""
    user = (int(mujoco.mjtSensor.mjSENS_USER), int(mujoco.mjtSensor.mjSENS_PLUGIN))
    return not (
        model.sensor_delay.any()
        or model.sensor_interval.any()
        or (model.sensor_historyadr >= 0).any()
        or (model.sensor_plugin >= 0).any()
        or np.isin(model.sensor_type, user).any()
    )


def _as_slice(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as the slice it spans when its entries run contiguously upward, else itself."""
    start = int(index[0])
    if np.array_equal(index, np.arange(start, start + len(index))):
        return slice(start, start + len(index))
    return index


def finish_packed(rows: np.ndarray) -> None:
    """Turn (n, 65) rows of :meth:`Simulation.read_raw` into :attr:`SensorReading.packed`'s values,
    in place: each trunk quaternion divided by its norm and each touch force compared with
    :data:`CONTACT_FORCE_THRESHOLD` (1.0 above it, else 0.0), with :meth:`Simulation.read`'s
    arithmetic (the squares summed left to right, then one square root and one division per
    component), so every row carries the bits that ``read`` gives for it."""
    q = rows[:, 3:7]
    norm = np.sqrt(q[:, 0] * q[:, 0] + q[:, 1] * q[:, 1] + q[:, 2] * q[:, 2] + q[:, 3] * q[:, 3])
    q /= norm[:, None]
    touch = rows[:, 61:65]
    np.greater(touch, CONTACT_FORCE_THRESHOLD, out=touch, casting="unsafe")


def rpy_from_quat(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] (ZYX convention) of the quaternion ``w + xi + yj + zk``."""
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(min(1.0, max(-1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def quat_to_rpy(quat: np.ndarray) -> np.ndarray:
    """(3,) roll, pitch, yaw [rad] (ZYX convention) of a [w, x, y, z] quaternion."""
    w, x, y, z = quat.tolist() if isinstance(quat, np.ndarray) else (float(v) for v in quat)
    return np.array(rpy_from_quat(w, x, y, z))


class Simulation:
    """The robot in a compiled world.

    Args:
        model: a world holding the robot's model (:func:`quadctl.worlds.build_world` with the
            robot, or a world file that includes its MJCF).
        robot: the robot: every MuJoCo name read here is the robot's (``robot.mj``), and joint
            vectors are in its role order.
        heightfield: the world's terrain, used to spawn above it; None for flat ground.
        substeps_per_control: physics steps per controller tick.
        reuse_forward: let the first physics step after :meth:`read` reuse that read's forward
            pass (``mj_step2`` instead of ``mj_step``, bitwise the same result, see :meth:`step`);
            False always runs plain ``mj_step``. A public attribute, so it can be switched later.
        skip_inner_sensors: run every physics step of a :meth:`step` call but its last with
            MuJoCo's sensors disabled (``mjDSBL_SENSOR``; 1-3 % of a step on the rough world):
            the state and, after the call, ``data.sensordata`` are bit for bit those of plain
            stepping; only the sensor values of the inner steps, which nothing reads, are not
            computed. Off whatever is asked where a sensor keeps state between steps (a delay,
            an interval, a history, a plugin or a user sensor), whose values skipping would
            change. The model's flag is set and restored within the call, so a model shared by
            simulations stepped in several threads at once needs False (quadctl builds one
            model per simulation). A public attribute.
        meter_work: accumulate the servos' mechanical work over every physics step into
            :attr:`work_abs` and :attr:`work_positive` (see :meth:`step`); the physics steps one
            at a time then, bit for bit as without it, at a few microseconds each. A public
            attribute: the trial loop of :mod:`quadctl.evaluation` switches it on for a trial.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: Robot,
        heightfield: Heightfield | None = None,
        substeps_per_control: int = 5,
        reuse_forward: bool = True,
        skip_inner_sensors: bool = True,
        meter_work: bool = False,
    ) -> None:
        if not (isinstance(substeps_per_control, int) and substeps_per_control >= 1):
            raise ConfigError("Simulation", "substeps_per_control", substeps_per_control, "integer >= 1")
        self.model = model
        self.data = mujoco.MjData(model)
        self.robot = robot
        self.heightfield = heightfield
        self.substeps = substeps_per_control
        self.reuse_forward = bool(reuse_forward)
        self.skip_inner_sensors = bool(skip_inner_sensors) and sensors_are_stateless(model)
        #: Physics steps that reused a read's forward pass (since construction).
        self.forward_reuses = 0
        self.meter_work = bool(meter_work)
        #: With :attr:`meter_work`: the sum over physics steps of ``sum_j |tau_j * qdot_j| * dt``
        #: (what the servos deliver or absorb) and of ``sum_j max(tau_j * qdot_j, 0) * dt`` (what
        #: they deliver) [J], since construction; callers take differences.
        self.work_abs = 0.0
        self.work_positive = 0.0
        names = robot.mj
        self._trunk = self._id(mujoco.mjtObj.mjOBJ_BODY, names.trunk_body)
        self._root_qadr = int(model.jnt_qposadr[model.body_jntadr[self._trunk]])
        self._root_vadr = int(model.jnt_dofadr[model.body_jntadr[self._trunk]])
        jids = [self._id(mujoco.mjtObj.mjOBJ_JOINT, n) for n in names.joints]
        self._qadr = np.array([model.jnt_qposadr[j] for j in jids])
        self._vadr = np.array([model.jnt_dofadr[j] for j in jids])
        self._act = np.array([self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names.joints])
        self._sensor = {}
        body_pos, body_quat, body_linvel, _, body_gyro = names.trunk_sensors
        read = [body_pos, body_quat, body_linvel, body_gyro, *names.joint_pos_sensors, *names.joint_vel_sensors]
        read += [*names.foot_pos_sensors, *names.foot_vel_sensors, *names.foot_touch_sensors]
        for n in read:
            sid = self._id(mujoco.mjtObj.mjOBJ_SENSOR, n)
            self._sensor[n] = (int(model.sensor_adr[sid]), int(model.sensor_dim[sid]))
        self._joint_pos_adr = np.array([self._sensor[n][0] for n in names.joint_pos_sensors])
        self._joint_vel_adr = np.array([self._sensor[n][0] for n in names.joint_vel_sensors])
        self._foot_pos_adr = np.array([self._sensor[n][0] + i for n in names.foot_pos_sensors for i in range(3)])
        self._foot_vel_adr = np.array([self._sensor[n][0] + i for n in names.foot_vel_sensors for i in range(3)])
        self._touch_adr = np.array([self._sensor[n][0] for n in names.foot_touch_sensors])
        # sensordata indices of SensorReading.packed, in its order: one gather per read.
        span = [np.arange(a, a + 3) for a in (self._sensor[body_pos][0],)]
        span.append(np.arange(self._sensor[body_quat][0], self._sensor[body_quat][0] + 4))
        span += [np.arange(self._sensor[n][0], self._sensor[n][0] + 3) for n in (body_linvel, body_gyro)]
        span += [self._joint_pos_adr, self._joint_vel_adr, self._foot_pos_adr, self._foot_vel_adr, self._touch_adr]
        self._packed_adr = np.concatenate(span)
        if self._packed_adr.shape != (PACKED_SIZE,):  # pragma: no cover - fixed by the names above
            raise ModelStructureError(f"sensor layout has {self._packed_adr.size} values; expected {PACKED_SIZE}")
        self._warning_number = self.data.warning.number  # live view of MuJoCo's warning counters
        # Live views and MuJoCo's options, held: each attribute access of the bindings costs about
        # as much as the operation it serves (a step runs these a few times per controller tick).
        self._opt = model.opt
        self._qpos, self._qvel, self._sensordata = self.data.qpos, self.data.qvel, self.data.sensordata
        self._actuator_force = self.data.actuator_force
        # The work meter's buffer (a row of the 12 servo powers per physics step of a call), and
        # its gathers: slices where the indices run contiguously (views, no copy), as they do on
        # the robots quadctl builds.
        self._power = np.empty((max(substeps_per_control, 1), len(self._act)))
        self._power_rows = 0
        self._force_index, self._speed_index = _as_slice(self._act), _as_slice(self._vadr)
        self._foot_sites = [self._id(mujoco.mjtObj.mjOBJ_SITE, f) for f in names.foot_sites]
        self.diverged_reason: str | None = None
        self._stale = True
        # State at the last mj_forward of read(): while qpos and qvel still equal it, the next
        # step may reuse that forward pass's position and velocity stages (see step()).
        self._state_at_forward: bytes | None = None

    def _id(self, objtype: mujoco.mjtObj, name: str) -> int:
        idx = mujoco.mj_name2id(self.model, objtype, name)
        if idx < 0:
            raise ModelStructureError(f"world has no {objtype.name[6:].lower()} named {name!r}")
        return idx

    @property
    def dt_physics(self) -> float:
        """Physics time step [s]."""
        return float(self.model.opt.timestep)

    @property
    def dt_control(self) -> float:
        """Controller period [s]."""
        return self.substeps * self.dt_physics

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def terrain_height(self, x: float, y: float, radius: float = 0.0) -> float:
        """Highest terrain point within ``radius`` of (x, y) [m]; 0 on flat ground."""
        if self.heightfield is None:
            return 0.0
        if radius > 0:
            return self.heightfield.max_height_near(x, y, radius)
        return self.heightfield.height_at(x, y)

    def reset(
        self,
        q_joints: np.ndarray,
        x: float = 0.0,
        y: float = 0.0,
        yaw: float = 0.0,
        body_height: float | None = None,
        clearance: float = 0.01,
    ) -> None:
        """Place the robot at (x, y) with heading ``yaw`` [rad], joints at ``q_joints`` (12,).

        The trunk is spawned ``clearance`` [m] above the point where its feet, at
        ``body_height`` [m] below the hips (default: the robot's nominal hip height), clear the
        highest terrain under its footprint.
        """
        if body_height is None:
            body_height = self.robot.nominal_hip_height
        mujoco.mj_resetData(self.model, self.data)
        ground = self.terrain_height(x, y, radius=0.3)
        z = ground + body_height + self.robot.foot_radius + clearance
        d = self.data
        d.qpos[self._root_qadr : self._root_qadr + 3] = (x, y, z)
        d.qpos[self._root_qadr + 3 : self._root_qadr + 7] = (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))
        d.qpos[self._qadr] = q_joints
        d.ctrl[self._act] = q_joints
        mujoco.mj_forward(self.model, d)
        self._stale = False
        self._state_at_forward = None
        self.diverged_reason = None

    def set_joint_targets(self, q_target: np.ndarray) -> None:
        """Set the position-servo targets (12,) [rad].

        Raises:
            ActionError: a target is not finite (MuJoCo would clamp an infinite one to the servo's
                range without a word, and answer a NaN by zeroing every control); the previous
                targets stay.
        """
        q = np.asarray(q_target, dtype=float)
        if not math.isfinite(q.dot(q)):  # one product: NaN and inf propagate
            raise ActionError(f"joint targets must be finite; got {q.tolist()}")
        self.data.ctrl[self._act] = q

    def step(self, nstep: int | None = None) -> None:
        """Run ``nstep`` physics steps (default: one controller period).

        With :attr:`meter_work`, after each physics step its servo power ``tau_j * qdot_j`` (the
        actuator forces the step applied, the joint velocities it integrated the positions with:
        the work of the discrete step) is added to :attr:`work_abs` and :attr:`work_positive`.
        Sampling the power once per controller tick instead misses the servos' torque peaks after
        each new target (on the suite's rows it read up to 55 % less, 9 % at the median, depending
        on the controller).

        Raises:
            SimulationDivergedError: on a MuJoCo BADQACC/BADQVEL/BADQPOS warning, a BADCTRL
                warning (a non-finite joint target: MuJoCo would zero every control), or a
                non-finite state. MuJoCo's automatic reset is disabled, so nothing is hidden.
        """
        if self.diverged_reason is not None:
            raise SimulationDivergedError(f"already diverged ({self.diverged_reason}); reset first", self.time)
        n = self.substeps if nstep is None else nstep
        m, d, opt, qpos, qvel = self.model, self.data, self._opt, self._qpos, self._qvel
        # Every substep but the last runs with MuJoCo's sensors disabled: no step reads what they
        # would write (the last one overwrites all of sensordata), and sensors are outputs only,
        # so the state evolves bit for bit as with them (tests/test_sim.py).
        inner = n - 1 if self.skip_inner_sensors else 0
        flags = opt.disableflags
        if inner > 0:
            opt.disableflags = flags | _SENSOR_BIT
        meter = self._record_power if self.meter_work else None
        self._power_rows = 0
        try:
            if n >= 1 and self.reuse_forward and self._state_at_forward is not None:
                if qpos.tobytes() + qvel.tobytes() == self._state_at_forward:
                    # read() ran mj_forward at this very state, and the new controls only enter at
                    # the actuation stage: mj_step2 finishes the first step from there (bitwise the
                    # same as mj_step, without recomputing collisions and the velocity stage).
                    mujoco.mj_step2(m, d)
                    self.forward_reuses += 1
                    n -= 1
                    inner -= 1
                    if meter is not None:
                        meter()
                self._state_at_forward = None
            if inner > 0:
                self._mj_steps(inner, meter)
                n -= inner
        finally:
            opt.disableflags = flags
        if n > 0:
            self._mj_steps(n, meter)
        if self._power_rows:
            self._add_work()
        self._stale = True
        counts = self._warning_number.tolist()
        if any(counts[i] for i in _DIVERGENCE_INDEX):
            w = next(w for w in _DIVERGENCE_WARNINGS if counts[w] > 0)
            self.diverged_reason = f"MuJoCo {w.name} (first at index {d.warning[w].lastinfo})"
        elif not math.isfinite(qpos.dot(qpos) + qvel.dot(qvel)):
            # One product each: NaN and inf propagate. (A finite state whose squares overflow is far
            # past MuJoCo's own 1e10 divergence bound.)
            self.diverged_reason = "non-finite qpos or qvel"
        if self.diverged_reason is not None:
            raise SimulationDivergedError(self.diverged_reason, self.time)

    def _mj_steps(self, n: int, meter) -> None:
        """``n`` plain physics steps: one ``mj_step`` call, or with the work meter one step at a time."""
        if meter is None:
            mujoco.mj_step(self.model, self.data, nstep=n)
            return
        for _ in range(n):
            mujoco.mj_step(self.model, self.data)
            meter()

    def _record_power(self) -> None:
        """The servo powers ``tau_j * qdot_j`` of the physics step just taken, as the next row of the
        call's buffer (:meth:`_add_work` sums them once per call)."""
        k = self._power_rows
        if k == len(self._power):
            self._power = np.concatenate([self._power, np.empty_like(self._power)])
        np.multiply(self._actuator_force[self._force_index], self._qvel[self._speed_index], out=self._power[k])
        self._power_rows = k + 1

    def _add_work(self) -> None:
        """Add the buffered steps' work to :attr:`work_abs` and :attr:`work_positive`."""
        p = self._power[: self._power_rows]
        dt = self._opt.timestep
        self.work_abs += float(np.abs(p).sum()) * dt
        self.work_positive += float(np.maximum(p, 0.0).sum()) * dt
        self._power_rows = 0

    def read(self) -> SensorReading:
        """Read every robot sensor at the current state.

        ``mj_step`` evaluates sensors before it integrates, so after a step they describe the
        state one physics step earlier; one ``mj_forward`` brings them up to date (once per
        read, about 5 % of a 10-substep control period).
        """
        v = np.empty(PACKED_SIZE)
        self.read_raw(v)
        quat = v[3:7]
        w, x, y, z = quat.tolist()
        quat /= math.sqrt(w * w + x * x + y * y + z * z)  # as finish_packed, one row
        touch = v[61:65]
        np.greater(touch, CONTACT_FORCE_THRESHOLD, out=touch, casting="unsafe")
        return SensorReading(
            self.time, v[0:3], quat, v[7:10], v[10:13], v[13:25], v[25:37],
            v[37:49].reshape(4, 3), v[49:61].reshape(4, 3), touch, v,
        )  # fmt: skip

    def read_raw(self, out: np.ndarray) -> None:
        """The sensors of :meth:`read` into ``out`` (65,) as MuJoCo measured them: the trunk
        quaternion not yet normalised and the touch sensors' normal forces [N], which
        :func:`finish_packed` turns into :attr:`SensorReading.packed`'s values. For many
        simulations read in threads, it leaves that arithmetic to one vectorised pass."""
        d = self.data
        if self._stale:
            mujoco.mj_forward(self.model, d)
            self._stale = False
            self._state_at_forward = self._qpos.tobytes() + self._qvel.tobytes()
        self._sensordata.take(self._packed_adr, out=out)

    @property
    def trunk_id(self) -> int:
        """MuJoCo body id of the trunk."""
        return self._trunk

    def body_rotation(self) -> np.ndarray:
        """(3, 3) trunk orientation, body to world."""
        if self._stale:
            self.read()
        return self.data.xmat[self._trunk].reshape(3, 3)

    def body_rpy(self) -> np.ndarray:
        """(3,) trunk roll, pitch, yaw [rad], from the free joint's current orientation."""
        return quat_to_rpy(self.data.qpos[self._root_qadr + 3 : self._root_qadr + 7])

    def feet_xy(self) -> np.ndarray:
        """(4, 2) the feet's horizontal world positions [m], as the foot-position sensors last
        measured them (at the last physics step; no forward pass)."""
        return self.data.sensordata[self._foot_pos_adr].reshape(4, 3)[:, :2]

    @property
    def qpos_xy(self) -> np.ndarray:
        """(2,) live view of the free joint's horizontal position in ``qpos`` [m]."""
        return self.data.qpos[self._root_qadr : self._root_qadr + 2]

    @property
    def qpos_quat(self) -> np.ndarray:
        """(4,) live view of the free joint's orientation in ``qpos`` [w, x, y, z] (as integrated,
        not renormalised): what :meth:`body_rpy` reads."""
        return self.data.qpos[self._root_qadr + 3 : self._root_qadr + 7]
