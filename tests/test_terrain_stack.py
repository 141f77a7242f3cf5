"""HeightfieldStack: many members' heightfields looked up together, bitwise as each one's own."""

from __future__ import annotations

import numpy as np
import pytest

from quadctl.errors import ConfigError
from quadctl.terrain import TerrainSpec, generate_terrain
from quadctl.terrain.stack import HeightfieldStack


def _terrain(kind: str, seed: int, **grid) -> object:
    return generate_terrain(TerrainSpec(kind=kind, seed=seed, level=4, **grid))


def _points(rng: np.random.Generator, k: int, p: int) -> tuple[np.ndarray, np.ndarray]:
    """World points over and beyond the default course (x in [-1, 13], |y| <= 1.5)."""
    return rng.uniform(-2.0, 14.0, (k, p)), rng.uniform(-2.0, 2.0, (k, p))


def test_members_read_their_own_heightfields_bitwise():
    stairs, blocks, slopes = _terrain("stairs_up", 1), _terrain("blocks", 2), _terrain("slopes", 3)
    narrow = _terrain("bumps", 4, half_width=1.0)  # another grid: looked up on its own
    members = [stairs, blocks, None, stairs, narrow, slopes]
    stack = HeightfieldStack(len(members))
    for i, hf in enumerate(members):
        stack.hold(i, hf)
    rng = np.random.default_rng(0)
    x, y = _points(rng, len(members), 200)
    # Grid points exactly, and points on the course's edges.
    x[:, :3], y[:, :3] = (1.0, -1.0, 13.0), (0.5, -1.5, 1.5)
    out = stack.heights_at(range(len(members)), x, y)
    assert out.shape == x.shape
    for r, hf in enumerate(members):
        expected = np.zeros(200) if hf is None else hf.heights_at(x[r], y[r])
        np.testing.assert_array_equal(out[r], expected)
    assert np.abs(out[0]).max() > 0.05 and np.abs(out[4]).max() > 0.0  # relief was read
    # A subset of the members, in any order.
    some = [5, 0, 4]
    np.testing.assert_array_equal(stack.heights_at(some, x[:3], y[:3]), [
        members[m].heights_at(x[r], y[r]) for r, m in enumerate(some)
    ])  # fmt: skip


def test_members_changing_terrain_reuse_slots_and_read_the_new_terrain():
    n = 4
    stack = HeightfieldStack(n)
    rng = np.random.default_rng(1)
    x, y = _points(rng, n, 50)
    terrains = [_terrain(kind, seed) for kind in ("stairs_down", "blocks") for seed in range(5)]
    for _ in range(40):  # many more distinct terrains than slots, as a curriculum's resets
        member = int(rng.integers(n))
        stack.hold(member, terrains[int(rng.integers(len(terrains)))])
        out = stack.heights_at(range(n), x, y)
        for r, hf in enumerate(stack.members):
            expected = np.zeros(50) if hf is None else hf.heights_at(x[r], y[r])
            np.testing.assert_array_equal(out[r], expected)
    stack.hold(0, None)  # back to flat ground
    assert not stack.heights_at([0], x[:1], y[:1]).any()


@pytest.mark.parametrize("member", [-1, 3, 1.0, True, "0"])
def test_bad_member_is_refused(member):
    stack = HeightfieldStack(3)
    with pytest.raises(ConfigError, match="member"):
        stack.hold(member, None)
    assert stack.members == [None, None, None]


@pytest.mark.parametrize("n", [0, -2, 1.5, True])
def test_bad_size_is_refused(n):
    with pytest.raises(ConfigError, match=r"HeightfieldStack\.n = .* allowed: an integer >= 1"):
        HeightfieldStack(n)
