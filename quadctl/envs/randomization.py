"""Domain randomisation and perturbations of the walking environments: :class:`Randomization`.

Per episode (drawn at reset from the environment's generator, in a fixed order, so an episode is
a function of its reset seed), written into the environment's own MuJoCo model and restored to
the nominal values first:

- contact friction of the feet (the feet's geoms carry priority, so theirs is the contact's);
- the mass (and inertia) of every link, a mass added to the trunk, and a shift of the trunk's
  centre of mass;
- the servos' stiffness (kp) and torque limit (the back-EMF damping scales with the torque limit:
  a weaker motor at the same no-load speed);
- an action latency in policy steps (the action applied is the one given that many steps before);
- observation noise (uniform, per component, the "proprio" layout's scales times ``obs_noise``);
- pushes: every ``push_interval`` simulated seconds the trunk's velocity changes by a horizontal
  kick of ``push_speed`` (along the trunk's lateral axis with ``push_lateral``, else any direction).

A range ``(a, a)`` fixes a value: the perturbation tests of a deployable policy are
``Randomization``\\ s of single values (``PERTURBATIONS``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any, NamedTuple

import mujoco
import numpy as np

from quadctl.errors import ConfigError, reject_unknown_fields
from quadctl.sim import Simulation
from quadctl.validation import require_bool, require_float, require_int

#: Base noise scales of the "proprio" observation's groups (legged_gym / MuJoCo Playground values).
NOISE_SCALES: dict[str, float] = {"gravity": 0.05, "gyro": 0.2, "velocity": 0.1, "q": 0.01, "dq": 1.5}


def _range(owner: str, name: str, value: Any, low: float, high: float) -> tuple[float, float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ConfigError(owner, name, value, f"(low, high) within [{low:g}, {high:g}]")
    a = require_float(owner, f"{name}[0]", value[0], low, high)
    b = require_float(owner, f"{name}[1]", value[1], low, high)
    if a > b:
        raise ConfigError(owner, name, value, "low <= high")
    return a, b


@dataclass(frozen=True)
class Randomization:
    """Ranges of the per-episode randomisation (see the module docstring; scales are factors of
    the nominal value, ``trunk_mass`` a fraction of the trunk's nominal mass).

    Attributes:
        friction: scale of the feet's sliding friction.
        link_mass: scale of every link's mass and inertia.
        trunk_mass: added trunk mass, as a fraction of its nominal mass.
        com_offset: largest shift of the trunk's centre of mass along each axis [m].
        servo_gain: scale of the servos' kp.
        torque_limit: scale of the servos' torque limit (and back-EMF damping).
        latency_steps: action latency in policy steps, an integer range (inclusive).
        obs_noise: observation-noise level (0: none; 1: the base scales of ``NOISE_SCALES``).
        push_interval: simulated seconds between pushes [s], or None for none.
        push_speed: magnitude of a push's velocity change [m/s].
        push_lateral: push along the trunk's lateral axis (either way) instead of a random
            horizontal direction.
    """

    friction: tuple[float, float] = (1.0, 1.0)
    link_mass: tuple[float, float] = (1.0, 1.0)
    trunk_mass: tuple[float, float] = (0.0, 0.0)
    com_offset: float = 0.0
    servo_gain: tuple[float, float] = (1.0, 1.0)
    torque_limit: tuple[float, float] = (1.0, 1.0)
    latency_steps: tuple[int, int] = (0, 0)
    obs_noise: float = 0.0
    push_interval: float | None = None
    push_speed: tuple[float, float] = (0.0, 0.0)
    push_lateral: bool = False

    def __post_init__(self) -> None:
        o = "Randomization"
        set_ = object.__setattr__
        set_(self, "friction", _range(o, "friction", self.friction, 0.01, 10.0))
        set_(self, "link_mass", _range(o, "link_mass", self.link_mass, 0.1, 10.0))
        set_(self, "trunk_mass", _range(o, "trunk_mass", self.trunk_mass, -0.9, 10.0))
        set_(self, "com_offset", require_float(o, "com_offset", self.com_offset, 0.0, 0.2, unit="m"))
        set_(self, "servo_gain", _range(o, "servo_gain", self.servo_gain, 0.05, 10.0))
        set_(self, "torque_limit", _range(o, "torque_limit", self.torque_limit, 0.05, 10.0))
        lat = self.latency_steps
        if isinstance(lat, (str, bytes)) or not isinstance(lat, (tuple, list)) or len(lat) != 2:
            raise ConfigError(o, "latency_steps", lat, "(low, high) integers in [0, 10]")
        lo, hi = (require_int(o, f"latency_steps[{i}]", v, 0, 10) for i, v in enumerate(lat))
        if lo > hi:
            raise ConfigError(o, "latency_steps", lat, "low <= high")
        set_(self, "latency_steps", (lo, hi))
        set_(self, "obs_noise", require_float(o, "obs_noise", self.obs_noise, 0.0, 10.0))
        if self.push_interval is not None:
            set_(self, "push_interval", require_float(o, "push_interval", self.push_interval, 0.0, low_open=True))
        set_(self, "push_speed", _range(o, "push_speed", self.push_speed, 0.0, 10.0))
        set_(self, "push_lateral", require_bool(o, "push_lateral", self.push_lateral))

    def hardest(self) -> Randomization:
        """The hard corner of these ranges, as single values: feet friction, servo gain and
        torque limit at their low ends; link and trunk mass, latency and push speed at their high
        ends. The centre-of-mass shift, observation noise and the pushes' timing and direction
        are drawn as configured. What a policy trained under these ranges meets at their worst
        (a validation condition derived from the training box, not a test condition)."""
        low, high = (lambda r: (r[0], r[0])), (lambda r: (r[1], r[1]))
        return replace(
            self,
            friction=low(self.friction),
            link_mass=high(self.link_mass),
            trunk_mass=high(self.trunk_mass),
            servo_gain=low(self.servo_gain),
            torque_limit=low(self.torque_limit),
            latency_steps=high(self.latency_steps),
            push_speed=high(self.push_speed),
        )

    def to_dict(self) -> dict[str, Any]:
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v) for f in fields(self)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Randomization:
        if not isinstance(data, dict):
            raise ConfigError("EnvConfig", "randomization", data, "a mapping of Randomization fields")
        reject_unknown_fields("Randomization", (f.name for f in fields(cls)), data)
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in data.items()})


#: The perturbations a deployable policy is tested under, each alone and all together.
PERTURBATIONS: dict[str, Randomization] = {
    "nominal": Randomization(),
    "friction x0.3": Randomization(friction=(0.3, 0.3)),
    "trunk mass +30%": Randomization(trunk_mass=(0.3, 0.3)),
    "servo gain -30%": Randomization(servo_gain=(0.7, 0.7)),
    "latency 40 ms": Randomization(latency_steps=(2, 2)),
    "lateral pushes 0.5 m/s every 3 s": Randomization(push_interval=3.0, push_speed=(0.5, 0.5), push_lateral=True),
    "all together": Randomization(
        friction=(0.3, 0.3),
        trunk_mass=(0.3, 0.3),
        servo_gain=(0.7, 0.7),
        latency_steps=(2, 2),
        push_interval=3.0,
        push_speed=(0.5, 0.5),
        push_lateral=True,
    ),
}


class EpisodeDraw(NamedTuple):
    """One episode's randomised values."""

    friction: float
    link_mass: float
    trunk_mass: float
    com_offset: tuple[float, float, float]
    servo_gain: float
    torque_limit: float
    latency: int


class Perturbed:
    """One environment's randomisation: its model's nominal values, the episode's draw, the action
    queue of the latency and the push schedule.

    Args:
        sim: the environment's simulation (its model is changed in place).
        config: the ranges.
    """

    def __init__(self, sim: Simulation, config: Randomization) -> None:
        self.sim = sim
        self.config = config
        m = sim.model
        robot = sim.robot
        self._trunk = sim.trunk_id
        self._bodies = np.array([b for b in range(1, m.nbody) if _is_robot_body(m, b, self._trunk)])
        self._feet = np.array([_id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot_geom") for leg in robot_legs(robot)])
        joints = [_id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot_joints(robot)]
        self._act = np.array([_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in robot_joints(robot)])
        self._dofs = np.array([int(m.jnt_dofadr[j]) for j in joints])
        self._nominal = {
            "friction": m.geom_friction[self._feet, 0].copy(),
            "mass": m.body_mass.copy(),
            "inertia": m.body_inertia.copy(),
            "ipos": m.body_ipos[self._trunk].copy(),
            "kp": m.actuator_gainprm[self._act, 0].copy(),
            "forcerange": m.actuator_forcerange[self._act].copy(),
            "damping": m.dof_damping[self._dofs].copy(),
        }
        self.draw: EpisodeDraw | None = None
        self._queue: list[Any] = []
        self._next_push = math.inf

    def reset(self, rng: np.random.Generator, zero_action: Any, time: float) -> EpisodeDraw:
        """Draw and apply the episode's values (call before the simulation's reset, then
        :meth:`start` once the robot has settled)."""
        c = self.config
        d = EpisodeDraw(
            friction=float(rng.uniform(*c.friction)),
            link_mass=float(rng.uniform(*c.link_mass)),
            trunk_mass=float(rng.uniform(*c.trunk_mass)),
            com_offset=tuple(float(v) for v in rng.uniform(-c.com_offset, c.com_offset, 3)),
            servo_gain=float(rng.uniform(*c.servo_gain)),
            torque_limit=float(rng.uniform(*c.torque_limit)),
            latency=int(rng.integers(c.latency_steps[0], c.latency_steps[1] + 1)),
        )
        m, nom = self.sim.model, self._nominal
        m.geom_friction[self._feet, 0] = nom["friction"] * d.friction
        scale = np.ones(m.nbody)
        scale[self._bodies] = d.link_mass
        scale[self._trunk] *= 1.0 + d.trunk_mass
        m.body_mass[:] = nom["mass"] * scale
        m.body_inertia[:] = nom["inertia"] * scale[:, None]
        m.body_ipos[self._trunk] = nom["ipos"] + np.array(d.com_offset)
        kp = nom["kp"] * d.servo_gain
        m.actuator_gainprm[self._act, 0] = kp
        m.actuator_biasprm[self._act, 1] = -kp
        m.actuator_forcerange[self._act] = nom["forcerange"] * d.torque_limit
        m.dof_damping[self._dofs] = nom["damping"] * d.torque_limit
        self.draw = d
        self._queue = [zero_action] * d.latency
        self.start(time)
        return d

    def start(self, time: float) -> None:
        """The episode starts at simulated ``time`` [s]: the first push is due one interval later."""
        c = self.config
        self._next_push = math.inf if c.push_interval is None else time + c.push_interval

    def delayed(self, action: Any) -> Any:
        """The action to apply now: ``action`` itself without latency, else the one given
        ``latency`` steps before (zero actions at the start of the episode)."""
        if not self._queue:
            return action
        self._queue.append(action)
        return self._queue.pop(0)

    def push(self, rng: np.random.Generator) -> bool:
        """Kick the trunk if a push is due (call before each policy step's physics)."""
        if self.sim.time < self._next_push:
            return False
        c = self.config
        speed = float(rng.uniform(*c.push_speed))
        if c.push_lateral:
            sign = 1.0 if rng.random() < 0.5 else -1.0
            lateral = self.sim.data.xmat[self._trunk].reshape(3, 3)[:, 1]
            direction = sign * np.array([lateral[0], lateral[1], 0.0])
            direction /= max(float(np.hypot(direction[0], direction[1])), 1e-9)
        else:
            angle = float(rng.uniform(-math.pi, math.pi))
            direction = np.array([math.cos(angle), math.sin(angle), 0.0])
        self.sim.data.qvel[0:3] += speed * direction
        self._next_push += c.push_interval
        return True

    def noise(self, rng: np.random.Generator, scales: np.ndarray) -> np.ndarray:
        """Uniform observation noise of the given per-component scales (times ``obs_noise``)."""
        return rng.uniform(-1.0, 1.0, scales.shape) * (scales * self.config.obs_noise)


def _id(m: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(m, kind, name)
    if i < 0:
        from quadctl.errors import ModelStructureError

        raise ModelStructureError(f"the randomised model has no {kind.name[6:].lower()} named {name!r}")
    return i


def robot_joints(robot: Any) -> tuple[str, ...]:
    """The robot's 12 joint (and servo) names (its own when it has them, else quadctl's)."""
    names = getattr(robot, "joint_names", None)
    if names:
        return tuple(names)
    from quadctl.robot import JOINT_NAMES

    return JOINT_NAMES


def robot_legs(robot: Any) -> tuple[str, ...]:
    """The robot's leg names (its own when it has them, else quadctl's)."""
    names = getattr(robot, "leg_names", None)
    if names:
        return tuple(names)
    from quadctl.robot import LEG_NAMES

    return LEG_NAMES


def _is_robot_body(m: mujoco.MjModel, body: int, trunk: int) -> bool:
    while body > 0:
        if body == trunk:
            return True
        body = int(m.body_parentid[body])
    return False
