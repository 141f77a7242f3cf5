"""The quadruped as quadctl uses it: :func:`load_robot` turns a :class:`~quadctl.robots.RobotSpec`
(or a built-in robot's name) into a :class:`Robot` holding every robot fact the rest of quadctl
uses (names, limits, dimensions, servos). Nothing here is retyped from the model files.

Loading reads the URDF with Pinocchio (the kinematics and the IK), checks that the spec's names
fit its tree, and gets the MuJoCo model: the spec's hand-written MJCF, checked against the URDF
and the spec (joint names and limits, mass, foot positions at random configurations, servos,
sensors, feet) and refused when they disagree, or one generated from the URDF
(:mod:`quadctl.robots.mjcf`, checked the same way).

Conventions
-----------
* Legs are in the roles ``FL, FR, RL, RR`` (:data:`LEG_NAMES`); each leg has three joints from
  the trunk outwards (hip abduction, hip flexion, knee), so joint vectors are (12,) in role order,
  whatever order the URDF declares them in: ``robot.joint_names`` names them, and
  ``robot.pin_joint_ids`` maps them to Pinocchio's configuration vector.
* Each foot moves with its own leg's three joints and no other joint (checked on load, from
  Pinocchio's joint supports), so the foot Jacobian is block diagonal in role order.
* "Body frame" is the trunk frame: the URDF's root link, the MJCF's ``robot.trunk_body``.
* :data:`JOINT_NAMES`, :data:`FOOT_FRAMES` and :data:`TRUNK_BODY` are quadctl's own robot's
  names; code that handles any robot reads them from the :class:`Robot`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np
import pinocchio as pin

from quadctl.errors import ConfigError, ModelStructureError, UnknownNameError
from quadctl.robots import mjcf as mjcf_model
from quadctl.robots.agreement import (
    check_agreement,
    check_mjcf_servos_and_sensors,
)
from quadctl.robots.builtin import builtin_spec
from quadctl.robots.spec import JOINT_ROLES, LEG_ROLES, MjNames, RobotSpec
from quadctl.robots.tree import check_leg_structure, foot_link, lock_other_joints, neutral_stance, root_link

#: quadctl's leg roles, the order of every (4, ...) array.
LEG_NAMES: tuple[str, ...] = LEG_ROLES
#: quadctl's joint roles within a leg (its own robot's joints are ``<leg>_<role>``).
JOINT_SUFFIXES: tuple[str, ...] = JOINT_ROLES
#: quadctl's own robot's joint names, role order.
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{j}" for leg in LEG_NAMES for j in JOINT_SUFFIXES)
#: quadctl's own robot's foot frames (URDF links, MJCF sites).
FOOT_FRAMES: tuple[str, ...] = tuple(f"{leg}_foot" for leg in LEG_NAMES)
#: quadctl's own robot's trunk body in its MJCF.
TRUNK_BODY = "trunk"

#: Standard gravity [m/s^2] (the servo stiffness scaling and the Froude numbers).
GRAVITY = 9.81
#: Pinocchio joint types of the planar abduction-flexion-knee leg the analytic IK solves.
PLANAR_JOINT_TYPES: tuple[str, ...] = ("JointModelRX", "JointModelRY", "JointModelRY")


@dataclass(frozen=True)
class LegGeometry:
    """Geometry of one 3-joint leg, read from the URDF joint placements.

    Attributes:
        p_hip_in_body: (3,) position of the first (abduction) joint in the body frame [m].
        hip_offset: (3,) position of the second (flexion) joint in the first joint's frame [m].
        thigh: (3,) position of the knee in the flexion joint's frame [m].
        shank: (3,) position of the foot in the knee's frame [m].
        rotations: (4, 3, 3) rotations of those four placements (identity for quadctl's robot).
        joint_types: Pinocchio joint types of the three joints (``JointModelRX``, ...).
    """

    p_hip_in_body: np.ndarray
    hip_offset: np.ndarray
    thigh: np.ndarray
    shank: np.ndarray
    rotations: np.ndarray = field(default_factory=lambda: np.tile(np.eye(3), (4, 1, 1)))
    joint_types: tuple[str, ...] = PLANAR_JOINT_TYPES

    @property
    def thigh_length(self) -> float:
        """Thigh length, flexion joint to knee [m]."""
        return float(np.linalg.norm(self.thigh))

    @property
    def shank_length(self) -> float:
        """Shank length, knee to foot [m]."""
        return float(np.linalg.norm(self.shank))

    @functools.cached_property
    def planar_problem(self) -> str | None:
        """Why the closed-form planar leg IK (:mod:`quadctl.analytic_ik`) cannot solve this leg, or
        None when it can: joints about x, y, y with unrotated placements, the flexion joint offset
        along the hip's y axis only, thigh and shank straight along the links' z axes. Computed
        once (the geometry is frozen)."""
        if tuple(self.joint_types) != PLANAR_JOINT_TYPES:
            layout = list(PLANAR_JOINT_TYPES)
            return f"joint types {list(self.joint_types)} are not the abduction-flexion-knee layout {layout}"
        if not np.allclose(self.rotations, np.eye(3), atol=1e-12):
            return "a joint or foot placement is rotated"
        if abs(self.hip_offset[0]) > 1e-12 or abs(self.hip_offset[2]) > 1e-12:
            return f"the flexion joint's offset {self.hip_offset.tolist()} m is not along the hip's y axis only"
        for name, v in (("thigh", self.thigh), ("shank", self.shank)):
            if np.linalg.norm(v[:2]) > 1e-12:
                return f"the {name} {v.tolist()} m is not straight along the link's z axis (x or y offset)"
        return None


class ServoTable(NamedTuple):
    """The resolved servo of each joint, (12,) arrays in role order (see :class:`~quadctl.robots.ServoSpec`).

    Attributes:
        kp: stiffness [N m/rad]. kv: actuator derivative gain [N m s/rad].
        torque_limit: stall torque, the actuator's force clamp [N m].
        speed_limit: no-load speed [rad/s].
        damping: joint damping [N m s/rad]. armature: [kg m^2]. frictionloss: [N m].
    """

    kp: np.ndarray
    kv: np.ndarray
    torque_limit: np.ndarray
    speed_limit: np.ndarray
    damping: np.ndarray
    armature: np.ndarray
    frictionloss: np.ndarray


class DynamicScale(NamedTuple):
    """Factors from quadctl's own robot to this one under dynamic similarity (equal Froude numbers).

    Attributes:
        height: nominal hip height over quadctl's (0.17 m): body motions, step heights.
        reach: leg reach over quadctl's (0.24 m): strides.
        time: ``sqrt(height)``: durations such as the gait cycle (``sqrt(h / g)``).
        speed: ``sqrt(height)``: speeds (``sqrt(g h)``).
        mass: total mass over quadctl's (2.44 kg).
    """

    height: float
    reach: float
    time: float
    speed: float
    mass: float


@dataclass(frozen=True)
class Robot:
    """Robot facts shared by kinematics, IK, gait, simulation and environments.

    Joint arrays are (12,) in role order (legs ``FL, FR, RL, RR``, joints from the trunk out).

    Attributes:
        spec: the description it was loaded from.
        urdf_path: the URDF. mjcf_path: the hand-written MJCF, or None when generated.
        pin_model: Pinocchio model (fixed base at the root link; joints other than the 12 leg
            joints, if any, locked at zero).
        q_min, q_max: (12,) joint position limits [rad] (the URDF's, or the spec's overrides).
        effort_limit: (12,) joint torque limits [N m], the servos' stall torques.
        velocity_limit: (12,) joint speed limits [rad/s], the servos' no-load speeds.
        legs: geometry of each leg, role order.
        foot_radius: radius of the foot contact sphere [m].
        total_mass: robot mass [kg].
        actuator_kp: (12,) position-servo stiffness [N m/rad].
        pin_joint_ids: (12,) Pinocchio ``idx_q`` of each joint (role order).
        pin_foot_frame_ids: (4,) Pinocchio frame ids of the feet.
        pin_joint_vids: (12,) Pinocchio ``idx_v`` of each joint.
        leg_names: the robot's names of its legs, role order. joint_names: (12,). foot_frames: (4,).
        trunk_body: the trunk's body in the MJCF.
        mj: every MuJoCo name quadctl reads (:class:`~quadctl.robots.MjNames`).
        servo: the resolved servos.
        foot_friction: (sliding, torsional, rolling) friction of the foot geoms.
        q_standing: (12,) the standing pose [rad].
        p_neutral: (4, 3) the gait's neutral foot points in the body frame at zero height [m]:
            under the hip flexion joints (x), laterally where the standing pose puts the feet (y).
        nominal_hip_height: the trunk frame's nominal height above the foot centres [m].
        mjcf_xml: the generated MJCF text (None with a hand-written MJCF).
        notes: what generating the MJCF changed or left out (repaired inertias, unreadable meshes).
    """

    urdf_path: Path
    mjcf_path: Path | None
    pin_model: pin.Model
    q_min: np.ndarray
    q_max: np.ndarray
    effort_limit: np.ndarray
    velocity_limit: np.ndarray
    legs: tuple[LegGeometry, ...]
    foot_radius: float
    total_mass: float
    actuator_kp: np.ndarray
    pin_joint_ids: np.ndarray
    pin_foot_frame_ids: np.ndarray
    spec: RobotSpec
    pin_joint_vids: np.ndarray
    leg_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    foot_frames: tuple[str, ...]
    trunk_body: str
    mj: MjNames
    servo: ServoTable
    foot_friction: tuple[float, float, float]
    q_standing: np.ndarray
    p_neutral: np.ndarray
    nominal_hip_height: float
    mjcf_xml: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """The robot's name (its spec's)."""
        return self.spec.name

    @property
    def leg_reach(self) -> float:
        """Thigh plus shank length of the front-left leg [m]."""
        return self.legs[0].thigh_length + self.legs[0].shank_length

    @property
    def scale(self) -> DynamicScale:
        """This robot's size relative to quadctl's own (all factors exactly 1 for quadctl's robot)."""
        ref = _reference_facts()
        height = self.nominal_hip_height / ref.hip_height
        return DynamicScale(
            height=height,
            reach=self.leg_reach / ref.leg_reach,
            time=math.sqrt(height),
            speed=math.sqrt(height),
            mass=self.total_mass / ref.total_mass,
        )

    def q_nominal(self) -> np.ndarray:
        """(12,) the standing pose [rad] (a copy): the IK's safe initial guess."""
        return self.q_standing.copy()

    def leg_index(self, leg: str) -> int:
        """Index of a leg, by role (``FL, FR, RL, RR``) or by the robot's own leg name;
        raises :class:`UnknownNameError` otherwise."""
        if leg in LEG_NAMES:
            return LEG_NAMES.index(leg)
        if leg in self.leg_names:
            return self.leg_names.index(leg)
        valid = LEG_NAMES + tuple(n for n in self.leg_names if n not in LEG_NAMES)
        raise UnknownNameError("leg", leg, valid)

    def random_configuration(self, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
        """(12,) joint configuration drawn uniformly within the limits shrunk by ``margin`` [rad]."""
        return rng.uniform(self.q_min + margin, self.q_max - margin)

    def pin_configuration(self, q: np.ndarray) -> np.ndarray:
        """(nq,) Pinocchio configuration of the (12,) role-order joint vector ``q`` [rad]."""
        q_pin = np.zeros(self.pin_model.nq)
        q_pin[self.pin_joint_ids] = q
        return q_pin


class _ReferenceFacts(NamedTuple):
    leg_reach: float
    hip_height: float
    total_mass: float
    kp_per_weight_reach: float  # quadctl's servo stiffness over m g L [1/rad]
    damping_time: float  # quadctl's servo's total joint damping over its stiffness [s]


@functools.lru_cache(maxsize=1)
def _reference_facts() -> _ReferenceFacts:
    """quadctl's own robot's size, which the hand-tuned gait, command and servo numbers belong to."""
    ref = load_robot("quadctl")
    weight_reach = ref.total_mass * GRAVITY * ref.leg_reach
    servo = ref.servo
    return _ReferenceFacts(
        ref.leg_reach,
        ref.nominal_hip_height,
        ref.total_mass,
        float(servo.kp[0]) / weight_reach,
        float(servo.damping[0] + servo.kv[0]) / float(servo.kp[0]),
    )


def _resolve_servos(
    spec: RobotSpec, model: pin.Model, vids: np.ndarray, total_mass: float, reach: float, hip_height: float
) -> ServoTable:
    names = spec.flat_joint_names
    urdf_effort = model.effortLimit[vids]
    urdf_velocity = model.velocityLimit[vids]
    columns: dict[str, list[float]] = {f: [] for f in ServoTable._fields}
    for i, name in enumerate(names):
        servo = spec.servos[i % 3]
        torque = servo.torque_limit if servo.torque_limit is not None else float(urdf_effort[i])
        speed = servo.speed_limit if servo.speed_limit is not None else float(urdf_velocity[i])
        for what, value, source in (("torque", torque, "effort"), ("speed", speed, "velocity")):
            if not (math.isfinite(value) and value > 0):
                raise ModelStructureError(
                    f"joint {name!r}: no {what} limit (URDF {source} {value}); give ServoSpec.{what}_limit"
                )
        if servo.kp is not None:
            kp = servo.kp
        else:
            kp = _reference_facts().kp_per_weight_reach * total_mass * GRAVITY * reach
        damping = servo.damping if servo.damping is not None else torque / speed
        if servo.kv is not None:
            kv = servo.kv
        else:
            ref = _reference_facts()
            kv = max(kp * ref.damping_time * math.sqrt(hip_height / ref.hip_height) - damping, 0.0)
        columns["kp"].append(kp)
        columns["kv"].append(kv)
        columns["torque_limit"].append(torque)
        columns["speed_limit"].append(speed)
        columns["damping"].append(damping)
        columns["armature"].append(servo.armature)
        columns["frictionloss"].append(servo.frictionloss)
    return ServoTable(**{k: np.array(v) for k, v in columns.items()})


def _resolve_limits(spec: RobotSpec, model: pin.Model, qids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q_min = model.lowerPositionLimit[qids].copy()
    q_max = model.upperPositionLimit[qids].copy()
    names = spec.flat_joint_names
    for name, lo, hi in spec.joint_limits:
        i = names.index(name)
        q_min[i], q_max[i] = lo, hi
    for name, lo, hi in zip(names, q_min, q_max, strict=True):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ModelStructureError(
                f"joint {name!r} has limits [{lo}, {hi}] rad; give it finite limits (URDF or RobotSpec.joint_limits)"
            )
    return q_min, q_max


def _standing_pose(spec: RobotSpec, q_min: np.ndarray, q_max: np.ndarray) -> np.ndarray:
    if spec.standing_pose is None:
        return 0.5 * (q_min + q_max)
    q = np.array(spec.standing_pose)
    outside = [n for n, v, lo, hi in zip(spec.flat_joint_names, q, q_min, q_max, strict=True) if not lo <= v <= hi]
    if outside:
        raise ConfigError("RobotSpec", "standing_pose", spec.standing_pose, f"within the joint limits (not: {outside})")
    return q


def _leg_geometry(model: pin.Model, joint_ids: list[int], foot_id: int) -> LegGeometry:
    placements = [model.jointPlacements[j] for j in joint_ids] + [model.frames[foot_id].placement]
    return LegGeometry(
        p_hip_in_body=placements[0].translation.copy(),
        hip_offset=placements[1].translation.copy(),
        thigh=placements[2].translation.copy(),
        shank=placements[3].translation.copy(),
        rotations=np.array([p.rotation for p in placements]),
        joint_types=tuple(model.joints[j].shortname() for j in joint_ids),
    )


#: Signs of the hip's (x, y) in the body frame of each leg role (x forward, y left): FL, FR, RL, RR.
_ROLE_QUADRANTS: tuple[tuple[int, int], ...] = ((1, 1), (1, -1), (-1, 1), (-1, -1))


def _check_leg_quadrants(spec: RobotSpec, legs: tuple[LegGeometry, ...]) -> None:
    """:class:`ModelStructureError` unless each leg's hip (its first joint) sits in its role's
    quadrant of the body frame: a leg listed in another leg's role would be driven as that leg."""
    allowed = ", ".join(
        f"{role} {'+' if sx > 0 else '-'}x {'+' if sy > 0 else '-'}y"
        for role, (sx, sy) in zip(LEG_NAMES, _ROLE_QUADRANTS, strict=True)
    )
    for k, (role, (sx, sy)) in enumerate(zip(LEG_NAMES, _ROLE_QUADRANTS, strict=True)):
        x, y = (float(v) for v in legs[k].p_hip_in_body[:2])
        if not (x * sx > 0 and y * sy > 0):
            raise ModelStructureError(
                f"leg {spec.leg_names[k]!r} (joint {spec.joint_names[k][0]!r}) is listed in role {role}, but its hip "
                f"sits at x = {x:.4g} m, y = {y:.4g} m in the body frame; allowed: a hip in its role's quadrant "
                f"({allowed}): list the legs in the order FL, FR, RL, RR"
            )


def _as_spec(robot: RobotSpec | str | None) -> RobotSpec:
    if robot is None:
        return builtin_spec("quadctl")
    if isinstance(robot, str):
        return builtin_spec(robot)
    if isinstance(robot, RobotSpec):
        return robot
    raise ConfigError("load_robot", "robot", robot, "None, a built-in robot name or a RobotSpec")


def load_robot(
    robot: RobotSpec | str | None = None,
    *,
    urdf_path: str | Path | None = None,
    mjcf_path: str | Path | None = None,
) -> Robot:
    """Load a robot: kinematics from its URDF, and its MuJoCo model, checked to agree.

    Args:
        robot: a :class:`~quadctl.robots.RobotSpec`, the name of a built-in robot
            (``"quadctl"``, ``"go1"``, ``"solo12"``), or None for quadctl's own.
        urdf_path, mjcf_path: replace the spec's files (``mjcf_path`` gives the robot a
            hand-written MJCF, which must agree with the URDF).

    Raises:
        FileNotFoundError: when a file is missing.
        UnknownNameError: an unknown built-in robot, or a joint the URDF does not have.
        quadctl.robots.RobotDataMissingError: a built-in robot whose package is not installed.
        ModelStructureError: a part is missing, a foot depends on the wrong joints (the error
            names the joint), a leg's hip is not in its role's quadrant of the body frame (FL
            at +x +y, FR +x -y, RL -x +y, RR -x -y: the legs listed in another order), or MuJoCo
            cannot compile the MJCF.
        ModelMismatchError: the MJCF disagrees with the URDF or the spec (names, limits, mass,
            foot positions, servos, sensors, feet). There is no way to accept a mismatched MJCF.
    """
    spec = _as_spec(robot)
    if urdf_path is not None:
        spec = spec.replace(urdf=Path(urdf_path))
    if mjcf_path is not None:
        spec = spec.replace(mjcf=Path(mjcf_path))
    for p in (spec.urdf, spec.mjcf):
        if p is not None and not p.is_file():
            raise FileNotFoundError(f"robot model file not found: {p}")
    try:
        full_model = pin.buildModelFromUrdf(str(spec.urdf))
    except (ValueError, RuntimeError) as exc:
        raise ModelStructureError(f"Pinocchio cannot read {spec.urdf}: {exc}") from exc
    joint_ids_full, _ = check_leg_structure(full_model, spec)
    pin_model = lock_other_joints(full_model, joint_ids_full)
    joint_ids = [[pin_model.getJointId(n) for n in leg] for leg in spec.joint_names]
    foot_ids = [pin_model.getFrameId(f) for f in spec.foot_frames]
    flat_ids = [j for leg in joint_ids for j in leg]
    pin_q_ids = np.array([pin_model.idx_qs[j] for j in flat_ids])
    pin_v_ids = np.array([pin_model.idx_vs[j] for j in flat_ids])

    q_min, q_max = _resolve_limits(spec, pin_model, pin_q_ids)
    legs = tuple(_leg_geometry(pin_model, joint_ids[k], foot_ids[k]) for k in range(4))
    _check_leg_quadrants(spec, legs)
    total_mass = float(sum(inertia.mass for inertia in pin_model.inertias))
    reach = legs[0].thigh_length + legs[0].shank_length
    q_standing = _standing_pose(spec, q_min, q_max)
    q_pin = np.zeros(pin_model.nq)
    q_pin[pin_q_ids] = q_standing
    p_neutral, z_feet = neutral_stance(pin_model, joint_ids, foot_ids, q_pin)
    if spec.hip_height is not None:
        hip_height = spec.hip_height
    else:
        hip_height = -float(np.mean(z_feet))
        if not hip_height > 0:
            raise ConfigError("RobotSpec", "standing_pose", spec.standing_pose, "a pose with the feet below the trunk")
    servo = _resolve_servos(spec, pin_model, pin_v_ids, total_mass, reach, hip_height)
    flat_names = spec.flat_joint_names
    trunk_body = spec.trunk_body if spec.trunk_body is not None else root_link(pin_model)
    mj_names = MjNames.build(trunk_body, spec.leg_names, flat_names, spec.foot_frames)
    foot_links = tuple(foot_link(pin_model, fid) for fid in foot_ids)
    foot_radius = spec.foot.radius
    if foot_radius is None:
        foot_radius = mjcf_model.urdf_foot_radius(spec.urdf, foot_links[0])

    generated: mjcf_model.GeneratedMjcf | None = None
    if spec.mjcf is not None:
        try:
            mj_model = mujoco.MjModel.from_xml_path(str(spec.mjcf))
        except ValueError as exc:
            raise ModelStructureError(f"MuJoCo cannot load {spec.mjcf}: {exc}") from exc
    else:
        generated = mjcf_model.generate_mjcf(
            mjcf_model.MjcfRequest(
                name=spec.name,
                urdf=spec.urdf,
                names=mj_names,
                root_link=root_link(pin_model),
                foot_links=foot_links,
                q_min=q_min,
                q_max=q_max,
                kp=servo.kp,
                kv=servo.kv,
                torque_limit=servo.torque_limit,
                damping=servo.damping,
                armature=servo.armature,
                frictionloss=servo.frictionloss,
                foot_radius=foot_radius,
                foot_friction=spec.foot.friction,
                visual=spec.visual,
            )
        )
        mj_model = generated.model()
    check_agreement(
        pin_model,
        mj_model,
        joint_names=flat_names,
        foot_frames=spec.foot_frames,
        trunk_body=trunk_body,
        limits=(q_min, q_max),
    )
    check_mjcf_servos_and_sensors(
        mj_model, mj_names, servo, foot_radius, spec.foot.friction, source=str(spec.mjcf or "generated MJCF")
    )
    return Robot(
        urdf_path=spec.urdf,
        mjcf_path=spec.mjcf,
        pin_model=pin_model,
        q_min=q_min,
        q_max=q_max,
        effort_limit=servo.torque_limit.copy(),
        velocity_limit=servo.speed_limit.copy(),
        legs=legs,
        foot_radius=float(foot_radius),
        total_mass=total_mass,
        actuator_kp=servo.kp.copy(),
        pin_joint_ids=pin_q_ids,
        pin_foot_frame_ids=np.array(foot_ids),
        spec=spec,
        pin_joint_vids=pin_v_ids,
        leg_names=spec.leg_names,
        joint_names=flat_names,
        foot_frames=spec.foot_frames,
        trunk_body=trunk_body,
        mj=mj_names,
        servo=servo,
        foot_friction=spec.foot.friction,
        q_standing=q_standing,
        p_neutral=p_neutral,
        nominal_hip_height=float(hip_height),
        mjcf_xml=None if generated is None else generated.xml,
        notes=() if generated is None else generated.notes,
    )
