"""Which terrain each episode of an environment walks: :class:`TerrainSchedule`.

One per environment (the single environment and every member of the batched one): at each reset
it picks the episode's terrain (a requested seed, else one drawn from the pool; with a
curriculum, also the kind and level, see :mod:`quadctl.envs.curriculum`), writes it into the
environment's MuJoCo model when it changed, and remembers it. The draws come from the
environment's own random generator, in a fixed order (curriculum, then seed), so an episode is a
function of the reset seed.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from quadctl.envs.config import EnvConfig
from quadctl.envs.curriculum import CurriculumState
from quadctl.errors import ConfigError
from quadctl.gait import GaitParams
from quadctl.sim import Simulation
from quadctl.terrain import TerrainSpec, generate_terrain
from quadctl.worlds import set_terrain


class TerrainSchedule:
    """The terrain of each episode of one environment of ``config`` (levels relative to
    ``hip_height``, the robot's nominal hip height [m]; the curriculum's demotion scale from
    ``nominal_speed``, the speed of the environment's controller's nominal gait [m/s]).

    Attributes:
        spec: the terrain of the episode in progress (None on a world file).
        curriculum: the environment's curriculum state (None without a curriculum).
    """

    def __init__(
        self,
        config: EnvConfig,
        owner: str,
        hip_height: float = GaitParams.body_height,
        *,
        nominal_speed: float,
    ) -> None:
        self.config = config
        self.owner = owner
        #: The robot's nominal hip height [m]: terrain levels are relative to it.
        self.hip_height = hip_height
        self.spec: TerrainSpec | None = None
        self.curriculum: CurriculumState | None = None
        seconds = config.episode_seconds if config.episode_steps is None else config.episode_steps * config.policy_dt
        #: What the controller's nominal gait covers in one episode [m] (the curriculum's demotion
        #: scale).
        self.gait_distance = nominal_speed * seconds

    @property
    def seed(self) -> int | None:
        """The terrain seed of the episode in progress (None on a world file)."""
        return None if self.spec is None else self.spec.seed

    def next_episode(
        self, rng: np.random.Generator, options: dict[str, Any], distance: float | None
    ) -> TerrainSpec | None:
        """Choose the next episode's terrain.

        Args:
            rng: the environment's random generator.
            options: the reset options (``terrain_seed`` picks a generated terrain).
            distance: how far the episode that just ended walked along +x [m], or None when there
                was none (the curriculum's promotion and demotion use it).
        """
        terrain = self.config.terrain
        if not terrain.generated:
            if "terrain_seed" in options:
                raise ConfigError(
                    self.owner,
                    "reset options['terrain_seed']",
                    options["terrain_seed"],
                    "none for an environment built on one world file (give terrain seeds to choose terrains)",
                )
            return None
        kind, level = terrain.kind, terrain.level
        cur = terrain.curriculum
        if cur is not None:
            if self.curriculum is None:
                self.curriculum = CurriculumState.start(cur, rng)
            elif distance is not None:
                self.curriculum.end_episode(cur, distance, float(terrain.finish), self.gait_distance, rng)
            kind, level = self.curriculum.next_episode(cur, rng)
        if "terrain_seed" in options:
            seed = int(options["terrain_seed"])
        else:
            # Drawn only when no terrain is asked for, so that a requested terrain's start
            # perturbation does not depend on the pool size.
            seed = terrain.seeds[int(rng.integers(len(terrain.seeds)))]
        return terrain.spec(seed, kind, level, self.hip_height)

    def apply(self, sim: Simulation, spec: TerrainSpec | None) -> None:
        """Make ``spec`` the terrain of ``sim`` (generated and written only when it changed)."""
        if spec is not None and spec != self.spec:
            hf = generate_terrain(spec)
            set_terrain(sim.model, hf)
            sim.heightfield = hf
        self.spec = spec
