"""The terrain height scan a perceptive policy sees: :class:`HeightScan` (``EnvConfig.height_scan``).

A grid of points around the trunk, fixed in its heading frame (x forward along the trunk's yaw,
y to the left, level: roll and pitch do not tilt the grid), as the elevation map of a robot with a
depth camera or lidar gives it (legged_gym's ``measured_heights``). Each entry is the terrain
height at one point relative to where the ground would be under a trunk standing at the nominal
hip height (hip height above the foot centres, plus the foot radius)::

    value = clip(terrain_height(point) - (trunk_z - standing_height), -clip, clip)    [m]

so flat ground under a trunk at the nominal height reads 0 everywhere, a step up ahead reads its
rise, and a trunk that sags reads the sag. The points are metres for quadctl's robot and scale
with the leg reach for another robot (as ``residual_scale``); ``standing_height`` is the robot's
nominal hip height plus its foot radius. Heights are the generated heightfield's, interpolated
bilinearly (:meth:`quadctl.terrain.Heightfield.heights_at`): a perfect map, no noise, no occlusion.

The scan's entries end the observation, after the layout's own entries (and the command and the
gait parameters), points in x-major order: ``(x[0], y[0]), (x[0], y[1]), ...``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadctl.errors import ConfigError
from quadctl.terrain import Heightfield
from quadctl.terrain.stack import HeightfieldStack
from quadctl.validation import require_float, require_float_tuple

#: Default grid for quadctl's robot [m]: 13 points from 0.15 m behind the trunk to 0.45 m ahead,
#: every 5 cm (a stair tread is 26-34 cm), on three lines: under the right feet, the trunk, the left feet.
DEFAULT_SCAN_X: tuple[float, ...] = tuple(round(-0.15 + 0.05 * i, 2) for i in range(13))
DEFAULT_SCAN_Y: tuple[float, ...] = (-0.1, 0.0, 0.1)
#: Largest number of scan points.
MAX_SCAN_POINTS = 400


@dataclass(frozen=True)
class HeightScan:
    """Settings of the height scan (see the module docstring).

    Attributes:
        x: offsets of the grid's rows along the trunk's heading [m], each in [-2, 2].
        y: offsets of its columns to the left [m], each in [-2, 2].
        clip: bound of each entry's magnitude [m], in (0, 5].
    """

    x: tuple[float, ...] = DEFAULT_SCAN_X
    y: tuple[float, ...] = DEFAULT_SCAN_Y
    clip: float = 0.5

    def __post_init__(self) -> None:
        owner = "HeightScan"
        x = require_float_tuple(owner, "x", self.x, low=-2.0, high=2.0, unit="m")
        y = require_float_tuple(owner, "y", self.y, low=-2.0, high=2.0, unit="m")
        for name, values in (("x", x), ("y", y)):
            if not values:
                raise ConfigError(owner, name, values, "at least one offset in [-2, 2] m")
        if len(x) * len(y) > MAX_SCAN_POINTS:
            raise ConfigError(owner, "x, y", (len(x), len(y)), f"at most {MAX_SCAN_POINTS} points in all")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "clip", require_float(owner, "clip", self.clip, 0.0, 5.0, low_open=True, unit="m"))

    @property
    def size(self) -> int:
        """Number of entries (points)."""
        return len(self.x) * len(self.y)

    def points(self, scale: float = 1.0) -> np.ndarray:
        """(size, 2) the grid's points in the heading frame [m], x-major, times ``scale``."""
        gx, gy = np.meshgrid(np.asarray(self.x), np.asarray(self.y), indexing="ij")
        return np.stack([gx.ravel(), gy.ravel()], axis=1) * scale

    def to_dict(self) -> dict:
        return {"x": list(self.x), "y": list(self.y), "clip": self.clip}

    @classmethod
    def from_dict(cls, data: object) -> HeightScan:
        """From a mapping of the fields (missing ones take their defaults); ``True`` or an empty
        mapping is the default scan."""
        if data is True:
            return cls()
        if not isinstance(data, dict):
            raise ConfigError("EnvConfig", "height_scan", data, "null, true or a mapping of x, y, clip")
        unknown = sorted(set(data) - {"x", "y", "clip"})
        if unknown:
            raise ConfigError("HeightScan", unknown[0], data[unknown[0]], "one of x, y, clip")
        return cls(**data)


def scan_geometry(scan: HeightScan | None, reach_scale: float, hip_height: float, foot_radius: float):
    """An environment's (points, standing height) for ``scan``: the grid scaled with the robot's
    leg reach, (size, 2) [m] (None without a scan), and the trunk's height above flat ground when
    standing at the nominal hip height [m]."""
    return (None if scan is None else scan.points(reach_scale)), hip_height + foot_radius


def scan_heights(
    heightfield: Heightfield | None,
    points: np.ndarray,
    body_pos: np.ndarray,
    yaw: float,
    standing_height: float,
    clip: float,
) -> np.ndarray:
    """The (P,) scan entries (see the module docstring) for the trunk at ``body_pos`` (3,) with
    heading ``yaw`` [rad], at ``points`` (P, 2) of the heading frame [m]; flat ground (height 0)
    without a heightfield. :func:`scan_heights_of` gives many environments' scans, bitwise alike."""
    bx, by, bz = body_pos.tolist()
    wx, wy = _world_points(points, bx, by, math.cos(yaw), math.sin(yaw))
    ground = np.zeros(len(points)) if heightfield is None else heightfield.heights_at(wx, wy)
    return np.clip(ground - (bz - standing_height), -clip, clip)


def scan_heights_of(
    maps: HeightfieldStack,
    members: Sequence[int],
    points: np.ndarray,
    body_pos: np.ndarray,
    yaws: Sequence[float],
    standing_height: float,
    clip: float,
) -> np.ndarray:
    """The (k, P) scans of ``members`` (k,) of ``maps`` with trunks at ``body_pos`` (k, 3) and
    headings ``yaws`` (k,) [rad]: row ``r`` is :func:`scan_heights` of member ``members[r]``'s
    heightfield, bitwise (the same operations, on arrays, and the heading's cosine and sine from
    :mod:`math`, as there)."""
    c = np.array([math.cos(y) for y in yaws])[:, None]
    s = np.array([math.sin(y) for y in yaws])[:, None]
    wx, wy = _world_points(points, body_pos[:, 0:1], body_pos[:, 1:2], c, s)
    ground = maps.heights_at(members, wx, wy)
    return np.clip(ground - (body_pos[:, 2:3] - standing_height), -clip, clip)


def _world_points(points: np.ndarray, bx, by, c, s) -> tuple[np.ndarray, np.ndarray]:
    """World (x, y) of heading-frame ``points`` (P, 2) for trunks at (bx, by) with heading
    cosine ``c`` and sine ``s`` (scalars, or (k, 1) columns for k trunks)."""
    px, py = points[:, 0], points[:, 1]
    return bx + (c * px - s * py), by + (s * px + c * py)
