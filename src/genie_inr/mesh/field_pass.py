"""The narrow band's field pass: the grid values of one theta, true on the band, a constant of its sign elsewhere.

A last-layer field is ``[h(x); 1] . theta``, so the values of a block are one mat-vec of its cached
float32 features. :class:`BandField` owns the (R, R, R) buffer of grid values and writes it for a theta,
given the coarse test's active blocks (:func:`~genie_inr.mesh.block_classification.active_blocks`):
the blocks that need true values get them from the band store, else from the least-recently-used cache
(:class:`~genie_inr.mesh.block_cache.BlockFeatureCache`, which evaluates blocks seen for the first time
through the network), else, beyond the memory budget, from the network uncached. The repair pass then
grows the active set until no crossing touches an inactive block, and every block that no longer holds
true values gets a constant of its sign.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genie_inr.mesh.band_store import BandFeatureStore
from genie_inr.mesh.block_cache import BlockFeatureCache
from genie_inr.mesh.block_classification import (
    ComputedBlocks,
    activate_crossed_neighbours,
    blocks_with_upper_neighbours,
    certified_signs,
)
from genie_inr.mesh.block_grid import BlockGrid

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FieldPass:
    """What one evaluation of the grid values found, for marching cubes and :class:`~genie_inr.mesh.RemeshStats`."""

    computed: ComputedBlocks
    """Blocks holding true values (active blocks and their upper neighbours) and their sign flags."""
    active_blocks: int
    evaluated_blocks: int
    seconds: float
    seconds_network: float
    matvec_columns: int


class BandField:
    """The grid values (R, R, R) of a narrow band, rewritten for each theta by :meth:`fill`.

    Parameters
    ----------
    grid : BlockGrid
        The grid and its blocks.
    cache : BlockFeatureCache
        Features of recently used blocks; evaluates blocks not yet cached.
    evaluate_blocks : callable
        Host features (n, block^3, D) float32 of blocks (n,): the network, for blocks beyond the cache's capacity.
    lipschitz : float
        Assumed bound of |grad f|, for the sign certificate.
    """

    def __init__(
        self,
        grid: BlockGrid,
        cache: BlockFeatureCache,
        evaluate_blocks: Callable[[NDArray[np.int64]], NDArray[np.float32]],
        lipschitz: float,
    ) -> None:
        self.grid = grid
        self.cache = cache
        self.lipschitz = float(lipschitz)
        self._evaluate = evaluate_blocks
        R, nb = grid.resolution, grid.num_blocks
        self.values = np.ones((R, R, R), dtype=np.float32)
        """(R, R, R) grid values: true on the blocks the last pass computed, a constant of each other block's sign."""
        self._state = np.ones(nb**3, dtype=np.int8)  # +1/-1: constant of that sign written; 0: true values

    def fill(
        self,
        theta32: NDArray[np.float32],
        coords: NDArray[np.float32] | None,
        active: NDArray[np.bool_],
        sign: NDArray[np.int8],
        store: BandFeatureStore | None,
        certify: bool,
        started: float,
    ) -> FieldPass:
        """Write theta's grid values into :attr:`values`; return what the pass found.

        Parameters
        ----------
        theta32 : (D,) float32 array
            The last layer's parameters.
        coords : (r,) float32 array or None
            Theta's coordinates in the basis where it lies in its span: the mat-vec then has r columns.
        active, sign : (nb, nb, nb) arrays
            The coarse test's active blocks (grown in place by the repair pass) and each block's sign.
        store : BandFeatureStore or None
            Features kept for good, read before the cache.
        certify : bool
            Leave an inactive upper neighbour of active blocks at its constant where
            :func:`~genie_inr.mesh.block_classification.certified_signs` shows that every edge into it from a
            computed node keeps one sign (for flying edges, which reads only signs there); otherwise every
            upper neighbour of an active block gets its true values, as the cells of active blocks read them.
        started : float
            ``time.perf_counter()`` when the pass began (the coarse test), for :attr:`FieldPass.seconds`.
        """
        grid = self.grid
        seconds_network = 0.0
        evaluated = 0
        computed = ComputedBlocks(grid.num_blocks, grid.block)
        flat = self.values.reshape(-1)
        all_values: NDArray[np.float32] | None = None
        cache = self.cache

        def fill(todo: NDArray[np.int64]) -> None:
            nonlocal all_values, evaluated, seconds_network
            if len(todo):
                computed.mask.reshape(-1)[todo] = True
                todo = self._fill_stored(todo, theta32, coords, computed, store)
            if len(todo):
                tn = time.perf_counter()
                cached, overflow, n_eval = cache.fetch(todo)
                evaluated += n_eval
                if len(cached):
                    if all_values is None or n_eval:
                        # One contiguous mat-vec over the whole cache beats gathering the needed blocks first.
                        all_values = cache.slot_values(theta32, coords)
                    slots = cache.slots(cached)
                    values = all_values[slots]
                    flat[cache.slot_nodes(slots)] = values
                    computed.add(cached, values)
                if len(overflow):
                    log.warning(
                        "narrow band needs %d blocks beyond the memory budget; evaluating them uncached", len(overflow)
                    )
                    values = self._evaluate(overflow) @ theta32
                    flat[grid.block_nodes(overflow)] = values
                    computed.add(overflow, values)
                seconds_network += time.perf_counter() - tn if n_eval else 0.0

        while True:
            if not certify:
                fill(np.flatnonzero(blocks_with_upper_neighbours(active) & ~computed.mask))
            else:
                fill(np.flatnonzero(active & ~computed.mask))
                while True:  # until every upper neighbour left out is certified by all its computed lower neighbours
                    upper = blocks_with_upper_neighbours(active) & ~computed.mask
                    doubtful = upper & ~certified_signs(upper, computed.mask, sign, self.values, grid, self.lipschitz)
                    if not doubtful.any():
                        break
                    fill(np.flatnonzero(doubtful))
            if not activate_crossed_neighbours(active, computed):
                break
        # Blocks that were true values before but are not now, or whose constant flipped sign, get a constant.
        state = np.where(computed.mask, 0, sign).astype(np.int8).reshape(-1)
        stale = np.flatnonzero((state != self._state) & (state != 0))
        if len(stale):
            flat[self._nodes_of(stale, store)] = state[stale][:, None].astype(np.float32)
        self._state = state
        return FieldPass(
            computed=computed,
            active_blocks=int(active.sum()),
            evaluated_blocks=evaluated,
            seconds=time.perf_counter() - started,
            seconds_network=seconds_network,
            matvec_columns=len(theta32) if coords is None else len(coords),
        )

    def _fill_stored(
        self,
        todo: NDArray[np.int64],
        theta32: NDArray[np.float32],
        coords: NDArray[np.float32] | None,
        computed: ComputedBlocks,
        store: BandFeatureStore | None,
    ) -> NDArray[np.int64]:
        """Write the values of the blocks in ``todo`` (sorted) that the band store serves; return the others."""
        if store is None or (store.full is None and (coords is None or store.projected is None)):
            return todo
        slots = store.slots(todo)
        held = slots >= 0
        if not held.any():
            return todo
        s = slots[held]
        values = store.values(s, theta32, coords)
        self.values.reshape(-1)[store.nodes[s]] = values
        computed.add(todo[held], values)
        return todo[~held]

    def _nodes_of(self, blocks: NDArray[np.int64], store: BandFeatureStore | None) -> NDArray[np.int64]:
        """Return flat node indices (n, block^3) of blocks, looked up for stored and cached ones."""
        nodes = np.empty((len(blocks), self.grid.block**3), dtype=np.int64)
        todo = np.ones(len(blocks), dtype=bool)
        if store is not None:
            stored = store.slots(blocks)
            held = stored >= 0
            if held.all():
                return store.nodes[stored]
            nodes[held] = store.nodes[stored[held]]
            todo &= ~held
        slots = self.cache.slots(blocks)
        cached = todo & (slots >= 0)
        nodes[cached] = self.cache.slot_nodes(slots[cached])
        todo &= ~cached
        if todo.any():
            nodes[todo] = self.grid.block_nodes(blocks[todo])
        return nodes
