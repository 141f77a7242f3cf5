"""Terrain generation, world building and the committed world files."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadctl import paths
from quadctl.errors import UnknownNameError
from quadctl.terrain import DEFAULT_LEVEL, LEVELS, TerrainSpec, generate_terrain, surface_slope
from quadctl.worlds import build_world, load_world


def test_default_level_is_at_least_as_rough_as_the_reference():
    hf = generate_terrain(TerrainSpec(seed=12, level=DEFAULT_LEVEL))
    hip = hf.spec.hip_height
    assert hf.heights.max() == pytest.approx(0.23 * hip, rel=1e-6)
    assert 0.40 <= hf.max_slope <= 0.45 + 1e-6


@pytest.mark.parametrize("level", sorted(LEVELS))
def test_levels_respect_their_bump_height_and_slope(level):
    hf = generate_terrain(TerrainSpec(seed=1, level=level))
    assert hf.heights.min() >= 0.0
    assert hf.heights.max() <= LEVELS[level].bump_frac * hf.spec.hip_height + 1e-12
    assert surface_slope(hf.heights, hf.spec.resolution) <= LEVELS[level].max_slope + 1e-6


def test_terrain_is_seeded_and_seeds_differ():
    a = generate_terrain(TerrainSpec(seed=5))
    b = generate_terrain(TerrainSpec(seed=5, x_max=13.0))
    c = generate_terrain(TerrainSpec(seed=6))
    np.testing.assert_array_equal(a.heights, b.heights)
    assert np.abs(a.heights - c.heights).max() > 0.01


def test_terrain_fades_to_the_floor_at_its_border():
    h = generate_terrain(TerrainSpec(seed=2)).heights
    assert np.abs(h[0]).max() == 0 and np.abs(h[-1]).max() == 0
    assert np.abs(h[:, 0]).max() == 0 and np.abs(h[:, -1]).max() == 0


def test_unknown_level_lists_valid_levels():
    with pytest.raises(UnknownNameError, match="0, 1, 2, 3, 4, 5"):
        TerrainSpec(level=9)


def test_built_world_matches_the_heightfield_by_ray_casting():
    world = build_world(seed=3)
    model = world.model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rng = np.random.default_rng(0)
    geomid = np.zeros(1, np.int32)
    for x, y in rng.uniform([1.0, -1.0], [11.0, 1.0], size=(50, 2)):
        dist = mujoco.mj_ray(model, data, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
        # MuJoCo triangulates each cell; bilinear interpolation differs from it by a little.
        assert 1.0 - dist == pytest.approx(world.heightfield.height_at(x, y), abs=2e-3)


def test_world_options_disable_auto_reset():
    for world in (build_world(seed=0), load_world(paths.WORLD_FLAT_PATH), load_world(paths.WORLD_TRAIN_PATH)):
        assert world.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_AUTORESET
        assert world.model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL


def test_committed_training_world_holds_seed_zero_at_the_default_level():
    world = load_world(paths.WORLD_TRAIN_PATH)
    expected = generate_terrain(TerrainSpec(seed=0, level=DEFAULT_LEVEL)).heights
    np.testing.assert_allclose(world.heightfield.heights, expected, atol=1e-7)


def test_only_robot_terrain_contacts(robot):
    world = build_world(seed=0)
    m = world.model
    for g1 in range(m.ngeom):
        for g2 in range(g1 + 1, m.ngeom):
            collide = (m.geom_contype[g1] & m.geom_conaffinity[g2]) or (m.geom_contype[g2] & m.geom_conaffinity[g1])
            if collide:
                bodies = {m.geom_bodyid[g1], m.geom_bodyid[g2]}
                assert 0 in bodies  # one of the pair is world geometry (floor or terrain)
