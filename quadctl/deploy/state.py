"""The robot's state in the environment's terms (a :class:`~quadctl.sim.SensorReading`), from
what a robot measures and estimates: foot positions and velocities in the world frame come from
the leg kinematics (Pinocchio) and the base pose and velocity.

With ``R`` the body-to-world rotation of the IMU quaternion, ``p_b`` a foot's position in the
body frame at the measured joint angles, ``J`` its leg Jacobian and ``w_b`` the gyro's angular
velocity::

    p_foot_world = base_position + R p_b
    v_foot_world = base_velocity + R (w_b x p_b + J dq_leg)

The ``"proprio"`` layout reads no foot state, so for it the kinematics are skipped and the
reading's foot positions and velocities are NaN (not estimated), which no observation reads.
"""

from __future__ import annotations

import math

import numpy as np

from quadctl.deploy.measurement import REQUIRED_ESTIMATES, SHAPES, MeasurementError, RobotMeasurement, checked_field
from quadctl.kinematics import LegKinematics
from quadctl.robot import Robot
from quadctl.sim import PACKED_SIZE, SensorReading


def rotation_from_quat(quat: np.ndarray) -> np.ndarray:
    """(3, 3) rotation matrix (body to world) of a normalised [w, x, y, z] quaternion."""
    w, x, y, z = quat.tolist()
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class StateEstimate:
    """Builds the :class:`SensorReading` an observation layout reads, from measurements.

    Args:
        robot: the robot (its Pinocchio model gives the leg kinematics).
        layout: the observation layout (``"reference"``, ``"local"`` or ``"proprio"``), which decides the
            estimates needed (:data:`REQUIRED_ESTIMATES`).
    """

    def __init__(self, robot: Robot, layout: str) -> None:
        self.kinematics = LegKinematics(robot)
        self.layout = layout
        self.required = REQUIRED_ESTIMATES[layout]
        #: Whether the layout reads the feet's positions and velocities (estimated only then).
        self.estimates_feet = layout != "proprio"

    def reading(self, m: RobotMeasurement, time: float = 0.0) -> tuple[SensorReading, np.ndarray]:
        """(the reading, the (3, 3) body-to-world rotation) of one measurement.

        On the ``"local"`` layout, which has no world x, y, the base is placed at
        ``(0, 0, base_height_above_terrain_estimate)`` over terrain at height 0; on the
        ``"proprio"`` layout, which reads no position, at the origin, and the reading's
        ``foot_pos`` and ``foot_vel`` are NaN (not estimated: that layout reads no foot state).

        Raises:
            MeasurementError: naming the field that is missing, misshapen or not finite.
        """
        q = _vector(m, "joint_positions")
        dq = _vector(m, "joint_velocities")
        quat = _vector(m, "imu_orientation")
        w_body = _vector(m, "imu_angular_velocity")
        v_base = _vector(m, "base_velocity_estimate")
        if self.layout == "reference":
            p_base = _vector(m, "base_position_estimate")
        elif self.layout == "proprio":
            p_base = np.zeros(3)  # the layout reads no position
        else:
            p_base = np.array([0.0, 0.0, float(checked_field(m, "base_height_above_terrain_estimate"))])
        packed = np.empty(PACKED_SIZE)
        packed[0:3] = p_base
        packed[3:7] = quat
        packed[7:10] = v_base
        packed[10:13] = w_body
        packed[13:25] = q
        packed[25:37] = dq
        contacts = _vector(m, "foot_contacts")
        packed[61:65] = contacts > 0.5
        w, x, y, z = quat.tolist()
        norm2 = w * w + x * x + y * y + z * z  # as Simulation.read, to the bit
        # One product for the hot path; a non-finite (or absurdly large) value gets the named check.
        if not (math.isfinite(packed[:37] @ packed[:37] + contacts @ contacts + norm2) and norm2 > 0.0):
            for name in (*_MEASURED, *self.required):
                checked_field(m, name)
            if not norm2 > 0.0:
                raise MeasurementError("RobotMeasurement.imu_orientation is the zero quaternion")
            raise MeasurementError("RobotMeasurement holds values too large for measurements (their squares overflow)")
        quat = packed[3:7]
        quat /= math.sqrt(norm2)
        rot = rotation_from_quat(quat)
        if self.estimates_feet:
            kin = self.kinematics
            kin.update(q)
            p_b = kin.foot_positions()
            wx, wy, wz = w_body.tolist()
            # w x p for each foot row p: p @ skew(w).T.
            skew_t = np.array([[0.0, wz, -wy], [-wz, 0.0, wx], [wy, -wx, 0.0]])
            v_rel_b = p_b @ skew_t + (kin.leg_jacobian_blocks() @ dq.reshape(4, 3, 1)).reshape(4, 3)
            packed[37:49] = (p_base + p_b @ rot.T).ravel()
            packed[49:61] = (v_base + v_rel_b @ rot.T).ravel()
        else:
            packed[37:61] = np.nan
        v = packed
        reading = SensorReading(
            time, v[0:3], v[3:7], v[7:10], v[10:13], v[13:25], v[25:37],
            v[37:49].reshape(4, 3), v[49:61].reshape(4, 3), v[61:65], v,
        )  # fmt: skip
        return reading, rot


def unit_quaternion(m: RobotMeasurement) -> tuple[float, float, float, float]:
    """(w, x, y, z): the IMU quaternion divided by its norm, with :meth:`StateEstimate.reading`'s
    arithmetic (the same bits as the reading's ``body_quat``).

    Raises:
        MeasurementError: ``imu_orientation`` is missing, misshapen, not finite, zero, or too
            large for its squares.
    """
    w, x, y, z = _vector(m, "imu_orientation").tolist()
    norm2 = w * w + x * x + y * y + z * z
    if not (math.isfinite(norm2) and norm2 > 0.0):
        checked_field(m, "imu_orientation")
        if not norm2 > 0.0:
            raise MeasurementError("RobotMeasurement.imu_orientation is the zero quaternion")
        raise MeasurementError(f"RobotMeasurement.imu_orientation is too large (its squares overflow): {[w, x, y, z]}")
    norm = math.sqrt(norm2)
    return w / norm, x / norm, y / norm, z / norm


#: Fields every layout needs.
_MEASURED: tuple[str, ...] = (
    "joint_positions",
    "joint_velocities",
    "imu_orientation",
    "imu_angular_velocity",
    "foot_contacts",
)


def _vector(m: RobotMeasurement, name: str) -> np.ndarray:
    """Field ``name`` as a float64 array: a cheap path for arrays of the right shape (finiteness is
    checked once over all fields), :func:`checked_field` for anything else (which names the field)."""
    value = getattr(m, name)
    if isinstance(value, np.ndarray) and value.shape == SHAPES[name]:
        return value if value.dtype == np.float64 else value.astype(np.float64)
    return checked_field(m, name)
