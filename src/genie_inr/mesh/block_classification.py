"""Which blocks of the narrow band's grid can hold the zero level set, and which need their true values.

The steps of :class:`~genie_inr.mesh.NarrowBandMesher` on (nb, nb, nb) arrays of blocks:

1. **Coarse test** (:func:`active_blocks`): a block is *inactive* when all 8 corners have the same
   sign and ``|f| > lipschitz * half-diagonal`` (no point of the block is then closer to the surface
   than the nearest corner allows, for a field with that Lipschitz bound).
2. **Upper neighbours** (:func:`blocks_with_upper_neighbours`): the cells of an active block read the
   lowest nodes of its upper neighbours too, so those get their values as well.
3. **Certificate** (:func:`certified_signs`): for flying edges, which reads values only on edges whose
   ends differ in sign, an inactive upper neighbour keeps its constant where the computed nodes one step
   below it keep its sign with room to spare (:data:`SIGN_CERTIFICATE_CELLS`).
4. **Repair** (:func:`activate_crossed_neighbours`): an active block whose face has a sign change
   activates its inactive neighbour, until no crossing touches an inactive block.

:class:`ComputedBlocks` records, as the field pass writes values, which blocks hold true values and
their signs, so that repair and marching cubes' mask (:func:`~genie_inr.mesh.block_marching.crossing_blocks`)
never read the grid back.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from genie_inr.mesh.block_grid import BlockGrid

SIGN_CERTIFICATE_CELLS = 2.0
"""Margin, in multiples of lipschitz x step, by which the computed nodes next to an inactive upper neighbour must
keep its sign for flying edges to mesh it from its constant (:func:`certified_signs`)."""


def shifted_slices(axis: int) -> tuple[tuple[slice, ...], tuple[slice, ...]]:
    """Return the index tuples (1:, :-1) along ``axis`` of a 3-D array: each block and its lower neighbour.

    Examples
    --------
    >>> upper, lower = shifted_slices(1)
    >>> a = np.arange(8).reshape(2, 2, 2)
    >>> a[upper].ravel().tolist(), a[lower].ravel().tolist()
    ([2, 3, 6, 7], [0, 1, 4, 5])
    """
    upper, lower = [slice(None)] * 3, [slice(None)] * 3
    upper[axis], lower[axis] = slice(1, None), slice(None, -1)
    return tuple(upper), tuple(lower)


def blocks_with_upper_neighbours(active: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Return blocks (nb, nb, nb) whose values the cells of the ``active`` blocks (nb, nb, nb) read.

    Examples
    --------
    >>> a = np.zeros((3, 3, 3), dtype=bool)
    >>> a[0, 0, 0] = True
    >>> int(blocks_with_upper_neighbours(a).sum()), bool(blocks_with_upper_neighbours(a)[1, 1, 1])
    (8, True)
    """
    needed = active.copy()
    for axis in range(3):  # the 2 x 2 x 2 union, one axis at a time
        upper, lower = shifted_slices(axis)
        needed[upper] |= needed[lower]
    return needed


def block_corner_range(corner_lo: NDArray, corner_hi: NDArray, num_blocks: int) -> tuple[NDArray, NDArray]:
    """Return (min of lo, max of hi) (nb, nb, nb) over each block's 8 corners, from corner bounds ((nb + 1)^3,).

    Examples
    --------
    >>> c = np.arange(8.0)
    >>> lo, hi = block_corner_range(c, c, 1)
    >>> lo.tolist(), hi.tolist()
    ([[[0.0]]], [[[7.0]]])
    """
    n = num_blocks + 1
    lo, hi = corner_lo.reshape(n, n, n), corner_hi.reshape(n, n, n)
    for axis in range(3):  # the 8 corners' extremes, one axis at a time (3 passes instead of 7)
        upper, lower = shifted_slices(axis)
        lo, hi = np.minimum(lo[lower], lo[upper]), np.maximum(hi[lower], hi[upper])
    return lo, hi


def near_zero(lo: NDArray, hi: NDArray, margin: float) -> NDArray[np.bool_]:
    """Return blocks whose corner range [lo, hi] (nb, nb, nb) comes within ``margin`` of zero."""
    return ~((lo > margin) | (hi < -margin))


def active_blocks(
    corner_values: NDArray[np.float32], num_blocks: int, margin: float
) -> tuple[NDArray[np.bool_], NDArray[np.int8]]:
    """Return (active (nb, nb, nb), sign of each block's corners) from the coarse level's values ((nb + 1)^3,).

    A block is active unless all 8 corners exceed ``margin`` in one sign; ``sign`` is +1 where every corner
    is positive and -1 elsewhere (it matters only for inactive blocks, whose corners share one sign).
    """
    lo, hi = block_corner_range(corner_values, corner_values, num_blocks)
    active = near_zero(lo, hi, margin)
    sign = np.where(lo > 0, 1, -1).astype(np.int8)
    return active, sign


class ComputedBlocks:
    """The blocks one field pass wrote true values of: which, whether they hold values <= 0 and >= 0, and their faces.

    Filled as the values are written (:meth:`add`), so the repair pass and marching cubes' mask
    never read the grid back. A block's signs are kept as bit masks over its nodes (C order), so
    the sign tests of its lowest faces are a bitwise and.

    Examples
    --------
    >>> computed = ComputedBlocks(2, 2)
    >>> values = np.ones((1, 8), dtype=np.float32)
    >>> values[0, 0] = -1.0  # node (0, 0, 0): on the lowest layer along every axis
    >>> computed.add(np.array([7]), values)
    >>> bool(computed.nonpositive[1, 1, 1]), computed.face_crossing[:, 1, 1, 1].tolist()
    (True, [True, True, True])
    """

    def __init__(self, num_blocks: int, block: int) -> None:
        shape = (num_blocks,) * 3
        self.mask = np.zeros(shape, dtype=bool)
        """(nb, nb, nb) blocks holding true values."""
        self.nonpositive = np.zeros(shape, dtype=bool)
        self.nonnegative = np.zeros(shape, dtype=bool)
        """(nb, nb, nb) whether a computed block has a value <= 0, and a value >= 0."""
        self.face_crossing = np.zeros((3, *shape), dtype=bool)
        """(3, nb, nb, nb) whether a computed block's lowest layer of nodes along each axis has values <= 0 and >= 0."""
        self._words = -(-(block**3) // 64)
        lowest = np.zeros((3, block, block, block), dtype=bool)
        for axis in range(3):
            np.moveaxis(lowest[axis], axis, 0)[0] = True
        self._faces = self._bits(lowest.reshape(3, -1))  # (3, words)

    def _bits(self, flags: NDArray[np.bool_]) -> NDArray[np.uint64]:
        """Return flags (n, nodes) packed into 64-bit words (n, words)."""
        packed = np.packbits(flags, axis=1, bitorder="little")
        if packed.shape[1] != 8 * self._words:
            packed = np.pad(packed, ((0, 0), (0, 8 * self._words - packed.shape[1])))
        return np.ascontiguousarray(packed).view(np.uint64)

    def add(self, blocks: NDArray[np.int64], values: NDArray[np.float32]) -> None:
        """Record the values (n, block^3) of ``blocks`` (n,), nodes in C order within each block."""
        le, ge = self._bits(values <= 0), self._bits(values >= 0)
        self.nonpositive.reshape(-1)[blocks] = le.any(axis=1)
        self.nonnegative.reshape(-1)[blocks] = ge.any(axis=1)
        for axis in range(3):
            face = self._faces[axis]
            self.face_crossing[axis].reshape(-1)[blocks] = (le & face).any(axis=1) & (ge & face).any(axis=1)


def activate_crossed_neighbours(active: NDArray[np.bool_], computed: ComputedBlocks) -> bool:
    """Activate, in place, inactive neighbours across faces with a sign change; return whether any were added.

    The face between blocks k - e and k (along axis e) is block k's lowest layer of owned nodes,
    so its sign range comes from k's own values; k is computed whenever either side is active.
    """
    grown = False
    for axis in range(3):
        upper, lower = shifted_slices(axis)
        c = computed.face_crossing[axis][upper]
        hi_side, lo_side = active[upper], active[lower]
        add_lower = c & hi_side & ~lo_side
        add_upper = c & lo_side & ~hi_side
        if add_lower.any() or add_upper.any():
            active[lower] |= add_lower
            active[upper] |= add_upper
            grown = True
    return grown


def certified_signs(
    upper: NDArray[np.bool_],
    computed: NDArray[np.bool_],
    sign: NDArray[np.int8],
    values: NDArray[np.float32],
    grid: BlockGrid,
    lipschitz: float,
) -> NDArray[np.bool_]:
    """Return the blocks of ``upper`` (nb, nb, nb) whose constant sign their computed lower neighbours confirm.

    Block k's lowest layer of nodes along axis e lies one step from the top layer of block k - e. Where
    k - e holds true values (``computed``, (nb, nb, nb)) in ``values`` (R, R, R) and each of those has k's
    ``sign`` with |f| >= :data:`SIGN_CERTIFICATE_CELLS` x ``lipschitz`` x step, k's nodes there have that sign
    too for any field whose gradient stays below that many times the assumed bound over one cell: no edge
    from a computed node into k changes sign, so marching cubes that reads signs there (flying edges) meshes
    the same triangles with k's constant as with its true values. Inside k, the constant is right as far as
    the coarse test is, as for every inactive block: for a field steeper than ``lipschitz``, a pocket of the
    other sign that the coarse test misses inside k is left out (computing every upper neighbour would mesh
    it there, and only there). Blocks with no computed lower neighbour across a face pass: grid edges run
    along one axis, so their nodes meet computed nodes across faces only.
    """
    certified = upper.copy()
    threshold = SIGN_CERTIFICATE_CELLS * lipschitz * grid.step
    flat = values.reshape(-1)
    for axis in range(3):
        up, low = shifted_slices(axis)
        pairs = upper[up] & computed[low]
        if not pairs.any():
            continue
        lower = np.argwhere(pairs)  # (n, 3) block coordinates of k - e
        top = flat[grid.local_nodes(lower, grid.top_layers[axis])]
        k = lower.copy()
        k[:, axis] += 1
        s = sign[k[:, 0], k[:, 1], k[:, 2]].astype(np.float32)[:, None]
        doubtful = k[~(top * s >= threshold).all(axis=1)]
        certified[doubtful[:, 0], doubtful[:, 1], doubtful[:, 2]] = False
    return certified
