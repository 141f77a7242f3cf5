"""Foothold heights from a terrain map: :class:`Footholds` (``EnvConfig.footholds``) and the
:class:`FootholdPlanner` that turns the map into a vertical offset of each foot target.

The gait's swing and stance lines are flat in the body frame: on a step the swing foot meets the
riser on its way down and the stance feet stand at the wrong heights. With a terrain map (what a
perceptive robot's elevation map gives; here the generated heightfield, a perfect map) each foot
target gets a vertical offset, per controller tick:

- a **stance** foot stands at the terrain height under it;
- a **swing** foot rises from its lift-off height (the terrain it stood on) to the higher of that
  and its landing height by ``lift`` of the swing, stays there until ``drop`` of the swing, and
  then moves to the landing height, on top of the gait's own swing curve (whose apex
  ``step_height`` is the clearance above the higher level);
- the landing height is the highest terrain within ``radius`` of the predicted landing point (a
  square of half side ``radius``, sampled at its centre and the middles of its sides): the foot
  now plus what its swing still travels over the ground, ``(1 - s) * step_length / duty_factor``
  along the trunk's heading at swing progress ``s`` (a stance foot: a whole swing ahead);
- every offset is taken relative to the mean of the four stance heights (a leg in swing counts
  with the height it lifted off from), so the trunk keeps its height above the ground the feet
  stand on, and is clipped to ``max_offset``.

The offsets enter the controller as :meth:`quadctl.controller.BaselineController.set_foot_lift`
(added to the foot targets in the body frame after the policy's residuals, before attitude
levelling). They are computed before each controller tick from the feet's positions as the
sensors measured them, the trunk's heading, and the controller's previous tick (swing flags and
leg phases), so the single and the batched environment (:class:`FootholdPlanner` over N
environments, the single one with N = 1) compute them with the same array operations and agree
bitwise. ``radius`` and ``max_offset`` are metres for quadctl's robot and scale with the hip
height for another.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadctl.errors import ConfigError
from quadctl.terrain import Heightfield
from quadctl.validation import require_float

#: Points sampled around a predicted landing point, in units of ``radius``: the centre, then the
#: middles of the square's four sides.
_LANDING_SAMPLES = np.array([(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)])
#: Points looked up per leg: the foot, then the landing samples.
POINTS_PER_LEG = 1 + len(_LANDING_SAMPLES)


@dataclass(frozen=True)
class Footholds:
    """Settings of the foothold heights (see the module docstring).

    Attributes:
        lift: fraction of the swing by which the foot has risen to the higher level, in (0, 1].
        drop: fraction of the swing from which it moves to the landing height, in [lift, 1).
        radius: half side of the square searched for the landing height [m], in [0, 0.5].
        max_offset: bound of each foot's offset [m], in (0, 0.5].
    """

    lift: float = 0.3
    drop: float = 0.75
    radius: float = 0.04
    max_offset: float = 0.1

    def __post_init__(self) -> None:
        owner = "Footholds"
        set_ = object.__setattr__
        set_(self, "lift", require_float(owner, "lift", self.lift, 0.0, 1.0, low_open=True))
        set_(self, "drop", require_float(owner, "drop", self.drop, 0.0, 1.0, high_open=True))
        if self.drop < self.lift:
            raise ConfigError(owner, "drop", self.drop, f"in [lift, 1) = [{self.lift}, 1)")
        set_(self, "radius", require_float(owner, "radius", self.radius, 0.0, 0.5, unit="m"))
        set_(self, "max_offset", require_float(owner, "max_offset", self.max_offset, 0.0, 0.5, low_open=True, unit="m"))

    def to_dict(self) -> dict:
        return {"lift": self.lift, "drop": self.drop, "radius": self.radius, "max_offset": self.max_offset}

    @classmethod
    def from_dict(cls, data: object) -> Footholds:
        """From a mapping of the fields (missing ones take their defaults); ``True`` or an empty
        mapping is the default."""
        if data is True:
            return cls()
        if not isinstance(data, dict):
            raise ConfigError(
                "EnvConfig", "footholds", data, "null, true or a mapping of lift, drop, radius, max_offset"
            )
        unknown = sorted(set(data) - {"lift", "drop", "radius", "max_offset"})
        if unknown:
            raise ConfigError("Footholds", unknown[0], data[unknown[0]], "one of lift, drop, radius, max_offset")
        return cls(**data)


class FootholdPlanner:
    """Foothold offsets of ``n`` environments' four feet (see the module docstring).

    Args:
        config: the settings.
        n: number of environments.
        scale: the robot's hip-height ratio to quadctl's robot (``radius`` and ``max_offset`` scale with it).
    """

    def __init__(self, config: Footholds, n: int, scale: float = 1.0) -> None:
        self.config = config
        self.radius = config.radius * scale
        self.max_offset = config.max_offset * scale
        self._samples = _LANDING_SAMPLES * self.radius
        #: (n, 4) terrain height each foot stands on (a swing foot: where it lifted off) [m].
        self.stance = np.zeros((n, 4))
        #: (n, 4) height each swing foot lifted off from [m].
        self.lift_off = np.zeros((n, 4))
        self._was_swing = np.zeros((n, 4), dtype=bool)
        self._started = np.zeros(n, dtype=bool)

    def reset(self, ids: Sequence[int] | np.ndarray) -> None:
        """Forget environments ``ids``: their next offsets start from the ground under their feet."""
        self._started[np.asarray(ids, dtype=np.intp)] = False

    def points(
        self,
        feet_xy: np.ndarray,
        swing: np.ndarray,
        leg_phase: np.ndarray,
        step_length: np.ndarray,
        duty: np.ndarray,
        cos_yaw: np.ndarray,
        sin_yaw: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) of the points to look up, each (n, 4 * POINTS_PER_LEG), leg-major: per leg
        the foot, then its landing samples.

        Args:
            feet_xy: (n, 4, 2) the feet's world positions [m] (as the sensors measured them).
            swing, leg_phase: (n, 4) the controller's last swing flags and leg phases.
            step_length, duty: (n,) its gait parameters.
            cos_yaw, sin_yaw: (n,) of the trunk's heading.
        """
        c, s = cos_yaw[:, None], sin_yaw[:, None]
        fx, fy = feet_xy[:, :, 0], feet_xy[:, :, 1]
        ahead = (1.0 - _progress(swing, leg_phase, duty)) * (step_length[:, None] / duty[:, None])
        lx, ly = fx + ahead * c, fy + ahead * s
        n = len(feet_xy)
        xs = np.empty((n, 4, POINTS_PER_LEG))
        ys = np.empty((n, 4, POINTS_PER_LEG))
        xs[:, :, 0], ys[:, :, 0] = fx, fy
        sx, sy = self._samples[:, 0], self._samples[:, 1]
        xs[:, :, 1:] = lx[:, :, None] + sx
        ys[:, :, 1:] = ly[:, :, None] + sy
        return xs.reshape(n, -1), ys.reshape(n, -1)

    def offsets(self, heights: np.ndarray, swing: np.ndarray, leg_phase: np.ndarray, duty: np.ndarray) -> np.ndarray:
        """The (n, 4) vertical offsets of the foot targets this tick [m], from the terrain heights
        at :meth:`points` (n, 4 * POINTS_PER_LEG) and the controller's last swing flags and leg
        phases; updates the stance and lift-off heights."""
        cfg = self.config
        h = heights.reshape(len(heights), 4, POINTS_PER_LEG)
        ground = h[:, :, 0]
        landing = h[:, :, 1:].max(axis=2)
        fresh = ~self._started[:, None]
        stance = np.where(fresh, ground, self.stance)
        took_off = swing & ~(self._was_swing & ~fresh)
        lift_off = np.where(took_off, stance, np.where(fresh, ground, self.lift_off))
        # A swing foot keeps the stance height it lifted off from: the reference stays put.
        stance = np.where(swing, stance, ground)
        progress = _progress(swing, leg_phase, duty)
        high = np.maximum(lift_off, landing)
        rising = lift_off + (high - lift_off) * np.minimum(progress / cfg.lift, 1.0)
        falling = high + (landing - high) * ((progress - cfg.drop) / (1.0 - cfg.drop))
        z = np.where(swing, np.where(progress < cfg.drop, rising, falling), stance)
        ref = (((stance[:, 0] + stance[:, 1]) + stance[:, 2]) + stance[:, 3]) * 0.25
        self.stance, self.lift_off, self._was_swing = stance, lift_off, swing.copy()
        self._started[:] = True
        return np.clip(z - ref[:, None], -self.max_offset, self.max_offset)


def _progress(swing: np.ndarray, leg_phase: np.ndarray, duty: np.ndarray) -> np.ndarray:
    """(n, 4) each leg's progress through its swing in [0, 1) (0 in stance)."""
    d = duty[:, None]
    return np.where(swing, (leg_phase - d) / (1.0 - d), 0.0)


def lookup(heightfield: Heightfield | None, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Terrain heights at world points (flat ground, 0, without a heightfield)."""
    if heightfield is None:
        return np.zeros(xs.shape)
    return heightfield.heights_at(xs, ys)
