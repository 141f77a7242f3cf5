"""The quadruped's description: one robot in URDF (Pinocchio) and MJCF (MuJoCo).

:func:`load_robot` reads both files, checks that they describe the same robot, and returns a
:class:`Robot` holding every robot fact the rest of quadctl uses (names, limits, dimensions).
Nothing here is retyped from the model files.

Conventions
-----------
* Legs are ordered ``FL, FR, RL, RR``; each leg has joints ``hip_abd`` (about body x),
  ``hip_flex`` and ``knee`` (about the hip link's y axis), so joint vectors are (12,) in the order
  ``FL_hip_abd, FL_hip_flex, FL_knee, FR_hip_abd, ...``.
* Foot frames are named ``<leg>_foot`` in both files (a URDF link, an MJCF site).
* "Body frame" is the trunk frame (URDF ``base_link``, MJCF body ``trunk``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from quadctl import paths
from quadctl.errors import ModelMismatchError, ModelStructureError, UnknownNameError

LEG_NAMES: tuple[str, ...] = ("FL", "FR", "RL", "RR")
JOINT_SUFFIXES: tuple[str, ...] = ("hip_abd", "hip_flex", "knee")
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{j}" for leg in LEG_NAMES for j in JOINT_SUFFIXES)
FOOT_FRAMES: tuple[str, ...] = tuple(f"{leg}_foot" for leg in LEG_NAMES)
TRUNK_BODY = "trunk"

#: Tolerance of the URDF/MJCF foot-position agreement check [m].
AGREEMENT_TOL_M = 1e-6
#: Number of seeded random configurations used by the agreement check.
AGREEMENT_SAMPLES = 128


@dataclass(frozen=True)
class LegGeometry:
    """Geometry of one 3-DOF leg, read from the URDF joint placements.

    Attributes:
        p_hip_in_body: (3,) position of the hip abduction joint in the body frame [m].
        hip_offset: (3,) position of the hip flexion joint in the hip abduction frame [m].
        thigh: (3,) position of the knee in the thigh frame [m].
        shank: (3,) position of the foot in the shank frame [m].
    """

    p_hip_in_body: np.ndarray
    hip_offset: np.ndarray
    thigh: np.ndarray
    shank: np.ndarray

    @property
    def thigh_length(self) -> float:
        """Thigh length [m]."""
        return float(np.linalg.norm(self.thigh))

    @property
    def shank_length(self) -> float:
        """Shank length [m]."""
        return float(np.linalg.norm(self.shank))


@dataclass(frozen=True)
class Robot:
    """Robot facts shared by kinematics, IK, gait, simulation and environments.

    Attributes:
        urdf_path, mjcf_path: the files the robot was loaded from.
        pin_model: Pinocchio model (fixed base at ``base_link``, 12 joints).
        q_min, q_max: (12,) joint position limits [rad], equal in both files.
        effort_limit: (12,) joint torque limits [N m] (URDF ``effort``).
        velocity_limit: (12,) joint speed limits [rad/s] (URDF ``velocity``).
        legs: geometry of each leg, in ``LEG_NAMES`` order.
        foot_radius: radius of the foot contact sphere [m] (MJCF).
        total_mass: robot mass [kg].
        actuator_kp: (12,) position-servo stiffness [N m/rad] (MJCF).
        pin_joint_ids: (12,) Pinocchio ``idx_q`` of each joint in ``JOINT_NAMES`` order.
        pin_foot_frame_ids: (4,) Pinocchio frame ids of the feet.
    """

    urdf_path: Path
    mjcf_path: Path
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

    @property
    def leg_reach(self) -> float:
        """Thigh plus shank length of the front-left leg [m]."""
        return self.legs[0].thigh_length + self.legs[0].shank_length

    def q_nominal(self) -> np.ndarray:
        """(12,) mid-range joint configuration [rad], a safe initial guess."""
        return 0.5 * (self.q_min + self.q_max)

    def leg_index(self, leg: str) -> int:
        """Index of a leg name in ``LEG_NAMES``; raises :class:`UnknownNameError` otherwise."""
        if leg not in LEG_NAMES:
            raise UnknownNameError("leg", leg, LEG_NAMES)
        return LEG_NAMES.index(leg)

    def random_configuration(self, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
        """(12,) joint configuration drawn uniformly within the limits shrunk by ``margin`` [rad]."""
        return rng.uniform(self.q_min + margin, self.q_max - margin)


def _pin_joint_index(model: pin.Model, name: str) -> int:
    if not model.existJointName(name):
        raise ModelStructureError(f"URDF has no joint {name!r}; joints: {list(model.names)[1:]}")
    return model.getJointId(name)


def _leg_geometry(model: pin.Model, leg: str) -> LegGeometry:
    ids = [_pin_joint_index(model, f"{leg}_{j}") for j in JOINT_SUFFIXES]
    placements = [model.jointPlacements[i] for i in ids]
    axes = []
    for i in ids:
        shortname = model.joints[i].shortname()
        axes.append(shortname)
    expected = ("JointModelRX", "JointModelRY", "JointModelRY")
    if tuple(axes) != expected:
        raise ModelStructureError(
            f"leg {leg}: joint axes {axes} are not the serial abduction-flexion-knee layout {expected}"
        )
    if not model.existFrame(f"{leg}_foot"):
        raise ModelStructureError(f"URDF has no frame {leg}_foot")
    foot_id = model.getFrameId(f"{leg}_foot")
    foot = model.frames[foot_id]
    for pl in [*placements, foot.placement]:
        if not np.allclose(pl.rotation, np.eye(3), atol=1e-12):
            raise ModelStructureError(f"leg {leg}: rotated joint placements are not supported")
    return LegGeometry(
        p_hip_in_body=placements[0].translation.copy(),
        hip_offset=placements[1].translation.copy(),
        thigh=placements[2].translation.copy(),
        shank=foot.placement.translation.copy(),
    )


def _mj_name_id(model: mujoco.MjModel, objtype: mujoco.mjtObj, name: str) -> int:
    idx = mujoco.mj_name2id(model, objtype, name)
    if idx < 0:
        raise ModelStructureError(f"MJCF has no {objtype.name[6:].lower()} named {name!r}")
    return idx


def check_agreement(
    pin_model: pin.Model,
    mj_model: mujoco.MjModel,
    samples: int = AGREEMENT_SAMPLES,
    seed: int = 0,
    tol: float = AGREEMENT_TOL_M,
) -> float:
    """Check that the URDF and MJCF describe the same robot.

    Compares joint names and order, joint limits, total mass, and the foot positions of both models
    at ``samples`` seeded random configurations within the joint limits.

    Returns:
        The largest foot-position difference found [m].

    Raises:
        ModelMismatchError: when any check fails, naming what differs.
        ModelStructureError: when a joint, foot frame or site is missing.
    """
    pin_ids = np.array([pin_model.idx_qs[_pin_joint_index(pin_model, n)] for n in JOINT_NAMES])
    mj_jids = [_mj_name_id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES]
    mj_qadr = np.array([mj_model.jnt_qposadr[j] for j in mj_jids])
    pin_lo = pin_model.lowerPositionLimit[pin_ids]
    pin_hi = pin_model.upperPositionLimit[pin_ids]
    mj_range = mj_model.jnt_range[mj_jids]
    for name, a, b in zip(JOINT_NAMES, np.c_[pin_lo, pin_hi], mj_range, strict=True):
        if not np.allclose(a, b, atol=1e-9):
            raise ModelMismatchError(f"limits of joint {name}", f"URDF {a.tolist()} vs MJCF {b.tolist()}")
    pin_mass = sum(inertia.mass for inertia in pin_model.inertias)
    trunk = _mj_name_id(mj_model, mujoco.mjtObj.mjOBJ_BODY, TRUNK_BODY)
    mj_mass = float(mj_model.body_subtreemass[trunk])
    if abs(pin_mass - mj_mass) > 1e-9:
        raise ModelMismatchError("total mass", f"URDF {pin_mass:.6f} kg vs MJCF {mj_mass:.6f} kg")

    for f in FOOT_FRAMES:
        if not pin_model.existFrame(f):
            raise ModelStructureError(f"URDF has no foot frame {f!r} (a link or fixed joint frame)")
    foot_ids = [pin_model.getFrameId(f) for f in FOOT_FRAMES]
    site_ids = [_mj_name_id(mj_model, mujoco.mjtObj.mjOBJ_SITE, f) for f in FOOT_FRAMES]
    pin_data = pin_model.createData()
    mj_data = mujoco.MjData(mj_model)
    trunk_qadr = mj_model.jnt_qposadr[mj_model.body_jntadr[trunk]]
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        q = rng.uniform(pin_lo, pin_hi)
        q_pin = np.zeros(pin_model.nq)
        q_pin[pin_ids] = q
        pin.framesForwardKinematics(pin_model, pin_data, q_pin)
        mj_data.qpos[:] = mj_model.qpos0
        mj_data.qpos[trunk_qadr : trunk_qadr + 7] = [0, 0, 0, 1, 0, 0, 0]
        mj_data.qpos[mj_qadr] = q
        mujoco.mj_kinematics(mj_model, mj_data)
        for name, fid, sid in zip(FOOT_FRAMES, foot_ids, site_ids, strict=True):
            err = float(np.linalg.norm(pin_data.oMf[fid].translation - mj_data.site_xpos[sid]))
            worst = max(worst, err)
            if err > tol:
                raise ModelMismatchError(
                    f"position of {name}",
                    f"{err:.3e} m apart at q = {np.round(q, 4).tolist()} (tolerance {tol:.0e} m)",
                )
    return worst


def load_robot(
    urdf_path: str | Path | None = None,
    mjcf_path: str | Path | None = None,
    check: bool = True,
) -> Robot:
    """Load the robot from its URDF and MJCF files and check that they agree.

    Args:
        urdf_path: kinematic description for Pinocchio (default ``urdf/quadruped.urdf``).
        mjcf_path: MuJoCo description of the same robot (default ``models/robot.xml``).
        check: run :func:`check_agreement` (a few milliseconds).

    Raises:
        FileNotFoundError: when a file is missing.
        ModelMismatchError, ModelStructureError: when the files disagree or lack a part.
    """
    urdf = Path(urdf_path) if urdf_path is not None else paths.URDF_PATH
    mjcf = Path(mjcf_path) if mjcf_path is not None else paths.ROBOT_MJCF_PATH
    for p in (urdf, mjcf):
        if not p.is_file():
            raise FileNotFoundError(f"robot model file not found: {p}")
    pin_model = pin.buildModelFromUrdf(str(urdf))
    try:
        mj_model = mujoco.MjModel.from_xml_path(str(mjcf))
    except ValueError as exc:
        raise ModelStructureError(f"MuJoCo cannot load {mjcf}: {exc}") from exc
    if check:
        check_agreement(pin_model, mj_model)

    pin_joint = [_pin_joint_index(pin_model, n) for n in JOINT_NAMES]
    pin_q_ids = np.array([pin_model.idx_qs[j] for j in pin_joint])
    pin_v_ids = np.array([pin_model.idx_vs[j] for j in pin_joint])
    if not np.array_equal(pin_q_ids, np.arange(12)) or not np.array_equal(pin_v_ids, np.arange(12)):
        raise ModelStructureError(f"URDF joint order must be {JOINT_NAMES}")
    foot_frame_ids = np.array([pin_model.getFrameId(f) for f in FOOT_FRAMES])
    foot_geom = _mj_name_id(mj_model, mujoco.mjtObj.mjOBJ_GEOM, "FL_foot_geom")
    actuator_kp = np.array(
        [mj_model.actuator_gainprm[_mj_name_id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, n), 0] for n in JOINT_NAMES]
    )
    return Robot(
        urdf_path=urdf,
        mjcf_path=mjcf,
        pin_model=pin_model,
        q_min=pin_model.lowerPositionLimit[pin_q_ids].copy(),
        q_max=pin_model.upperPositionLimit[pin_q_ids].copy(),
        effort_limit=pin_model.effortLimit[pin_v_ids].copy(),
        velocity_limit=pin_model.velocityLimit[pin_v_ids].copy(),
        legs=tuple(_leg_geometry(pin_model, leg) for leg in LEG_NAMES),
        foot_radius=float(mj_model.geom_size[foot_geom, 0]),
        total_mass=float(sum(inertia.mass for inertia in pin_model.inertias)),
        actuator_kp=actuator_kp,
        pin_joint_ids=pin_q_ids,
        pin_foot_frame_ids=foot_frame_ids,
    )
