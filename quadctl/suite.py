"""The terrain suite: the courses every controller is evaluated on and the curriculum trains on.

Each kind of :data:`quadctl.terrain.KINDS` at levels 1-5 (difficulty relative to the hip
height), on a course long enough that no trial or training episode walks off its end: 36 m along
+x (1.7 m/s for a 20 s episode), 5 m wide, a 2 m flat spawn pad, and a finish line 8 m from the
start (a trial that crosses it has completed the course). Evaluation rows use test seeds, the
fixed-gait search and training use training seeds, design choices validation seeds
(:mod:`quadctl.splits`).
"""

from __future__ import annotations

from quadctl.envs.config import EnvConfig, TerrainConfig
from quadctl.envs.curriculum import Curriculum
from quadctl.splits import split_seeds
from quadctl.terrain import KINDS, MIDDLE_LEVEL

#: Course extent [m]: x from X_MIN to X_MAX, |y| up to HALF_WIDTH; spawn pad and finish line.
X_MIN, X_MAX, HALF_WIDTH, PAD, FINISH = -1.0, 35.0, 2.5, 2.0, 8.0
#: The levels a suite evaluation reports.
SUITE_LEVELS: tuple[int, ...] = (1, 2, MIDDLE_LEVEL, 4, 5)
#: The row of the tuned fixed gait, the suite's reference for every ratio (quadctl.suite_report).
TUNED_ROW = "Tuned fixed gait"
#: The row of the calibrated CasADi gait (gaits/casadi/, examples/tune_gait.py --suite).
CASADI_ROW = "CasADi gait"
#: Training terrains of each kind and level in the curriculum's pool (a small pool, so the
#: generated heightfields stay cached).
CURRICULUM_SEEDS = 10


def suite_terrain(kind: str, level: int, seeds: tuple[int, ...]) -> TerrainConfig:
    """The suite's course of ``kind`` at ``level`` on terrain ``seeds``."""
    return TerrainConfig(
        world=None,
        kind=kind,
        level=level,
        seeds=seeds,
        x_min=X_MIN,
        x_max=X_MAX,
        half_width=HALF_WIDTH,
        pad=PAD,
        finish=FINISH,
    )


def curriculum_terrain(curriculum: Curriculum | None = None) -> TerrainConfig:
    """The suite's courses under a training curriculum (every kind, levels 0-5 by default)."""
    cur = curriculum if curriculum is not None else Curriculum(kinds=KINDS)
    return TerrainConfig(
        world=None,
        kind=cur.kinds[0],
        level=0,
        seeds=split_seeds("train", CURRICULUM_SEEDS),
        x_min=X_MIN,
        x_max=X_MAX,
        half_width=HALF_WIDTH,
        pad=PAD,
        finish=FINISH,
        curriculum=cur,
    )


def suite_env(base: EnvConfig, kind: str, level: int, seeds: tuple[int, ...], seconds: float) -> EnvConfig:
    """``base`` (its controller, action, observation) on the suite's course, for trials of ``seconds``."""
    return base.replace(terrain=suite_terrain(kind, level, seeds), episode_seconds=seconds + 1.0)
