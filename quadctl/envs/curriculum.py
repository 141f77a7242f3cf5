"""The terrain curriculum: which terrain kind and level each episode of a training environment gets.

legged_gym's rule, on quadctl's courses (:class:`Curriculum` holds its settings, in
``TerrainConfig.curriculum``; :class:`CurriculumState` one environment's levels):

- each episode draws a terrain kind from ``kinds`` (uniformly, or in proportion to ``weights``:
  legged_gym's ``terrain_proportions``) and walks that kind at its current level (every
  environment starts each kind at a level drawn from 0 .. ``start_level``);
- at the end of the episode, measured along the course (+x, simulated time), the kind's level is
  **promoted** by one when the robot walked more than ``promote_fraction`` of its course's
  segment (from the start to the finish line), and **demoted** by one when it walked less than
  ``demote_fraction`` of what its nominal gait covers in the episode's length (a fall ends the
  episode early and short, so it demotes);
- a robot promoted past the top level is sent to a level drawn uniformly from all levels, which
  keeps the hardest level from filling up with robots that have solved it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from quadctl.errors import ConfigError
from quadctl.terrain import HARDEST_LEVEL, KINDS
from quadctl.validation import require_choice, require_float, require_float_tuple, require_int


@dataclass(frozen=True)
class Curriculum:
    """Settings of the terrain curriculum (see the module docstring).

    Attributes:
        kinds: the terrain kinds drawn from (each of :data:`quadctl.terrain.KINDS`, once).
        weights: None (each kind equally often), or one weight >= 0 per kind: kind ``i`` is drawn
            with probability ``weights[i] / sum(weights)``.
        max_level: the top level (<= 5).
        start_level: levels at the first episode are drawn from 0 .. start_level.
        promote_fraction: of the course segment (start to finish line) walked to go up a level.
        demote_fraction: of the nominal gait's distance in an episode below which it goes down.
    """

    kinds: tuple[str, ...] = KINDS
    weights: tuple[float, ...] | None = None
    max_level: int = HARDEST_LEVEL
    start_level: int = 2
    promote_fraction: float = 0.5
    demote_fraction: float = 0.5

    def __post_init__(self) -> None:
        owner = "Curriculum"
        kinds = (self.kinds,) if isinstance(self.kinds, str) else tuple(self.kinds)
        if not kinds:
            raise ConfigError(owner, "kinds", self.kinds, f"a non-empty subset of {list(KINDS)}")
        for k in kinds:
            require_choice("terrain kind", k, KINDS)
        if len(set(kinds)) != len(kinds):
            raise ConfigError(owner, "kinds", list(kinds), "each kind at most once (weights set how often it is drawn)")
        object.__setattr__(self, "kinds", kinds)
        if self.weights is not None:
            weights = require_float_tuple(owner, "weights", self.weights, len(kinds), 0.0)
            if sum(weights) <= 0.0:
                raise ConfigError(owner, "weights", self.weights, f"{len(kinds)} numbers >= 0, not all 0")
            object.__setattr__(self, "weights", weights)
        object.__setattr__(self, "max_level", require_int(owner, "max_level", self.max_level, 1, HARDEST_LEVEL))
        object.__setattr__(self, "start_level", require_int(owner, "start_level", self.start_level, 0, self.max_level))
        for name in ("promote_fraction", "demote_fraction"):
            object.__setattr__(self, name, require_float(owner, name, getattr(self, name), 0.0, 10.0))

    def to_dict(self) -> dict:
        d = {
            "kinds": list(self.kinds),
            "max_level": self.max_level,
            "start_level": self.start_level,
            "promote_fraction": self.promote_fraction,
            "demote_fraction": self.demote_fraction,
        }
        if self.weights is not None:  # written only when set: records without it stay as they were
            d["weights"] = list(self.weights)
        return d

    def draw_kind(self, rng: np.random.Generator) -> str:
        """One episode's terrain kind."""
        if self.weights is None:
            return self.kinds[int(rng.integers(len(self.kinds)))]
        w = np.asarray(self.weights)
        return self.kinds[int(rng.choice(len(self.kinds), p=w / w.sum()))]


@dataclass
class CurriculumState:
    """One environment's levels per kind, and the episode in progress.

    Attributes:
        levels: the current level of each kind.
        kind: the kind of the episode in progress (None before the first).
    """

    levels: dict[str, int] = field(default_factory=dict)
    kind: str | None = None

    @classmethod
    def start(cls, curriculum: Curriculum, rng: np.random.Generator) -> CurriculumState:
        """Fresh levels, each drawn from 0 .. ``start_level``."""
        return cls({k: int(rng.integers(curriculum.start_level + 1)) for k in curriculum.kinds})

    def end_episode(
        self, curriculum: Curriculum, distance: float, segment: float, gait_distance: float, rng: np.random.Generator
    ) -> None:
        """Update the level of the episode's kind from the distance walked [m] along the course.

        Args:
            distance: distance walked in the episode [m].
            segment: the course's segment, start to finish line [m].
            gait_distance: what the nominal gait covers in the episode's length [m].
        """
        if self.kind is None:
            return
        level = self.levels[self.kind]
        if distance > curriculum.promote_fraction * segment:
            level += 1
        elif distance < curriculum.demote_fraction * gait_distance:
            level -= 1
        if level > curriculum.max_level:
            level = int(rng.integers(curriculum.max_level + 1))
        self.levels[self.kind] = max(level, 0)

    def next_episode(self, curriculum: Curriculum, rng: np.random.Generator) -> tuple[str, int]:
        """Draw the next episode's kind; returns it with its level."""
        self.kind = curriculum.draw_kind(rng)
        return self.kind, self.levels[self.kind]


def mean_levels(states: Iterable[CurriculumState | None], kinds: Sequence[str]) -> dict[str, float]:
    """The mean current level of each of ``kinds`` over the environments' curriculum states (those
    not started yet, None, left out; NaN for every kind when none has started)."""
    started = [s for s in states if s is not None]
    return {k: float(np.mean([s.levels[k] for s in started])) if started else float("nan") for k in kinds}
