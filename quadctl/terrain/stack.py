"""Many environments' terrain maps looked up together: :class:`HeightfieldStack`.

The batched environment reads its members' heightfields every tick (the height scan, the foothold
heights). Each member has its own heightfield, so a lookup per member costs a dozen small NumPy
calls times the number of members. The stack keeps the members' heights in one
(n, nrow, ncol) array and looks up all members' points with one set of array operations, the
formula of :meth:`quadctl.terrain.Heightfield.heights_at` (:func:`quadctl.terrain.spec.bilinear_heights`),
so every member's heights are bitwise what its own heightfield gives.

Members often walk the same terrain (generated terrains are cached and shared), so the stack
holds each distinct heightfield once, in a slot that the members reading it share
(:meth:`HeightfieldStack.hold` says which heightfield a member reads from now; a slot no member
reads any more is reused). Members without a heightfield (flat ground) read 0; members on another
grid than the first one held (another extent or resolution) are looked up by their own
heightfield.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from quadctl.errors import ConfigError
from quadctl.terrain.spec import Heightfield, bilinear_heights


def _grid(hf: Heightfield) -> tuple:
    s = hf.spec
    return (hf.heights.shape, s.x_min, s.half_width, s.resolution)


class HeightfieldStack:
    """The heightfields of ``n`` members, looked up together (see the module docstring).

    Args:
        n: number of members.
    """

    def __init__(self, n: int) -> None:
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError("HeightfieldStack", "n", n, "an integer >= 1")
        self.n = n
        #: The heightfield each member reads from (None: flat ground).
        self.members: list[Heightfield | None] = [None] * n
        self._heights: np.ndarray | None = None  # (n, nrow, ncol) slots, allocated at the first hold
        self._grid: tuple | None = None
        self._spec = None  # the first held heightfield's spec: the slots' grid
        self._held: list[Heightfield | None] = [None] * n  # per slot: the heightfield it holds
        self._readers = np.zeros(n, dtype=np.int64)  # per slot: members reading it
        self._slot = np.full(n, -1, dtype=np.intp)  # per member: its slot, -1 when not stacked

    def hold(self, member: int, heightfield: Heightfield | None) -> None:
        """From now on member ``member`` reads ``heightfield`` (None: flat ground)."""
        if isinstance(member, bool) or not isinstance(member, (int, np.integer)) or not 0 <= member < self.n:
            raise ConfigError("HeightfieldStack.hold", "member", member, f"an integer in [0, {self.n})")
        if heightfield is self.members[member]:
            return
        old = self._slot[member]
        if old >= 0:
            self._readers[old] -= 1
            if self._readers[old] == 0:
                self._held[old] = None
        self.members[member] = heightfield
        self._slot[member] = -1
        if heightfield is None:
            return
        if self._heights is None:
            # np.zeros leaves untouched slots unbacked: memory grows with the distinct terrains held.
            self._heights = np.zeros((self.n, *heightfield.heights.shape))
            self._grid, self._spec = _grid(heightfield), heightfield.spec
        if _grid(heightfield) != self._grid:
            return
        slot = next((k for k, hf in enumerate(self._held) if hf is heightfield), None)
        if slot is None:
            slot = self._held.index(None)  # n slots for n members: one is free
            self._held[slot] = heightfield
            self._heights[slot] = heightfield.heights
        self._readers[slot] += 1
        self._slot[member] = slot

    def heights_at(self, members: Sequence[int] | np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Terrain heights of ``members`` (k,) at their world points ``x``, ``y`` (k, P) [m]:
        row ``r`` is ``members[r]``'s heightfield's :meth:`Heightfield.heights_at` bitwise (0
        without a heightfield)."""
        ids = np.asarray(members, dtype=np.intp)
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        out = np.zeros(x.shape)
        slots = self._slot[ids]
        stacked = slots >= 0
        if stacked.any():
            rows = np.flatnonzero(stacked)
            slot = slots[rows][:, None]
            h = self._heights
            out[rows] = bilinear_heights(self._spec, h.shape[1:], lambda i, j: h[slot, i, j], x[rows], y[rows])
        for r in np.flatnonzero(~stacked):
            hf = self.members[ids[r]]
            if hf is not None:
                out[r] = hf.heights_at(x[r], y[r])
        return out
