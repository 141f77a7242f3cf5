"""Terrain generation, world building and the committed world files."""

from __future__ import annotations

import hashlib
import itertools
import json

import mujoco
import numpy as np
import pytest
from conftest import load_script

from quadctl import paths
from quadctl.errors import ModelStructureError, UnknownNameError
from quadctl.robot import load_robot
from quadctl.suite import suite_terrain
from quadctl.terrain import DEFAULT_LEVEL, KINDS, LEVEL_RANGE, LEVELS, TerrainSpec, generate_terrain, surface_slope
from quadctl.worlds import build_world, load_world, set_terrain, world_for_robot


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
    # Two generations, not the cache's one object twice.
    a = generate_terrain.__wrapped__(TerrainSpec(seed=5))
    b = generate_terrain.__wrapped__(TerrainSpec(seed=5))
    c = generate_terrain(TerrainSpec(seed=6))
    assert a is not b
    np.testing.assert_array_equal(a.heights, b.heights)
    assert np.abs(a.heights - c.heights).max() > 0.01


def test_terrain_fades_to_the_floor_at_its_border():
    h = generate_terrain(TerrainSpec(seed=2)).heights
    assert np.abs(h[0]).max() == 0 and np.abs(h[-1]).max() == 0
    assert np.abs(h[:, 0]).max() == 0 and np.abs(h[:, -1]).max() == 0


#: sha256 (first 16 hex digits) of the heights of each kind on the rough world's extent (level
#: 3, seed 7) and on the suite's course (level 5, test seed 30002), and of the training preset's
#: bumps (level 4, seed 0): every recorded figure was made on these fields (numpy pinned in
#: constraints.txt), so a faster generator must give the same bits.
TERRAIN_DIGESTS = {
    ("bumps", "rough"): "7c66423eadff50da",
    ("bumps", "suite"): "01d22d34bc68e610",
    ("blocks", "rough"): "cd6ef46e17d6c3c9",
    ("blocks", "suite"): "d26b1a2f0c536520",
    ("stairs_up", "rough"): "7e735cd10d48e846",
    ("stairs_up", "suite"): "f8832f097d83a9bb",
    ("stairs_down", "rough"): "1258b771ee8333cd",
    ("stairs_down", "suite"): "fdb210e41879aad4",
    ("slopes", "rough"): "b5b34363564902f5",
    ("slopes", "suite"): "01df5f7081e42c27",
    ("bumps", "rough L4"): "185e5a5d33f9d9f3",
}


@pytest.mark.parametrize(("kind", "extent"), sorted(TERRAIN_DIGESTS))
def test_generated_terrain_keeps_its_bits(kind, extent):
    if extent == "suite":
        spec = suite_terrain(kind, 5, (0,)).spec(30002)
    else:
        spec = TerrainSpec(kind=kind, level=4 if extent == "rough L4" else 3, seed=0 if extent == "rough L4" else 7)
    heights = generate_terrain.__wrapped__(spec).heights  # generated here, not a cached field
    assert hashlib.sha256(heights.tobytes()).hexdigest()[:16] == TERRAIN_DIGESTS[kind, extent]


@pytest.mark.parametrize("shape", [(7, 9), (1, 6), (6, 1), (1, 1)])
def test_surface_slope_is_the_steepest_neighbour_difference_with_or_without_buffers(shape):
    heights = np.random.default_rng(3).normal(0.0, 0.05, shape)
    heights[-1, -1] -= 0.4  # the steepest differences go downhill: |d| must count them
    reference = (
        max(np.abs(np.diff(heights, axis=1)).max(initial=0.0), np.abs(np.diff(heights, axis=0)).max(initial=0.0))
        / 0.025
    )
    work = (np.full((shape[0], shape[1] - 1), np.nan), np.full((shape[0] - 1, shape[1]), np.nan))
    assert surface_slope(heights, 0.025) == reference
    assert surface_slope(heights, 0.025, work) == reference
    assert surface_slope(heights, 0.025, work) == reference  # the buffers' old values do not matter
    if shape == (1, 1):
        assert reference == 0.0


def test_bench_terrain_section_times_every_kind_on_both_extents(tmp_path):
    """``benchmarks/bench.py --sections terrain`` writes one generation time per kind and extent (no
    target asserted: speed is the benchmark's to report)."""
    bench = load_script("benchmarks/bench.py")
    out = tmp_path / "bench.json"
    assert bench.main(["--sections", "terrain", "--repeats", "1", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    keys = {f"{prefix}terrain_ms_{kind}" for kind in KINDS for prefix in ("", "suite_")}
    assert keys <= set(result) and all(result[k] > 0 for k in keys)
    assert result["sections"] == ["terrain"] and set(result["runs"]) == keys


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


# ----------------------------------------------------------------------------- the terrain suite
SUITE = dict(x_min=-1.0, x_max=20.0, half_width=2.0, pad=2.0, finish=8.0)


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_is_seeded_and_different_per_seed(kind):
    # Two generations, not the cache's one object twice.
    a = generate_terrain.__wrapped__(TerrainSpec(seed=5, level=3, kind=kind, **SUITE)).heights
    b = generate_terrain.__wrapped__(TerrainSpec(seed=5, level=3, kind=kind, **SUITE)).heights
    assert a is not b
    c = generate_terrain(TerrainSpec(seed=6, level=3, kind=kind, **SUITE)).heights
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0.005


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_has_a_flat_spawn_pad_and_fits_its_elevation_scale(kind):
    for level in LEVEL_RANGE:
        spec = TerrainSpec(seed=2, level=level, kind=kind, **SUITE)
        h = generate_terrain(spec).heights
        pad = h[:, spec.x_coords() < spec.x_min + spec.pad]
        assert pad.size and pad.max() == pad.min(), (kind, level)  # flat where the robot spawns
        assert h.min() >= 0.0 and h.max() <= spec.max_height + 1e-12
        if level == 0:
            assert h.max() == 0.0


def _difficulty_measure(kind: str, h: np.ndarray, resolution: float) -> float:
    """What gets harder with the level: the largest rise between neighbouring cells for the stepped
    kinds, the steepest sustained slope for slopes, the largest height for the bumps."""
    if kind == "bumps":
        return float(h.max())
    if kind == "slopes":
        return float(np.median(np.abs(np.diff(h[0])[np.abs(np.diff(h[0])) > 0])) / resolution)
    return float(np.abs(np.diff(h, axis=1)).max())


@pytest.mark.parametrize("kind", KINDS)
def test_levels_are_monotone_in_difficulty_relative_to_the_hip_height(kind):
    measures = []
    for level in LEVEL_RANGE[1:]:
        spec = TerrainSpec(seed=4, level=level, kind=kind, **SUITE)
        measures.append(_difficulty_measure(kind, generate_terrain(spec).heights, spec.resolution))
    assert all(a < b for a, b in itertools.pairwise(measures)), measures
    # Stated relative to the hip height: a twice as tall robot gets twice the rise.
    spec = TerrainSpec(seed=4, level=3, kind=kind, **SUITE)
    tall = TerrainSpec(seed=4, level=3, kind=kind, hip_height=2 * spec.hip_height, **SUITE)
    assert tall.max_height == pytest.approx(2 * spec.max_height if kind != "slopes" else spec.max_height)
    if kind not in ("slopes", "bumps"):  # a slope is a ratio; the bumps' shape is searched per height
        assert generate_terrain(tall).heights.max() == pytest.approx(2 * generate_terrain(spec).heights.max())


def test_stairs_rise_by_the_level_and_go_the_right_way():
    for kind, sign in (("stairs_up", 1.0), ("stairs_down", -1.0)):
        spec = TerrainSpec(seed=3, level=3, kind=kind, **SUITE)
        profile = generate_terrain(spec).heights[0]
        steps = np.diff(profile)[np.diff(profile) != 0]
        np.testing.assert_allclose(steps, sign * 0.35 * spec.hip_height)  # every riser, one direction
        assert len(steps) >= 10


def test_a_world_holds_every_terrain_up_to_its_elevation_scale():
    tall = TerrainSpec(seed=1, level=5, kind="stairs_up", **SUITE)
    world = build_world(spec=TerrainSpec(seed=1, level=1, kind="bumps", **SUITE), elevation=tall.max_height)
    set_terrain(world.model, generate_terrain(tall))  # fits
    small = build_world(spec=TerrainSpec(seed=1, level=1, kind="bumps", **SUITE))
    with pytest.raises(ModelStructureError, match="elevation scale"):
        set_terrain(small.model, generate_terrain(tall))


def test_bad_world_files_are_refused_with_the_file_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="a directory, not a world XML file"):
        load_world(tmp_path)
    binary = tmp_path / "world.xml"
    binary.write_bytes(b"\x00\xff\x10garbage")
    with pytest.raises(ModelStructureError, match=r"world\.xml is not a MuJoCo world"):
        load_world(binary)
    floorless = tmp_path / "floorless.xml"
    floorless.write_text(f'<mujoco><include file="{paths.ROBOT_MJCF_PATH}"/></mujoco>')
    with pytest.raises(ModelStructureError, match=r"floorless\.xml has no ground"):
        load_world(floorless)


def test_level_zero_generated_terrain_is_flat_ground_that_resets_and_walks():
    from quadctl.envs import EnvConfig, TerrainConfig, make_env
    from quadctl.evaluation import run_trial, zero_policy

    env = make_env(EnvConfig(terrain=TerrainConfig(world=None, level=0, seeds=(1, 2)), episode_seconds=3.0))
    trial = run_trial(env, zero_policy(env), seconds=2.0, seed=0, terrain_seed=2)
    assert not trial.fell and trial.distance > 0.3
    assert env.sim.heightfield.heights.max() == 0.0


def _same_model(a: mujoco.MjModel, b: mujoco.MjModel) -> bool:
    fields = ("body_pos", "body_quat", "body_mass", "geom_size", "geom_friction", "jnt_range", "actuator_gainprm")
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in fields) and np.array_equal(
        a.hfield_data, b.hfield_data
    )


def test_a_world_given_quadctls_robot_is_the_world_without_one(robot):
    for level in (0, 3):
        assert _same_model(build_world(seed=7, level=level, robot=robot).model, build_world(seed=7, level=level).model)
    assert world_for_robot("train", robot).source == load_world(paths.WORLD_TRAIN_PATH).source


def test_worlds_hold_a_robot_whose_mjcf_is_generated(robot):
    from quadctl.robots import builtin_spec

    gen = load_robot(builtin_spec("quadctl").replace(name="gen", mjcf=None, trunk_body=None, hip_height=0.2))
    world = build_world(seed=2, level=3, robot=gen)
    assert mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_SENSOR, "RR_foot_touch") >= 0
    assert world.heightfield.spec.hip_height == 0.2  # the terrain is relative to this robot's hip height
    flat = world_for_robot("flat", gen)
    assert flat.heightfield is None and mujoco.mj_name2id(flat.model, mujoco.mjtObj.mjOBJ_BODY, gen.trunk_body) >= 0
    train = world_for_robot("train", gen)
    assert train.heightfield.spec.seed == 0 and train.heightfield.spec.hip_height == 0.2
    with pytest.raises(ModelStructureError, match=r"no body 'base_link'.*robot 'gen'"):
        load_world(paths.WORLD_FLAT_PATH, gen)  # quadctl's world file holds quadctl's robot, not this one
