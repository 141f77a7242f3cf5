"""What a terrain is: :class:`TerrainSpec` (kind, seed, level, extent) and the generated
:class:`Heightfield`, with the difficulty levels of every kind.

Difficulty is stated relative to the robot's nominal hip height ``h`` (0.17 m for quadctl's
robot), so a larger robot gets proportionally larger obstacles. Level 0 is flat for every kind;
levels 1-5 grow in difficulty; level 3 is the middle level.

=========== ================================================ =====================================
kind        what                                             level 1 .. 5
=========== ================================================ =====================================
bumps       smoothed noise (the reference project's terrain)  bumps 6-30 % of h, slopes 0.15-0.55
blocks      a grid of flat-topped blocks, sharp edges         block heights up to 8-40 % of h
stairs_up   flights of steps up, with landings                rise 15-55 % of h per step
stairs_down flights of steps down, from a high platform       rise 15-55 % of h per step
slopes      ramps up and down between plateaus                slope (rise over run) 0.08-0.40
=========== ================================================ =====================================

A course runs along +x from ``x_min``; the robot starts near x = 0 on a flat spawn pad of
``pad`` metres (``pad = 0`` keeps the 0.1 bumps exactly as they were generated). ``finish`` is
the course's finish line (x [m]): a trial that crosses it has completed the course; the terrain
goes on beyond it to ``x_max``, so a trial never walks off the end of its terrain.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from quadctl.errors import ConfigError, UnknownNameError
from quadctl.gait import GaitParams

#: Terrain kinds (see the module docstring).
KINDS: tuple[str, ...] = ("bumps", "blocks", "stairs_up", "stairs_down", "slopes")
#: Levels of every kind: 0 (flat) to 5.
LEVEL_RANGE: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
MIDDLE_LEVEL = 3


@dataclass(frozen=True)
class TerrainLevel:
    """Roughness of one level of the bumps: bump height over hip height, steepest slope."""

    bump_frac: float
    max_slope: float


#: Levels of the bumps.
LEVELS: dict[int, TerrainLevel] = {
    0: TerrainLevel(0.0, 0.0),
    1: TerrainLevel(0.06, 0.15),
    2: TerrainLevel(0.12, 0.25),
    3: TerrainLevel(0.18, 0.35),
    4: TerrainLevel(0.23, 0.45),
    5: TerrainLevel(0.30, 0.55),
}
#: Per kind and level, the kind's difficulty parameter: for blocks the largest block height and for
#: stairs the rise of a step, both over hip height; for slopes the slope (rise over run).
KIND_LEVELS: dict[str, dict[int, float]] = {
    "bumps": {k: v.bump_frac for k, v in LEVELS.items()},
    "blocks": {0: 0.0, 1: 0.08, 2: 0.16, 3: 0.24, 4: 0.32, 5: 0.40},
    "stairs_up": {0: 0.0, 1: 0.15, 2: 0.25, 3: 0.35, 4: 0.45, 5: 0.55},
    "stairs_down": {0: 0.0, 1: 0.15, 2: 0.25, 3: 0.35, 4: 0.45, 5: 0.55},
    "slopes": {0: 0.0, 1: 0.08, 2: 0.16, 3: 0.24, 4: 0.32, 5: 0.40},
}
DEFAULT_LEVEL = 4
HARDEST_LEVEL = max(LEVEL_RANGE)

#: Geometry of the generated kinds [m] (ranges are drawn per seed).
BLOCK_SIZE = (0.25, 0.6)
STAIR_TREAD = (0.26, 0.34)
STAIR_STEPS = (3, 6)
STAIR_LANDING = (0.8, 1.6)
RAMP_LENGTH = (1.0, 2.5)
PLATEAU_LENGTH = (0.8, 2.0)


@dataclass(frozen=True)
class TerrainSpec:
    """Which terrain to generate.

    Attributes:
        seed: random seed of the terrain.
        level: difficulty level, 0-5 (see the module docstring).
        kind: one of :data:`KINDS`.
        hip_height: the robot's nominal hip height the difficulty is relative to [m].
        x_min, x_max: extent along the walking direction [m].
        half_width: half extent across [m].
        resolution: grid spacing [m].
        edge_fade: width of the border over which the bumps fade to the floor [m].
        pad: length of the flat spawn pad from ``x_min`` [m] (0: none).
        finish: the course's finish line [m] (x), or None for no finish line.
    """

    seed: int = 0
    level: int = DEFAULT_LEVEL
    kind: str = "bumps"
    hip_height: float = GaitParams.body_height
    x_min: float = -1.0
    x_max: float = 13.0
    half_width: float = 1.5
    resolution: float = 0.025
    edge_fade: float = 0.3
    pad: float = 0.0
    finish: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise UnknownNameError("terrain kind", str(self.kind), KINDS)
        if self.level not in LEVEL_RANGE or isinstance(self.level, bool):
            raise UnknownNameError("terrain level", str(self.level), [str(k) for k in LEVEL_RANGE])
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) or self.seed < 0:
            raise ConfigError("TerrainSpec", "seed", self.seed, "integer >= 0")
        if not self.x_max - self.x_min > 2 * self.edge_fade + self.pad:
            raise ConfigError(
                "TerrainSpec",
                "x_max",
                self.x_max,
                f"> x_min + pad + 2 edge_fade = {self.x_min + self.pad + 2 * self.edge_fade}",
            )
        for name in ("hip_height", "half_width", "resolution"):
            if not getattr(self, name) > 0:
                raise ConfigError("TerrainSpec", name, getattr(self, name), "> 0 m")
        if not self.pad >= 0:
            raise ConfigError("TerrainSpec", "pad", self.pad, ">= 0 m")
        if self.finish is not None and not self.x_min + self.pad < self.finish < self.x_max:
            raise ConfigError(
                "TerrainSpec", "finish", self.finish, f"None or in ({self.x_min + self.pad}, {self.x_max}) m"
            )

    @property
    def difficulty(self) -> float:
        """The kind's difficulty parameter at this level (see :data:`KIND_LEVELS`)."""
        return KIND_LEVELS[self.kind][self.level]

    @property
    def bump_height(self) -> float:
        """Largest height of the bumps above the floor [m] (bumps only; 0 for other kinds)."""
        return LEVELS[self.level].bump_frac * self.hip_height if self.kind == "bumps" else 0.0

    @property
    def max_height(self) -> float:
        """An upper bound of the terrain's height [m] that does not depend on the seed: the
        heightfield's elevation scale (0 for flat ground)."""
        d = self.difficulty
        if d == 0.0:
            return 0.0
        length = self.x_max - self.x_min
        if self.kind == "bumps":
            return self.bump_height
        if self.kind == "blocks":
            return d * self.hip_height
        if self.kind in ("stairs_up", "stairs_down"):
            return d * self.hip_height * int(np.ceil(length / STAIR_TREAD[0]))
        return d * RAMP_LENGTH[1]  # slopes: at most one ramp above the floor

    @property
    def shape(self) -> tuple[int, int]:
        """(nrow, ncol): rows along y, columns along x (MuJoCo's heightfield layout)."""
        ncol = round((self.x_max - self.x_min) / self.resolution) + 1
        nrow = round(2 * self.half_width / self.resolution) + 1
        return nrow, ncol

    def x_coords(self) -> np.ndarray:
        """(ncol,) x of each column [m]."""
        return self.x_min + np.arange(self.shape[1]) * self.resolution


class Heightfield(NamedTuple):
    """Generated terrain.

    Attributes:
        heights: (nrow, ncol) heights above the floor [m]; row ``i`` at
            ``y = -half_width + i * resolution``, column ``j`` at ``x = x_min + j * resolution``.
        spec: the spec it was generated from.
        max_slope: steepest slope between neighbouring grid points (a step edge counts as its
            rise over one grid spacing).
    """

    heights: np.ndarray
    spec: TerrainSpec
    max_slope: float

    def height_at(self, x: float, y: float) -> float:
        """Bilinear height at world (x, y) [m]; 0 outside the heightfield (the floor)."""
        s = self.spec
        u = (x - s.x_min) / s.resolution
        v = (y + s.half_width) / s.resolution
        nrow, ncol = self.heights.shape
        if not (0 <= u <= ncol - 1 and 0 <= v <= nrow - 1):
            return 0.0
        j, i = min(int(u), ncol - 2), min(int(v), nrow - 2)
        fu, fv = u - j, v - i
        h = self.heights
        return float(
            (1 - fv) * ((1 - fu) * h[i, j] + fu * h[i, j + 1]) + fv * ((1 - fu) * h[i + 1, j] + fu * h[i + 1, j + 1])
        )

    def heights_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:meth:`height_at` of many points: bilinear heights at world (x, y) [m], of their
        shape; 0 outside the heightfield. Finite coordinates only."""
        return bilinear_heights(self.spec, self.heights.shape, lambda i, j: self.heights[i, j], x, y)

    def max_height_near(self, x: float, y: float, radius: float) -> float:
        """Largest height within a square of half side ``radius`` around (x, y) [m]."""
        s = self.spec
        j0 = max(int((x - radius - s.x_min) / s.resolution), 0)
        j1 = max(int(np.ceil((x + radius - s.x_min) / s.resolution)) + 1, 0)
        i0 = max(int((y - radius + s.half_width) / s.resolution), 0)
        i1 = max(int(np.ceil((y + radius + s.half_width) / s.resolution)) + 1, 0)
        patch = self.heights[i0:i1, j0:j1]
        return float(patch.max()) if patch.size else 0.0

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) lies over the generated terrain (not the floor beyond it)."""
        s = self.spec
        return s.x_min <= x <= s.x_max and -s.half_width <= y <= s.half_width


def bilinear_heights(
    grid: TerrainSpec, shape: tuple[int, int], corners: Callable[[np.ndarray, np.ndarray], np.ndarray], x, y
) -> np.ndarray:
    """Bilinear heights at world points (x, y) [m] (arrays of one shape) on the (nrow, ncol)
    ``shape`` grid of ``grid`` (its ``x_min``, ``half_width`` and ``resolution``); 0 outside it.
    ``corners(i, j)`` gives the grid heights at row and column indices of the points' shape: the
    one formula of :meth:`Heightfield.heights_at` and
    :meth:`quadctl.terrain.stack.HeightfieldStack.heights_at`, so that they agree bitwise."""
    u = (np.asarray(x, dtype=float) - grid.x_min) / grid.resolution
    v = (np.asarray(y, dtype=float) + grid.half_width) / grid.resolution
    nrow, ncol = shape
    inside = (u >= 0) & (u <= ncol - 1) & (v >= 0) & (v <= nrow - 1)
    j = np.minimum(np.clip(u, 0, ncol - 1).astype(np.intp), ncol - 2)
    i = np.minimum(np.clip(v, 0, nrow - 1).astype(np.intp), nrow - 2)
    fu, fv = u - j, v - i
    out = (1 - fv) * ((1 - fu) * corners(i, j) + fu * corners(i, j + 1)) + fv * (
        (1 - fu) * corners(i + 1, j) + fu * corners(i + 1, j + 1)
    )
    return np.where(inside, out, 0.0)


def surface_slope(heights: np.ndarray, resolution: float, work: tuple[np.ndarray, np.ndarray] | None = None) -> float:
    """Steepest slope between neighbouring grid points (rise over run) of the (nrow, ncol)
    ``heights`` [m] on a grid of ``resolution`` [m].

    Args:
        work: buffers of shapes (nrow, ncol - 1) and (nrow - 1, ncol) for the differences along
            x and y, for a caller that measures many surfaces of one shape (fresh arrays when
            None; the result is the same).
    """
    if heights.size == 0:
        return 0.0
    dx, dy = (None, None) if work is None else work
    dx = np.subtract(heights[:, 1:], heights[:, :-1], out=dx)
    dy = np.subtract(heights[1:], heights[:-1], out=dy)
    # max |d| as max(max d, -min d): exact, without a third array.
    gx = max(dx.max(initial=0.0), -dx.min(initial=0.0)) / resolution
    gy = max(dy.max(initial=0.0), -dy.min(initial=0.0)) / resolution
    return float(max(gx, gy))
