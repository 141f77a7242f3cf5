"""Reward terms of the walking environments, their weights and the named reward sets.

Each term is logged as ``info["reward/<term>"]``; the reward is their sum (see
:meth:`quadctl.envs.QuadrupedWalkEnv.step`). Two families: the reference design's forward-walking
terms (forward speed, lateral speed, contact-phase match, attitude, alive, fall), and, in an
environment with velocity commands, the tracking terms of MuJoCo Playground's joystick task
(:func:`tracking_terms`: exp(-error^2 / sigma) for the body-frame velocity and the yaw rate,
penalties on vertical speed, roll and pitch rates and tilt, and legged_gym's and Playground's
stand-still penalty on the joints' distance from the standing pose while the command is zero, and
a linear penalty on the trunk's horizontal speed then) with the contact, alive and fall terms.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import SimpleNamespace

import numpy as np

from quadctl.errors import ConfigError, UnknownNameError


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms.

    Attributes:
        forward: per m/s of forward (world x) trunk velocity, averaged over the policy step.
        lateral: per m/s of |lateral velocity| (negative: a penalty).
        contact_match: per leg whose contact matches its gait phase (swing without contact,
            stance with contact).
        contact_mismatch: per leg whose contact does not (negative).
        stability: per deg^2 of roll^2 + pitch^2 + yaw^2 (negative), as the reference computes it.
        alive: per step survived.
        forward_cap: forward velocity above which the forward term stops growing [m/s]; None for
            no cap (the reference).
        fall: added once on the step that ends the episode by a fall (tilt limit) (negative).
        tracking_lin: weight of exp(-|v_cmd,xy - v_body,xy|^2 / tracking_sigma) (command envs).
        tracking_yaw: weight of exp(-(yaw_rate_cmd - w_z)^2 / tracking_sigma) (command envs).
        tracking_sigma: the tracking terms' scale [(m/s)^2, (rad/s)^2].
        lin_vel_z: per (m/s)^2 of body vertical speed (negative; command envs).
        ang_vel_xy: per (rad/s)^2 of roll and pitch rates (negative; command envs).
        orientation: per unit of |gravity_xy|^2 in the body frame, sin^2 of the tilt (negative;
            command envs).
        stand_still: per rad of sum_j |q_j - q_standing,j| while the command in force is the zero
            command (negative; command envs). The velocity terms barely see a slow creep (5 cm in
            10 s is 0.005 m/s); this asks a robot told to stand to hold its standing pose.
        stand_speed: per m/s of horizontal trunk speed |v_body,xy| while the command in force is
            the zero command (negative; command envs). Linear, so a slow creep costs in
            proportion to its speed, where the tracking kernel's loss grows with its square
            (0.005 m/s: 2.5e-4 of the kernel's 1.0).
    """

    forward: float = 2000.0
    lateral: float = -2.0
    contact_match: float = 0.2
    contact_mismatch: float = -0.5
    stability: float = -2.0
    alive: float = 0.0
    forward_cap: float | None = None
    fall: float = 0.0
    tracking_lin: float = 0.0
    tracking_yaw: float = 0.0
    tracking_sigma: float = 0.1
    lin_vel_z: float = 0.0
    ang_vel_xy: float = 0.0
    orientation: float = 0.0
    stand_still: float = 0.0
    stand_speed: float = 0.0

    def __post_init__(self) -> None:
        if not (
            isinstance(self.tracking_sigma, (int, float))
            and not isinstance(self.tracking_sigma, bool)
            and math.isfinite(self.tracking_sigma)
            and self.tracking_sigma > 0
        ):
            raise ConfigError("RewardWeights", "tracking_sigma", self.tracking_sigma, "> 0 (m/s)^2")
        for name in (
            "forward",
            "lateral",
            "contact_match",
            "contact_mismatch",
            "stability",
            "alive",
            "fall",
            "tracking_lin",
            "tracking_yaw",
            "lin_vel_z",
            "ang_vel_xy",
            "orientation",
            "stand_still",
            "stand_speed",
        ):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)):
                raise ConfigError("RewardWeights", name, value, "a finite number")
        cap = self.forward_cap
        if cap is not None and not (
            isinstance(cap, (int, float)) and not isinstance(cap, bool) and math.isfinite(cap) and cap > 0
        ):
            raise ConfigError("RewardWeights", "forward_cap", cap, "None or > 0 m/s")

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The weight names, in declaration order."""
        return tuple(f.name for f in fields(cls))


REWARD_SETS: dict[str, RewardWeights] = {
    # The reference project's dense reward.
    "reference": RewardWeights(),
    # The same terms with the forward term scaled to the size of the others, tilt penalised less
    # harshly and a bonus for staying up: it rewards speed without drowning the balance terms.
    "balanced": RewardWeights(forward=20.0, lateral=-4.0, stability=-0.01, alive=1.0),
    # The reference terms with the forward term capped at 1 m/s (Froude 0.6 at the default hip
    # height) and a fall penalty of 25 steps at the cap: the reference reward grows without bound
    # with speed, and a policy trained on it ran at 1.7-1.9 m/s and fell on 5-20 % of unseen
    # terrains; this one asks for a speed that is enough and for never falling.
    "robust": RewardWeights(forward_cap=1.0, fall=-50_000.0),
    # "robust" with the cap at 1.5 m/s (Froude 1.35): for the terrain suite, where the strongest
    # fixed gait already walks about 1 m/s on easy ground, so a cap there would forbid beating it.
    "suite": RewardWeights(forward_cap=1.5, fall=-50_000.0),
    # Velocity-command tracking (MuJoCo Playground's joystick terms, sigma scaled to this robot's
    # speeds), the reference's contact-phase match, and a fall penalty of 100 steps of tracking.
    "tracking": RewardWeights(
        forward=0.0,
        lateral=0.0,
        stability=0.0,
        tracking_lin=1.0,
        tracking_yaw=0.5,
        tracking_sigma=0.1,
        lin_vel_z=-2.0,
        ang_vel_xy=-0.05,
        orientation=-2.0,
        contact_match=0.05,
        contact_mismatch=-0.05,
        fall=-150.0,
    ),
}


def tracking_terms(
    w: RewardWeights,
    command: np.ndarray,
    velocity_body: np.ndarray,
    gyro: np.ndarray,
    gravity_body: np.ndarray,
    n_match: np.ndarray,
    fell: np.ndarray,
    q: np.ndarray,
    q_standing: np.ndarray,
) -> dict[str, np.ndarray]:
    """The tracking family's terms for n environments, (n,) arrays, in the order they are summed.

    Args:
        command: (n, 3) commands in force (vx, vy [m/s], yaw rate [rad/s]), body frame.
        velocity_body: (n, 3) trunk linear velocity in the body frame [m/s].
        gyro: (n, 3) trunk angular velocity in the body frame [rad/s].
        gravity_body: (n, 3) unit gravity direction in the body frame.
        n_match: (n,) legs whose contact matches their gait phase.
        fell: (n,) the step ends the episode by a fall.
        q: (n, 12) joint positions [rad]. q_standing: (12,) the robot's standing pose [rad].
    """
    ex = command[:, 0] - velocity_body[:, 0]
    ey = command[:, 1] - velocity_body[:, 1]
    ez = command[:, 2] - gyro[:, 2]
    sigma = w.tracking_sigma
    vz = velocity_body[:, 2]
    standing = (command == 0.0).all(axis=1)
    return {
        "reward/tracking_lin": w.tracking_lin * np.exp(-(ex * ex + ey * ey) / sigma),
        "reward/tracking_yaw": w.tracking_yaw * np.exp(-(ez * ez) / sigma),
        "reward/lin_vel_z": w.lin_vel_z * (vz * vz),
        "reward/ang_vel_xy": w.ang_vel_xy * (gyro[:, 0] * gyro[:, 0] + gyro[:, 1] * gyro[:, 1]),
        "reward/orientation": w.orientation
        * (gravity_body[:, 0] * gravity_body[:, 0] + gravity_body[:, 1] * gravity_body[:, 1]),
        "reward/stand_still": w.stand_still * np.where(standing, np.abs(q - q_standing).sum(axis=1), 0.0),
        "reward/stand_speed": w.stand_speed
        * np.where(
            standing,
            np.sqrt(velocity_body[:, 0] * velocity_body[:, 0] + velocity_body[:, 1] * velocity_body[:, 1]),
            0.0,
        ),
        "reward/contact": (w.contact_match * n_match + w.contact_mismatch * (4 - n_match)).astype(float),
        "reward/alive": np.full(len(n_match), w.alive, dtype=float),
        "reward/fall": np.where(fell, w.fall, 0.0),
    }


def stack_weights(members: Sequence[RewardWeights]) -> SimpleNamespace:
    """The weights of N environments as one object with :class:`RewardWeights`' attribute names,
    each an (N,) float64 array, so that the (N,) reward expressions (:func:`tracking_terms`, the
    batched environment's) take them as they take one set's numbers. ``forward_cap`` is None when
    no member has a cap, else +inf where a member has none (``vx > inf`` is never true)."""
    stacked = {
        name: np.array([getattr(w, name) for w in members], dtype=float)
        for name in RewardWeights.field_names()
        if name != "forward_cap"
    }
    caps = [w.forward_cap for w in members]
    stacked["forward_cap"] = (
        None if all(c is None for c in caps) else np.array([math.inf if c is None else c for c in caps], dtype=float)
    )
    return SimpleNamespace(**stacked)


def reward_weights(name: str, overrides: dict[str, float] | None = None) -> RewardWeights:
    """The named set's weights with per-term overrides (unknown names raise :class:`UnknownNameError`)."""
    if name not in REWARD_SETS:
        raise UnknownNameError("reward set", name, REWARD_SETS)
    weights = REWARD_SETS[name]
    if not overrides:
        return weights
    known = RewardWeights.field_names()
    for key in overrides:
        if key not in known:
            raise UnknownNameError("reward weight", key, sorted(known))
    return RewardWeights(**{**weights.__dict__, **overrides})
