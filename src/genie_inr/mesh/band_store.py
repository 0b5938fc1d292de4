"""Features of a fixed set of grid blocks, kept for good and read without gathering: the reachable band's store.

:class:`~genie_inr.mesh.NarrowBandMesher` keeps the features of the blocks a parameter range can
reach (:mod:`genie_inr.mesh.reachable_band`) here, apart from its least-recently-used cache. Blocks
sit in slots sorted by their flat index, so the blocks one mesh needs (a band, sorted too) fall
into runs of consecutive slots: their values are one mat-vec per run over contiguous memory. A
gather of the needed blocks first would copy them (reading the band three times instead of once),
and a mat-vec over the whole store reads blocks the band does not need.

The store holds the full float32 features (n, nodes, D), their projection onto the mesher's basis
(n, nodes, r), or both: where the full features do not fit in memory, only parameters in the
basis' span (the sliders and blends) are served from it.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import torch
from numpy.typing import NDArray
from tqdm.auto import tqdm

#: Network features (n, nodes_per_block, D) float32 of blocks (n,).
BlockEvaluator = Callable[[NDArray[np.int64]], NDArray[np.float32]]
#: Flat grid indices (n, nodes_per_block) of the nodes of blocks (n,).
BlockNodes = Callable[[NDArray[np.int64]], NDArray[np.int64]]
#: Receives (blocks (n,), features (n, nodes_per_block, D)) as they are evaluated.
FeatureSink = Callable[[NDArray[np.int64], NDArray[np.float32]], None]


def run_values(
    features: NDArray[np.float32], slots: NDArray[np.int64], vector: NDArray[np.float32], threads: int = 1
) -> NDArray:
    """Return ``features[slots] @ vector`` (n, nodes) for increasing ``slots`` (n,): one mat-vec per run of them.

    Parameters
    ----------
    features : (m, nodes, c) float32 array
    slots : (n,) int array, increasing
    vector : (c,) float32 array
    threads : int
        Threads sharing the runs (NumPy's mat-vec releases the GIL): each gets consecutive runs
        of about n / threads blocks. Every run is the same mat-vec on any count, so the values are
        bit for bit the same.

    Examples
    --------
    >>> A = np.arange(12, dtype=np.float32).reshape(4, 1, 3)
    >>> run_values(A, np.array([0, 2, 3]), np.ones(3, dtype=np.float32)).ravel().tolist()
    [3.0, 21.0, 30.0]
    """
    out = np.empty((len(slots), features.shape[1]), dtype=np.float32)
    if len(slots) == 0:
        return out
    cut = np.flatnonzero(np.diff(slots) != 1) + 1
    starts, ends = np.concatenate([[0], cut]), np.concatenate([cut, [len(slots)]])
    c = features.shape[2]

    def runs(first_run: int, last_run: int) -> None:
        for a, b in zip(starts[first_run:last_run].tolist(), ends[first_run:last_run].tolist(), strict=True):
            first = int(slots[a])
            np.matmul(features[first : first + (b - a)].reshape(-1, c), vector, out=out[a:b].reshape(-1))

    if threads <= 1 or len(starts) < 2:
        runs(0, len(starts))
        return out
    # Split the runs where the blocks done so far pass each k n / threads.
    split = np.searchsorted(ends, np.arange(1, threads) * len(slots) / threads).tolist()
    bounds = [0, *split, len(starts)]
    with ThreadPoolExecutor(max_workers=threads) as pool:
        for job in [pool.submit(runs, bounds[i], bounds[i + 1]) for i in range(threads)]:
            job.result()
    return out


class BandFeatureStore:
    """Features of a fixed, sorted set of blocks: full (n, nodes, D), projected (n, nodes, r), or both.

    Parameters
    ----------
    num_blocks : int
        Blocks of the grid (flat indices 0 .. num_blocks - 1).
    blocks : (n,) int array
        The blocks held, increasing.
    nodes : (n, nodes_per_block) int array
        Flat grid indices of each block's nodes.
    full : (n, nodes_per_block, D) float32 array or None
    projected : (n, nodes_per_block, r) float32 array or None
        The full features times the mesher's basis (D, r).
    """

    def __init__(
        self,
        num_blocks: int,
        blocks: NDArray[np.int64],
        nodes: NDArray[np.int64],
        full: NDArray[np.float32] | None,
        projected: NDArray[np.float32] | None,
    ) -> None:
        self.blocks = blocks
        self.nodes = nodes
        self.full = full
        self.projected = projected
        self._slot = np.full(num_blocks, -1, dtype=np.int64)
        self._slot[blocks] = np.arange(len(blocks))

    def __len__(self) -> int:
        """Blocks held."""
        return len(self.blocks)

    @property
    def nbytes(self) -> int:
        """Bytes of the features held (full and projected)."""
        return sum(a.nbytes for a in (self.full, self.projected) if a is not None)

    def slots(self, blocks: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return each block's slot (n,), -1 where the store does not hold it."""
        return self._slot[blocks]

    def values(
        self, slots: NDArray[np.int64], theta: NDArray[np.float32], coords: NDArray[np.float32] | None
    ) -> NDArray[np.float32]:
        """Return the values (n, nodes) of the blocks in increasing ``slots``: projected . coords, else full . theta."""
        threads = torch.get_num_threads()  # the process's thread policy, as flying edges
        if coords is not None and self.projected is not None:
            return run_values(self.projected, slots, coords, threads)
        if self.full is None:
            raise ValueError("the band store holds projected features only: give coordinates in the basis")
        return run_values(self.full, slots, theta, threads)

    def reproject(self, basis: NDArray[np.float32] | None) -> None:
        """Project the full features onto a new basis (D, r); without full features the projection is dropped."""
        if basis is None or self.full is None:
            self.projected = None
            return
        self.projected = (self.full.reshape(-1, self.full.shape[2]) @ basis).reshape(len(self), -1, basis.shape[1])


def band_feature_store(
    num_blocks: int,
    blocks: NDArray[np.int64],
    dim: int,
    evaluate: BlockEvaluator,
    block_nodes: BlockNodes,
    basis: NDArray[np.float32] | None,
    full: bool,
    previous: BandFeatureStore | None = None,
    batch_blocks: int = 1024,
    progress: bool = False,
    sink: FeatureSink | None = None,
) -> BandFeatureStore:
    """Return a store of ``blocks`` (n,), evaluating through the network only those ``previous`` cannot supply.

    Parameters
    ----------
    num_blocks : int
        Blocks of the grid.
    blocks : (n,) int array
        The blocks to hold, distinct, in the order to evaluate them (``sink`` sees them in that order).
    dim : int
        Features per node, D.
    evaluate, block_nodes : callables
        Network features (n, nodes, D) float32 of blocks; flat node indices (n, nodes) of blocks.
    basis : (D, r) float32 array or None
        The mesher's basis: projected features are kept when given.
    full : bool
        Keep the full features too (else ``basis`` is required).
    previous : BandFeatureStore, optional
        A store (of the same basis) whose features are reused for the blocks it holds.
    batch_blocks : int
        Blocks per network call.
    progress : bool
        Show a tqdm bar over the blocks evaluated.
    sink : callable, optional
        Called with each batch of evaluated blocks and their full features (to fill another cache).
    """
    if not full and basis is None:
        raise ValueError("a band store without full features needs a basis to project onto")
    blocks = np.asarray(blocks, dtype=np.int64)
    order = np.sort(blocks)
    nodes = block_nodes(order)
    per_block = nodes.shape[1]
    F = np.empty((len(order), per_block, dim), dtype=np.float32) if full else None
    P = np.empty((len(order), per_block, basis.shape[1]), dtype=np.float32) if basis is not None else None
    reusable = previous is not None and (not full or previous.full is not None)
    if previous is not None and basis is not None and previous.projected is None and previous.full is None:
        reusable = False
    held = previous.slots(blocks) >= 0 if reusable and previous is not None else np.zeros(len(blocks), dtype=bool)
    missing = blocks[~held]
    bar = tqdm(total=len(missing), desc="band features", unit="block", disable=not progress, dynamic_ncols=True)
    try:
        for s in range(0, len(missing), batch_blocks):
            batch = missing[s : s + batch_blocks]
            H = evaluate(batch)
            pos = np.searchsorted(order, batch)
            # A batch of sorted blocks (the full store's order) fills a run of slots: a slice, not a gather.
            run = slice(int(pos[0]), int(pos[-1]) + 1) if int(pos[-1] - pos[0]) == len(pos) - 1 else pos
            if F is not None:
                F[run] = H
            if P is not None and basis is not None:
                # One 2-D product: numpy's stacked (n, nodes, D) @ (D, r) runs a small product per block.
                P[run] = (H.reshape(-1, dim) @ basis).reshape(len(batch), per_block, -1)
            if sink is not None:
                sink(batch, H)
            bar.update(len(batch))
    finally:
        bar.close()
    if previous is not None and held.any():
        kept = np.sort(blocks[held])
        pos, old = np.searchsorted(order, kept), previous.slots(kept)
        if F is not None and previous.full is not None:
            F[pos] = previous.full[old]
        if P is not None and basis is not None:
            if previous.projected is not None:
                P[pos] = previous.projected[old]
            elif previous.full is not None:
                P[pos] = previous.full[old] @ basis
    return BandFeatureStore(num_blocks, order, nodes, F, P)
