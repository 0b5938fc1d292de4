"""A resolution^3 grid over [-1, 1]^3 cut into blocks of ``block^3`` nodes: which nodes each block owns.

Block (i, j, k) owns the nodes [b i, b i + b) x [b j, b j + b) x [b k, b k + b) (b = ``block``),
clipped at the last node where b does not divide the resolution; its cells also read node b i + b,
which the upper neighbour owns. Blocks are named by their flat index in C order over (nb, nb, nb),
nb = ceil(resolution / block), and so are nodes over (R, R, R). The narrow-band mesher's field pass,
its block classification and its feature caches all index the grid through this one layout.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.mesh.defaults import MIN_RESOLUTION
from genie_inr.mesh.extraction import GRID_HIGH, GRID_LOW


class BlockGrid:
    """The blocks of a resolution^3 grid and the nodes each owns.

    Parameters
    ----------
    resolution : int
        Grid nodes per axis over [-1, 1]^3.
    block : int
        Cells per block edge.

    Examples
    --------
    >>> grid = BlockGrid(10, 4)
    >>> grid.num_blocks, grid.block_nodes(np.array([0])).shape, int(grid.block_nodes(np.array([26])).max())
    (3, (1, 64), 999)
    """

    def __init__(self, resolution: int, block: int) -> None:
        self.resolution = R = int(resolution)
        self.block = b = int(block)
        self.step = (GRID_HIGH - GRID_LOW) / (R - 1)
        self.num_blocks = -(-R // b)
        self.axis = np.linspace(GRID_LOW, GRID_HIGH, R)
        """(R,) node coordinates along each axis."""
        local = np.arange(b)
        self.local = np.stack(np.meshgrid(local, local, local, indexing="ij"), axis=-1).reshape(-1, 3)
        """(block^3, 3) offsets of a block's nodes from its lowest node, C order."""
        self.top_layers = [self.local[self.local[:, axis] == b - 1] for axis in range(3)]
        """Per axis, the (block^2, 3) offsets of the top layer of nodes a block owns along it."""

    def corner_points(self) -> NDArray[np.float64]:
        """Return the points ((nb + 1)^3, 3) of the block corners (every ``block``-th node, clipped), C order."""
        corner_index = np.minimum(np.arange(self.num_blocks + 1) * self.block, self.resolution - 1)
        return np.stack(np.meshgrid(*(self.axis[corner_index],) * 3, indexing="ij"), axis=-1).reshape(-1, 3)

    def block_nodes(self, blocks: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return flat grid indices (n, block^3) of the nodes each block (n,) owns (clipped at the border)."""
        return self.local_nodes(np.stack(np.unravel_index(blocks, (self.num_blocks,) * 3), axis=-1), self.local)

    def local_nodes(self, block_ijk: NDArray[np.int64], local: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return flat grid indices (n, m) of the nodes at ``local`` (m, 3) offsets in blocks ``block_ijk`` (n, 3)."""
        R = self.resolution
        nodes = np.minimum(block_ijk[:, None, :] * self.block + local[None], R - 1)
        return (nodes[..., 0] * R + nodes[..., 1]) * R + nodes[..., 2]

    def block_points(self, blocks: NDArray[np.int64]) -> NDArray[np.float64]:
        """Return the grid points (n block^3, 3) of the blocks' nodes, block by block."""
        idx = self.block_nodes(blocks).reshape(-1)
        R = self.resolution
        i, j, k = np.unravel_index(idx, (R, R, R))
        return np.stack([self.axis[i], self.axis[j], self.axis[k]], axis=-1)


def check_band_settings(resolution: int, block: int, lipschitz: float) -> None:
    """Refuse a narrow band's grid below ``MIN_RESOLUTION`` nodes, a block under one cell, a lipschitz not > 0."""
    if resolution < MIN_RESOLUTION:
        raise GenieInputError(f"resolution must be at least {MIN_RESOLUTION}, got {resolution}")
    if block < 1:
        raise GenieInputError(f"block must be at least 1 cell, got {block}")
    if not lipschitz > 0:
        raise GenieInputError(f"lipschitz must be positive, got {lipschitz}")


def band_block_capacity(memory_budget: int, coarse_bytes: int, block_bytes: int, resolution: int, block: int) -> int:
    """Return how many blocks' nodes fit in ``memory_budget`` bytes beside the coarse level's ``coarse_bytes``.

    Raises
    ------
    GenieInputError
        If the coarse level alone does not fit.

    Examples
    --------
    >>> band_block_capacity(10_000, 2_000, 1_000, 64, 4)
    8
    """
    capacity = max(0, (memory_budget - coarse_bytes) // block_bytes)
    if capacity == 0:
        raise GenieInputError(
            f"memory budget {memory_budget} bytes is below the coarse level alone ({coarse_bytes} bytes at "
            f"{resolution}^3 with block {block}): raise it or the block size"
        )
    return int(capacity)
