"""Features of grid blocks, cached up to a fixed number of blocks, least recently used evicted first.

:class:`~genie_inr.mesh.NarrowBandMesher` keeps the float32 features of the blocks near the surface
here. Blocks live in the slots of one contiguous array, so the values of every cached block for a
parameter vector are one mat-vec over the whole array (cheaper than gathering the needed blocks
first); a block's slot is reused once the block is evicted. On a CUDA ``device`` the features stay
on the device and the mat-vec runs there; only the values (one float per node) come back.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray

#: Evaluate features (n, nodes_per_block, D) of blocks (n,), or flat grid indices (n, nodes_per_block) of their nodes.
BlockFunction = Callable[[NDArray[np.int64]], NDArray]
#: Features of blocks: a float32 array on the host, or a float32 tensor on the cache's CUDA device.
BlockFeatureFunction = Callable[[NDArray[np.int64]], "NDArray[np.float32] | torch.Tensor"]


class BlockFeatureCache:
    """Features (nodes_per_block, D) of at most ``capacity`` blocks of a grid of ``num_blocks`` blocks.

    Parameters
    ----------
    num_blocks : int
        Blocks of the grid; blocks are named by their flat index 0 .. num_blocks - 1.
    nodes_per_block : int
        Grid nodes each block owns.
    dim : int
        Features per node, D.
    capacity : int
        Most blocks held; beyond it the least recently used are evicted.
    evaluate : callable
        Features (n, nodes_per_block, D) float32 of blocks (n,): the network, called for blocks not cached.
    block_nodes : callable
        Flat grid indices (n, nodes_per_block) of the nodes of blocks (n,), kept with each cached block.
    device : torch.device, optional
        Where the features live: the host (default, NumPy) or a CUDA device (torch tensors; then
        ``evaluate`` returns float32 tensors on that device).

    Examples
    --------
    >>> cache = BlockFeatureCache(4, 1, 1, 2, lambda b: b.reshape(-1, 1, 1).astype(np.float32), lambda b: b[:, None])
    >>> cache.fetch(np.array([0, 1]))[2], cache.fetch(np.array([2]))[2], cache.slots(np.array([0, 1, 2])).tolist()
    (2, 1, [-1, 1, 0])
    """

    def __init__(
        self,
        num_blocks: int,
        nodes_per_block: int,
        dim: int,
        capacity: int,
        evaluate: BlockFeatureFunction,
        block_nodes: BlockFunction,
        device: torch.device | None = None,
    ) -> None:
        self.nodes_per_block = int(nodes_per_block)
        self.dim = int(dim)
        self.capacity = int(capacity)
        self.block_bytes = self.nodes_per_block * self.dim * 4
        self._evaluate = evaluate
        self._block_nodes = block_nodes
        self.device = torch.device("cpu") if device is None else torch.device(device)
        self._on_device = self.device.type == "cuda"
        self._features = self._zeros((0, self.nodes_per_block, self.dim))
        self._basis: NDArray[np.float32] | None = None
        self._projected = self._zeros((0, self.nodes_per_block, 0))
        self._slot = np.full(num_blocks, -1, dtype=np.int64)
        self._owner = np.empty(0, dtype=np.int64)
        self._slot_nodes = np.empty((0, self.nodes_per_block), dtype=np.int64)  # flat grid index of each cached node
        self._lru: OrderedDict[int, None] = OrderedDict()

    def __len__(self) -> int:
        """Blocks held now."""
        return len(self._lru)

    @property
    def nbytes(self) -> int:
        """Bytes of the features of the blocks held now."""
        return len(self._lru) * self.block_bytes

    def slots(self, blocks: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the slot (n,) of each block, -1 for blocks not cached."""
        return self._slot[blocks]

    def slot_nodes(self, slots: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return flat grid indices (n, nodes_per_block) of the nodes of the blocks in ``slots``."""
        return self._slot_nodes[slots]

    def slot_values(self, theta: NDArray[np.float32], coords: NDArray[np.float32] | None) -> NDArray[np.float32]:
        """Return ``features . theta`` (slots, nodes_per_block) of every slot, or ``projected . coords`` if given.

        Slots not holding a block give values that mean nothing; index the result with :meth:`slots`.
        """
        if coords is None:
            values = self._features.reshape(-1, self.dim) @ self._stored(theta)
        else:
            values = self._projected.reshape(-1, len(coords)) @ self._stored(coords)
        return self._host(values.reshape(len(self._features), -1))

    def set_basis(self, basis: NDArray[np.float32] | None) -> None:
        """Keep the features projected onto ``basis`` (D, r) too, for :meth:`slot_values` with coordinates."""
        self._basis = basis
        if basis is None:
            self._projected = self._zeros((0, self.nodes_per_block, 0))
            return
        projected = self._features.reshape(-1, self.dim) @ self._stored(basis)
        self._projected = projected.reshape(len(self._features), self.nodes_per_block, basis.shape[1])

    def fetch(self, needed: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64], int]:
        """Make the needed blocks cached where the capacity allows; return (cached, uncached, evaluated).

        ``needed`` become the most recently used; older blocks not needed are evicted to make room,
        and needed blocks that still do not fit come back in ``uncached`` (not evaluated: the caller
        evaluates them without caching). ``evaluated`` counts the needed blocks that were not cached.
        """
        for blk in needed[self._slot[needed] >= 0].tolist():
            self._lru.move_to_end(blk)
        missing = needed[self._slot[needed] < 0]
        if len(missing) == 0:
            return needed, missing, 0
        keep = set(needed.tolist())
        free = self.capacity - len(self._lru)
        while free < len(missing) and self._lru:
            oldest = next(iter(self._lru))
            if oldest in keep:
                break
            self._lru.popitem(last=False)
            self._slot[oldest] = -1
            free += 1
        room = max(0, min(free, len(missing)))
        fit, overflow = missing[:room], missing[room:]
        if len(fit):
            self._insert(fit, self._evaluate(fit))
        return needed[self._slot[needed] >= 0], overflow, len(missing)

    def set_capacity(self, capacity: int) -> None:
        """Hold at most ``capacity`` blocks from now on, evicting the least recently used beyond it."""
        self.capacity = max(0, int(capacity))
        while len(self._lru) > self.capacity:
            oldest, _ = self._lru.popitem(last=False)
            self._slot[oldest] = -1

    def insert(self, blocks: NDArray[np.int64], features: NDArray[np.float32] | torch.Tensor) -> int:
        """Cache features (n, nodes_per_block, D) of blocks (n,) evaluated elsewhere, while room is left.

        Nothing is evicted: blocks beyond the free capacity and blocks already cached are skipped.
        Returns how many blocks were cached.
        """
        new = np.flatnonzero(self._slot[blocks] < 0)[: max(0, self.capacity - len(self._lru))]
        if len(new):
            chosen = features[new]
            if self._on_device and not isinstance(chosen, torch.Tensor):
                chosen = torch.from_numpy(np.ascontiguousarray(chosen)).to(self.device)
            self._insert(blocks[new], chosen)
        return len(new)

    def _insert(self, blocks: NDArray[np.int64], features: NDArray[np.float32] | torch.Tensor) -> None:
        """Put features of new blocks into free slots, growing the slots geometrically."""
        used = np.zeros(len(self._features), dtype=bool)
        live = self._owner[: len(self._features)]
        used[(live >= 0) & (self._slot[np.maximum(live, 0)] == np.arange(len(self._features)))] = True
        free_slots = np.flatnonzero(~used)
        if len(free_slots) < len(blocks):
            free_slots = np.concatenate([free_slots, self._grow(len(blocks) - len(free_slots))])
        slots = free_slots[: len(blocks)]
        where = torch.from_numpy(slots).to(self.device) if self._on_device else slots
        self._features[where] = features
        if self._basis is not None:
            self._projected[where] = features @ self._stored(self._basis)
        self._owner[slots] = blocks
        self._slot_nodes[slots] = self._block_nodes(blocks)
        self._slot[blocks] = slots
        for blk in blocks.tolist():
            self._lru[blk] = None

    def _grow(self, short: int) -> NDArray[np.int64]:
        """Add at least ``short`` slots (half the current count or 64 if more, within the capacity); return them."""
        old = len(self._features)
        grow = max(short, old // 2, 64)
        grow = min(grow, self.capacity - old) if old + grow > self.capacity else grow
        # Zeros, not empty: slots not filled yet take part in the whole-array mat-vec (their values are unused).
        features = self._zeros((old + grow, self.nodes_per_block, self.dim))
        features[:old] = self._features
        self._features = features
        if self._basis is not None:
            projected = self._zeros((old + grow, self.nodes_per_block, self._basis.shape[1]))
            projected[:old] = self._projected
            self._projected = projected
        self._owner = np.concatenate([self._owner, np.full(grow, -1, dtype=np.int64)])
        self._slot_nodes = np.concatenate([self._slot_nodes, np.zeros((grow, self.nodes_per_block), dtype=np.int64)])
        return np.arange(old, old + grow)

    def _zeros(self, shape: tuple[int, ...]) -> Any:
        """Return float32 zeros where the features live (a NumPy array, or a tensor on the CUDA device)."""
        if self._on_device:
            return torch.zeros(shape, dtype=torch.float32, device=self.device)
        return np.zeros(shape, dtype=np.float32)

    def _stored(self, array: NDArray[np.float32]) -> Any:
        """Return a small host array (theta, coordinates, a basis) where the features live."""
        if self._on_device:
            return torch.from_numpy(np.ascontiguousarray(array, dtype=np.float32)).to(self.device)
        return array

    def _host(self, values: Any) -> NDArray[np.float32]:
        """Return values computed where the features live as a host float32 array."""
        return values.cpu().numpy() if self._on_device else values
