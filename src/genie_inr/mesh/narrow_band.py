"""Fast re-meshing of last-layer edits: features cached in a narrow band, refined coarse to fine.

A last-layer edit changes only theta in f(x) = [h(x); 1] . theta, so the features h of the grid
nodes never change. :class:`NarrowBandMesher` keeps them only where the surface can be:

1. **Coarse**: the features of the block corners (every ``block``-th grid node per axis) are
   stored densely. For a new theta, their values tell which blocks of ``block^3`` cells can hold
   the zero level set: a block is *inactive* when all 8 corners have the same sign and
   ``|f| > lipschitz * half-diagonal`` (no point of the block is then closer to the surface than
   the nearest corner allows, for a field with that Lipschitz bound).
2. **Fine**: only the nodes of active blocks get their values, a mat-vec with cached float32
   features. Blocks seen for the first time are evaluated through the network once and cached
   (:class:`~genie_inr.mesh.block_cache.BlockFeatureCache`), least recently used blocks are evicted
   beyond ``memory_budget`` bytes, so the band follows the surface as sliders move it.
3. **Repair**: an active block whose face has a sign change activates its inactive neighbour,
   until no crossing touches an inactive block; inactive blocks get a constant of their sign.

The cells of an active block read the lowest nodes of its upper neighbours too, so those get their
values as well. For flying edges, which reads values only on edges whose ends differ in sign, an
inactive upper neighbour keeps its constant where the computed nodes one step below it keep its sign
with room to spare (``SIGN_CERTIFICATE_CELLS``), where the full features serve theta: the same triangles
(vertices to float32 rounding of the mat-vec) for about two thirds of the mat-vec on the bundled bunny's band.

Marching cubes then runs on the cells of blocks whose values straddle zero
(:func:`~genie_inr.mesh.block_marching.crossing_blocks_mesh`). Every cell with a
sign change lies in an active block, so the mesh equals the dense one (same vertices up to
float32 rounding of the mat-vec) while costing a mat-vec over a thin band.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_dim, feature_tensor, host_features
from genie_inr.mesh.band_store import BandFeatureStore, band_feature_store
from genie_inr.mesh.block_cache import BlockFeatureCache
from genie_inr.mesh.block_marching import check_marching_cubes_method, crossing_blocks_mesh
from genie_inr.mesh.extraction import GRID_HIGH, GRID_LOW, MIN_RESOLUTION
from genie_inr.model import EditableModel, model_device

log = logging.getLogger(__name__)

SIGN_CERTIFICATE_CELLS = 2.0
"""Margin, in multiples of lipschitz x step, by which the computed nodes next to an inactive upper neighbour must
keep its sign for flying edges to mesh it from its constant (:meth:`NarrowBandMesher._certified_signs`)."""

DEFAULT_MEMORY_BUDGET = 2 * 1024**3
"""Bytes of cached features (coarse corners plus fine blocks) a mesher may hold by default."""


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
        upper, lower = _shifted(axis)
        needed[upper] |= needed[lower]
    return needed


def _shifted(axis: int) -> tuple[tuple[slice, ...], tuple[slice, ...]]:
    """Return the index tuples (1:, :-1) along ``axis`` of a 3-D array: each block and its lower neighbour."""
    upper, lower = [slice(None)] * 3, [slice(None)] * 3
    upper[axis], lower[axis] = slice(1, None), slice(None, -1)
    return tuple(upper), tuple(lower)


@dataclass(frozen=True)
class RemeshStats:
    """What one call of :meth:`NarrowBandMesher.mesh` did, and what it cost."""

    active_blocks: int
    """Blocks that may hold the zero level set (after the repair pass)."""
    computed_blocks: int
    """Blocks given their true values: the active ones and their upper neighbours, whose nodes the active blocks'
    cells read, less (flying edges) the neighbours whose constant sign their computed neighbours certify."""
    evaluated_blocks: int
    """Blocks whose features had to come from the network in this call (0 once the band is cached)."""
    cached_blocks: int
    """Blocks held in the cache after this call."""
    cache_bytes: int
    """Bytes of cached features (coarse corners plus fine blocks)."""
    seconds_field: float
    """Coarse test, band mat-vec and writing the grid values."""
    seconds_network: float
    """Network evaluation of blocks not yet cached (part of ``seconds_field``)."""
    seconds_marching_cubes: float
    """Marching cubes of the active cells."""
    matvec_columns: int
    """Columns of the band mat-vec: r where theta lies in the span of the basis (see
    :meth:`NarrowBandMesher.set_basis`) and the projected features serve it, D otherwise."""

    @property
    def seconds_total(self) -> float:
        """Field plus marching cubes: the latency from theta to mesh."""
        return self.seconds_field + self.seconds_marching_cubes


class _ComputedBlocks:
    """The blocks one field pass wrote true values of: which, whether they hold values <= 0 and >= 0, and their faces.

    Filled as the values are written (:meth:`add`), so the repair pass and marching cubes' mask
    never read the grid back. A block's signs are kept as bit masks over its nodes (C order), so
    the sign tests of its lowest faces are a bitwise and.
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


@dataclass(frozen=True)
class _FieldPass:
    """What one evaluation of the grid values found, for marching cubes and :class:`RemeshStats`."""

    computed: _ComputedBlocks
    """Blocks holding true values (active blocks and their upper neighbours) and their sign flags."""
    active_blocks: int
    evaluated_blocks: int
    seconds: float
    seconds_network: float
    matvec_columns: int


class NarrowBandMesher:
    """Mesh the zero level set of ``[h(x); 1] . theta`` on a resolution^3 grid, for any theta.

    Parameters
    ----------
    model : nn.Module
        A model with ``features`` and a linear last layer ``final``; only its trunk is used.
    resolution : int
        Grid nodes per axis over [-1, 1]^3, as for :func:`genie_inr.mesh.extract_mesh`.
    bias : bool
        Whether theta has the bias entry last (D + 1,) or not (D,).
    block : int
        Cells per block edge: the coarse level has a node every ``block`` fine nodes.
    lipschitz : float
        Assumed bound of |grad f|, for the coarse test (1 for an exact SDF; larger is safer
        and slower).
    memory_budget : int
        Bytes of cached features allowed; blocks beyond it are evicted least recently used
        first, and if one mesh alone needs more, the excess is evaluated without caching.
    batch_size : int
        Points per batch of blocks evaluated at once (a store's batch, a network call on CUDA); on the
        host the network runs on :data:`~genie_inr.gram.HOST_CHUNK` points at a time within it
        (:func:`~genie_inr.gram.host_features`).
    marching_cubes : str
        ``"lewiner"`` (skimage, the same mesh as :func:`~genie_inr.mesh.extract_mesh`) or
        ``"flying-edges"`` (VTK, several times faster, differs only in how ambiguous cells are
        triangulated); see :mod:`genie_inr.mesh.block_marching`.

    Examples
    --------
    The band's mesh is the dense one:

    >>> import genie_inr as gi
    >>> from genie_inr.model import head_parameters
    >>> from genie_inr.demo import bundled_bunny_checkpoint
    >>> model = gi.load_checkpoint(bundled_bunny_checkpoint()).model
    >>> V, F = NarrowBandMesher(model, resolution=32).mesh(head_parameters(model, 0))
    >>> Vd, Fd = gi.extract_mesh(model, 32)
    >>> V.shape == Vd.shape and F.shape == Fd.shape and bool(np.abs(V - Vd).max() < 1e-5)
    True
    """

    def __init__(
        self,
        model: EditableModel,
        resolution: int = 256,
        bias: bool = True,
        block: int = 4,
        lipschitz: float = 1.0,
        memory_budget: int = DEFAULT_MEMORY_BUDGET,
        batch_size: int = 65536,
        marching_cubes: str = "lewiner",
    ) -> None:
        check_marching_cubes_method(marching_cubes)
        self.marching_cubes = marching_cubes
        self.certify_neighbours = True
        """With flying edges, leave certified upper neighbours at their constants (:meth:`_certified_signs`);
        False computes every upper neighbour, the same triangles at more cost (for comparison)."""
        if resolution < MIN_RESOLUTION:
            raise GenieInputError(f"resolution must be at least {MIN_RESOLUTION}, got {resolution}")
        if block < 1:
            raise GenieInputError(f"block must be at least 1 cell, got {block}")
        if not lipschitz > 0:
            raise GenieInputError(f"lipschitz must be positive, got {lipschitz}")
        self.model = model
        self.resolution = R = int(resolution)
        self.bias = bias
        self.block = b = int(block)
        self.lipschitz = float(lipschitz)
        self.batch_size = batch_size
        self.dim = feature_dim(model, bias)
        self.step = (GRID_HIGH - GRID_LOW) / (R - 1)
        self.num_blocks = nb = -(-R // b)  # blocks own nodes [k b, k b + b); cells need node k b + b too
        self._axis = np.linspace(GRID_LOW, GRID_HIGH, R)
        corner_index = np.minimum(np.arange(nb + 1) * b, R - 1)
        C = np.stack(np.meshgrid(*(self._axis[corner_index],) * 3, indexing="ij"), axis=-1).reshape(-1, 3)
        self._corner_features = self._host_features(C)
        block_bytes = b**3 * self.dim * 4
        self.memory_budget = int(memory_budget)
        self.capacity = max(0, (self.memory_budget - self._corner_features.nbytes) // block_bytes)
        if self.capacity == 0:
            raise GenieInputError(
                f"memory budget {self.memory_budget} bytes is below the coarse level alone "
                f"({self._corner_features.nbytes} bytes at {R}^3 with block {b}): raise it or the block size"
            )
        local = np.arange(b)
        self._local = np.stack(np.meshgrid(local, local, local, indexing="ij"), axis=-1).reshape(-1, 3)
        # (block^2, 3) local coordinates of the top layer of nodes a block owns along each axis
        self._top_layers = [self._local[self._local[:, axis] == b - 1] for axis in range(3)]
        device = model_device(model)
        on_device = device.type == "cuda"  # the band's features stay on the GPU, the mat-vec runs there
        evaluate = self._evaluate_blocks_on_device if on_device else self._evaluate_blocks
        self._cache = BlockFeatureCache(nb**3, b**3, self.dim, self.capacity, evaluate, self._block_nodes, device)
        self._volume = np.ones((R, R, R), dtype=np.float32)
        self._state = np.ones(nb**3, dtype=np.int8)  # +1/-1: constant of that sign written; 0: true values
        self._basis: NDArray[np.float64] | None = None
        self._basis_pinv: NDArray[np.float64] | None = None
        self._corner_projected = np.empty((len(C), 0), dtype=np.float32)
        self._store: BandFeatureStore | None = None
        self.last_stats: RemeshStats | None = None

    def set_basis(self, basis: ArrayLike | None) -> None:
        """Speed up parameters that stay in span(basis) (D, r): each mesh then costs a mat-vec with r columns.

        The cached features are projected onto the basis once (one pass over the cache); a theta
        outside the span still meshes correctly, through the full features. ``None`` drops the basis.
        A basis whose span lies inside the current one keeps the current basis (every theta in the
        new span is served already), so the band store's projected features stay valid; call with
        ``None`` first to project onto a smaller span. A store without full features loses its
        projected features when the span changes (see :meth:`store_band`).
        """
        if basis is None:
            self._basis = self._basis_pinv = None
            self._cache.set_basis(None)
            if self._store is not None:
                self._store.reproject(None)
            return
        B = np.asarray(basis, dtype=np.float64)
        if B.ndim != 2 or B.shape[0] != self.dim or B.shape[1] < 1 or not np.all(np.isfinite(B)):
            raise GenieInputError(f"basis must be a finite ({self.dim}, r) array, got shape {B.shape}")
        if self._basis is not None and all(self._coordinates(b) is not None for b in B.T):
            return
        self._basis, self._basis_pinv = B, np.asarray(np.linalg.pinv(B), dtype=np.float64)
        B32 = B.astype(np.float32)
        self._cache.set_basis(B32)
        self._corner_projected = self._corner_features @ B32
        if self._store is not None:
            self._store.reproject(B32)

    @property
    def basis(self) -> NDArray[np.float64] | None:
        """The basis (D, r) parameters are projected onto, or None."""
        return self._basis

    @property
    def band_room(self) -> int:
        """Bytes of the memory budget left beside the coarse level, for a band store and the cache."""
        return self.memory_budget - self._corner_features.nbytes

    def band_bytes(self, blocks: int, full: bool) -> int:
        """Return the bytes of a band store of ``blocks`` blocks: float32, D columns if ``full``, plus the basis' r."""
        r = 0 if self._basis is None else self._basis.shape[1]
        return blocks * self.block**3 * ((self.dim if full else 0) + r) * 4

    def store_band(self, blocks: ArrayLike, full: bool = True, progress: bool = False) -> BandFeatureStore:
        """Keep the features of ``blocks`` (n,) for good: no later mesh evaluates the network for them.

        Parameters
        ----------
        blocks : (n,) int array
            Flat block indices (e.g. :func:`~genie_inr.mesh.reachable_band.reachable_blocks`), in the
            order to evaluate them: without ``full``, the first ones also fill the least-recently-used
            cache's full features while it has room.
        full : bool
            Keep the full features (D columns, every theta); else only their projection onto the basis
            (see :meth:`set_basis`), which serves theta in its span only.
        progress : bool
            Show a progress bar over the blocks evaluated.

        Blocks the previous store holds are reused, the rest come from the network in batches. The
        least-recently-used cache gets what is left of ``memory_budget``. Returns the store.
        """
        b = np.unique(np.asarray(blocks, dtype=np.int64), return_index=True)
        order = b[0][np.argsort(b[1])]
        if len(order) and (order[0] < 0 or order.max() >= self.num_blocks**3):
            raise GenieInputError(f"block indices must lie in 0..{self.num_blocks**3 - 1}")
        if not full and self._basis is None:
            raise GenieInputError("a band store of projected features needs a basis: call set_basis first")
        r = 0 if self._basis is None else self._basis.shape[1]
        block_bytes = self.block**3 * self.dim * 4
        self.capacity = max(0, (self.band_room - self.band_bytes(len(order), full)) // block_bytes)
        self._cache.set_capacity(self.capacity)
        old = self._store
        if (
            old is not None
            and np.array_equal(old.blocks, np.sort(order))
            and (old.full is not None) == full
            and (old.projected is not None) == (r > 0)
        ):
            return old  # the same blocks, kept the same way (an undo or a reset back to a stored band)

        def keep_full(batch: NDArray[np.int64], features: NDArray[np.float32]) -> None:
            self._cache.insert(batch, features)

        basis32 = None if self._basis is None else self._basis.astype(np.float32)
        previous, self._store = self._store, None
        self._store = band_feature_store(
            self.num_blocks**3,
            order,
            self.dim,
            self._evaluate_blocks,
            self._block_nodes,
            basis32,
            full,
            previous,
            max(1, self.batch_size // self.block**3),
            progress,
            None if full else keep_full,
        )
        return self._store

    @property
    def stored_blocks(self) -> int:
        """Blocks held in the band store (:meth:`store_band`), 0 without one."""
        return 0 if self._store is None else len(self._store)

    @property
    def stored_bytes(self) -> int:
        """Bytes of the band store's features (:meth:`store_band`), 0 without one."""
        return 0 if self._store is None else self._store.nbytes

    @property
    def cached_blocks(self) -> int:
        """Blocks held in the least-recently-used cache now."""
        return len(self._cache)

    def _coordinates(self, t: NDArray[np.float64]) -> NDArray[np.float32] | None:
        """Return theta's coordinates in the basis, or None when it has no basis or theta is outside the span."""
        if self._basis is None or self._basis_pinv is None:
            return None
        c = self._basis_pinv @ t
        if np.linalg.norm(self._basis @ c - t) > 1e-9 * max(1.0, float(np.linalg.norm(t))):
            return None
        return c.astype(np.float32)

    @property
    def cache_bytes(self) -> int:
        """Bytes of cached features held now."""
        stored = 0 if self._store is None else self._store.nbytes
        return int(self._corner_features.nbytes + self._cache.nbytes + stored)

    @property
    def cache_device(self) -> torch.device:
        """Where the band's features live and the mat-vec runs: the model's CUDA device, or the host."""
        return self._cache.device

    def _block_nodes(self, blocks: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return flat grid indices (n, block^3) of the nodes each block owns (clipped at the border)."""
        return self._local_nodes(np.stack(np.unravel_index(blocks, (self.num_blocks,) * 3), axis=-1), self._local)

    def _local_nodes(self, block_ijk: NDArray[np.int64], local: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return flat grid indices (n, m) of the nodes at ``local`` (m, 3) offsets in blocks ``block_ijk`` (n, 3)."""
        R = self.resolution
        nodes = np.minimum(block_ijk[:, None, :] * self.block + local[None], R - 1)
        return (nodes[..., 0] * R + nodes[..., 1]) * R + nodes[..., 2]

    def _nodes_of(self, blocks: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return flat node indices (n, block^3) of blocks, looked up for stored and cached ones."""
        nodes = np.empty((len(blocks), self.block**3), dtype=np.int64)
        todo = np.ones(len(blocks), dtype=bool)
        if self._store is not None:
            stored = self._store.slots(blocks)
            held = stored >= 0
            if held.all():
                return self._store.nodes[stored]
            nodes[held] = self._store.nodes[stored[held]]
            todo &= ~held
        slots = self._cache.slots(blocks)
        cached = todo & (slots >= 0)
        nodes[cached] = self._cache.slot_nodes(slots[cached])
        todo &= ~cached
        if todo.any():
            nodes[todo] = self._block_nodes(blocks[todo])
        return nodes

    def _evaluate_blocks(self, blocks: NDArray[np.int64]) -> NDArray[np.float32]:
        """Return network features (n, block^3, D) of the blocks' nodes."""
        return self._host_features(self._block_points(blocks)).reshape(len(blocks), self.block**3, self.dim)

    def _host_features(self, points: NDArray[np.float64]) -> NDArray[np.float32]:
        """Return network features (n, D) float32 on the host of points (n, 3), from a model on any device."""
        if model_device(self.model).type == "cpu":
            return host_features(self.model, points, self.bias)
        return feature_tensor(self.model, points, self.bias, chunk_size=self.batch_size).float().cpu().numpy()

    def _evaluate_blocks_on_device(self, blocks: NDArray[np.int64]) -> torch.Tensor:
        """Return network features (n, block^3, D) of the blocks' nodes as a float32 tensor on the model's device."""
        H = feature_tensor(self.model, self._block_points(blocks), self.bias, chunk_size=self.batch_size)
        return H.float().reshape(len(blocks), self.block**3, self.dim)

    def _block_points(self, blocks: NDArray[np.int64]) -> NDArray[np.float64]:
        """Return the grid points (n block^3, 3) of the blocks' nodes, block by block."""
        idx = self._block_nodes(blocks).reshape(-1)
        R = self.resolution
        i, j, k = np.unravel_index(idx, (R, R, R))
        return np.stack([self._axis[i], self._axis[j], self._axis[k]], axis=-1)

    @property
    def corner_features(self) -> NDArray[np.float32]:
        """Features ((nb + 1)^3, D) of the coarse level's corners, flat in C order (read-only view)."""
        view = self._corner_features.view()
        view.flags.writeable = False
        return view

    @property
    def margin(self) -> float:
        """|f| beyond which a corner keeps its block inactive: ``lipschitz`` times the block's half-diagonal."""
        return float(self.lipschitz * self.block * self.step * np.sqrt(3.0) / 2.0)

    def blocks_near_zero(self, corner_lo: ArrayLike, corner_hi: ArrayLike) -> NDArray[np.bool_]:
        """Return blocks (nb, nb, nb) the coarse test activates for corner values anywhere in [lo, hi].

        ``corner_lo``, ``corner_hi`` ((nb + 1)^3,) bound each corner's value; a block stays inactive
        only if all 8 of its corners have lo > margin, or all have hi < -margin (:attr:`margin`).
        With lo = hi = the values of one theta this is the coarse test of :meth:`mesh`.
        """
        return self._near_zero(*self._block_corner_range(np.asarray(corner_lo), np.asarray(corner_hi)))

    def _near_zero(self, lo: NDArray, hi: NDArray) -> NDArray[np.bool_]:
        """Return blocks whose corner range [lo, hi] (nb, nb, nb) comes within the coarse margin of zero."""
        return ~((lo > self.margin) | (hi < -self.margin))

    def _block_corner_range(self, corner_lo: NDArray, corner_hi: NDArray) -> tuple[NDArray, NDArray]:
        """Return (min of lo, max of hi) (nb, nb, nb) over each block's 8 corners."""
        n = self.num_blocks + 1
        lo, hi = corner_lo.reshape(n, n, n), corner_hi.reshape(n, n, n)
        for axis in range(3):  # the 8 corners' extremes, one axis at a time (3 passes instead of 7)
            upper, lower = _shifted(axis)
            lo, hi = np.minimum(lo[lower], lo[upper]), np.maximum(hi[lower], hi[upper])
        return lo, hi

    def _active_blocks(self, corner_values: NDArray[np.float32]) -> tuple[NDArray[np.bool_], NDArray[np.int8]]:
        """Return (active (nb, nb, nb), sign of each block's corners) from the coarse level's values."""
        lo, hi = self._block_corner_range(corner_values, corner_values)
        active = self._near_zero(lo, hi)
        sign = np.where(lo > 0, 1, -1).astype(np.int8)
        return active, sign

    def blocks_by_distance(self, theta: ArrayLike, blocks: ArrayLike) -> NDArray[np.int64]:
        """Return ``blocks`` (n,) ordered by how far theta's corner values keep each from zero, nearest first."""
        c = self._corner_features @ self._checked_theta(theta).astype(np.float32)
        lo, hi = self._block_corner_range(c, c)
        gap = np.maximum(np.maximum(lo, -hi), 0.0).reshape(-1)
        b = np.asarray(blocks, dtype=np.int64)
        if b.ndim != 1 or (len(b) and (b.min() < 0 or b.max() >= gap.size)):
            raise GenieInputError(f"block indices must be a flat list in [0, {gap.size})")
        return b[np.argsort(gap[b], kind="stable")]

    def _checked_theta(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Return theta as float64 (D,), or raise GenieInputError for a wrong size or NaN/Inf entries."""
        t = np.asarray(theta, dtype=np.float64)
        if t.shape != (self.dim,):
            raise GenieInputError(f"parameter vector has {t.size} entries, the features have {self.dim}")
        if not np.all(np.isfinite(t)):
            raise GenieInputError("parameter vector holds NaN or Inf values")
        return t

    def field(self, theta: ArrayLike) -> NDArray[np.float32]:
        """Return grid values (R, R, R): exact on active blocks, a constant of the right sign elsewhere.

        The array is the mesher's own buffer, overwritten by the next call.
        """
        self._fill_field(theta)
        return self._volume

    def _fill_field(self, theta: ArrayLike, signs_suffice: bool = False) -> _FieldPass:
        """Write theta's grid values into the mesher's buffer (see :meth:`field`); return what the pass found.

        ``signs_suffice``: the values go to a marching cubes that reads only the signs of nodes on edges
        without a sign change (flying edges). Then, where the full features serve theta (129 columns, not the
        basis' few), an inactive upper neighbour of active blocks keeps its constant where
        :meth:`_certified_signs` shows that every edge into it from a computed node keeps one sign; otherwise
        (Lewiner's mask and its tests of ambiguous cells read values) every upper neighbour of an active block
        gets its true values, as the cells of active blocks read them.
        """
        t = self._checked_theta(theta)
        theta32 = t.astype(np.float32)
        t0 = time.perf_counter()
        coords = self._coordinates(t)
        if coords is None:
            corner_values = self._corner_features @ theta32
        else:
            corner_values = self._corner_projected @ coords
        active, sign = self._active_blocks(corner_values)
        nb = self.num_blocks
        seconds_network = 0.0
        evaluated = 0
        computed = _ComputedBlocks(nb, self.block)
        flat = self._volume.reshape(-1)
        all_values: NDArray[np.float32] | None = None

        def fill(todo: NDArray[np.int64]) -> None:
            nonlocal all_values, evaluated, seconds_network
            if len(todo):
                computed.mask.reshape(-1)[todo] = True
                todo = self._fill_stored(todo, theta32, coords, computed)
            if len(todo):
                tn = time.perf_counter()
                cached, overflow, n_eval = self._cache.fetch(todo)
                evaluated += n_eval
                if len(cached):
                    if all_values is None or n_eval:
                        # One contiguous mat-vec over the whole cache beats gathering the needed blocks first.
                        all_values = self._cache.slot_values(theta32, coords)
                    slots = self._cache.slots(cached)
                    values = all_values[slots]
                    flat[self._cache.slot_nodes(slots)] = values
                    computed.add(cached, values)
                if len(overflow):
                    log.warning(
                        "narrow band needs %d blocks beyond the memory budget; evaluating them uncached", len(overflow)
                    )
                    values = self._evaluate_blocks(overflow) @ theta32
                    flat[self._block_nodes(overflow)] = values
                    computed.add(overflow, values)
                seconds_network += time.perf_counter() - tn if n_eval else 0.0

        # The certificate costs about what a narrow mat-vec (theta in the basis' span: a few columns) saves by it.
        certify = signs_suffice and coords is None and self.certify_neighbours
        while True:
            if not certify:
                fill(np.flatnonzero(blocks_with_upper_neighbours(active) & ~computed.mask))
            else:
                fill(np.flatnonzero(active & ~computed.mask))
                while True:  # until every upper neighbour left out is certified by all its computed lower neighbours
                    upper = blocks_with_upper_neighbours(active) & ~computed.mask
                    doubtful = upper & ~self._certified_signs(upper, computed.mask, sign)
                    if not doubtful.any():
                        break
                    fill(np.flatnonzero(doubtful))
            if not self._repair(active, computed):
                break
        # Blocks that were true values before but are not now, or whose constant flipped sign, get a constant.
        state = np.where(computed.mask, 0, sign).astype(np.int8).reshape(-1)
        stale = np.flatnonzero((state != self._state) & (state != 0))
        if len(stale):
            flat[self._nodes_of(stale)] = state[stale][:, None].astype(np.float32)
        self._state = state
        return _FieldPass(
            computed=computed,
            active_blocks=int(active.sum()),
            evaluated_blocks=evaluated,
            seconds=time.perf_counter() - t0,
            seconds_network=seconds_network,
            matvec_columns=self.dim if coords is None else len(coords),
        )

    def _fill_stored(
        self,
        todo: NDArray[np.int64],
        theta32: NDArray[np.float32],
        coords: NDArray[np.float32] | None,
        computed: _ComputedBlocks,
    ) -> NDArray[np.int64]:
        """Write the values of the blocks in ``todo`` (sorted) that the band store serves; return the others."""
        store = self._store
        if store is None or (store.full is None and (coords is None or store.projected is None)):
            return todo
        slots = store.slots(todo)
        held = slots >= 0
        if not held.any():
            return todo
        s = slots[held]
        values = store.values(s, theta32, coords)
        self._volume.reshape(-1)[store.nodes[s]] = values
        computed.add(todo[held], values)
        return todo[~held]

    def _repair(self, active: NDArray[np.bool_], computed: _ComputedBlocks) -> bool:
        """Activate inactive neighbours across faces with a sign change; return whether any were added.

        The face between blocks k - e and k (along axis e) is block k's lowest layer of owned nodes,
        so its sign range comes from k's own values; k is computed whenever either side is active.
        """
        grown = False
        for axis in range(3):
            upper, lower = _shifted(axis)
            c = computed.face_crossing[axis][upper]
            hi_side, lo_side = active[upper], active[lower]
            add_lower = c & hi_side & ~lo_side
            add_upper = c & lo_side & ~hi_side
            if add_lower.any() or add_upper.any():
                active[lower] |= add_lower
                active[upper] |= add_upper
                grown = True
        return grown

    def _certified_signs(
        self, upper: NDArray[np.bool_], computed: NDArray[np.bool_], sign: NDArray[np.int8]
    ) -> NDArray[np.bool_]:
        """Return the blocks of ``upper`` (nb, nb, nb) whose constant sign their computed lower neighbours confirm.

        Block k's lowest layer of nodes along axis e lies one step from the top layer of block k - e. Where
        k - e holds true values and each of those has k's sign with |f| >= :data:`SIGN_CERTIFICATE_CELLS` x
        lipschitz x step, k's nodes there have that sign too for any field whose gradient stays below that
        many times the assumed bound over one cell: no edge from a computed node into k changes sign, so
        marching cubes that reads signs there (flying edges) meshes the same triangles with k's constant as
        with its true values. Inside k, the constant is right as far as the coarse test is, as for every
        inactive block: for a field steeper than ``lipschitz``, a pocket of the other sign that the coarse
        test misses inside k is left out (computing every upper neighbour would mesh it there, and only
        there). Blocks with no computed lower neighbour across a face pass: grid edges run along one axis,
        so their nodes meet computed nodes across faces only.
        """
        certified = upper.copy()
        threshold = SIGN_CERTIFICATE_CELLS * self.lipschitz * self.step
        flat = self._volume.reshape(-1)
        for axis in range(3):
            up, low = _shifted(axis)
            pairs = upper[up] & computed[low]
            if not pairs.any():
                continue
            lower = np.argwhere(pairs)  # (n, 3) block coordinates of k - e
            top = flat[self._local_nodes(lower, self._top_layers[axis])]
            k = lower.copy()
            k[:, axis] += 1
            s = sign[k[:, 0], k[:, 1], k[:, 2]].astype(np.float32)[:, None]
            doubtful = k[~(top * s >= threshold).all(axis=1)]
            certified[doubtful[:, 0], doubtful[:, 1], doubtful[:, 2]] = False
        return certified

    def _crossing_blocks(self, field: _FieldPass) -> NDArray[np.bool_]:
        """Return blocks (nb, nb, nb) whose cells can hold a sign change, for marching cubes' mask.

        Block k's cells use the nodes owned by k and by its upper neighbours k + e, e in {0, 1}^3,
        so it is needed only if the value range over those 8 blocks straddles zero.
        """
        computed = field.computed
        le8, ge8 = computed.nonpositive.copy(), computed.nonnegative.copy()
        for axis in range(3):  # over k + {0, 1}^3, one axis at a time
            upper, lower = _shifted(axis)
            le8[lower] |= le8[upper]
            ge8[lower] |= ge8[upper]
        return computed.mask & le8 & ge8

    def mesh(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return (V, F) of the zero level set of theta (D,), in the normalized frame.

        Raises
        ------
        GenieInputError
            If theta has the wrong size or the field has no zero crossing on the grid.
        """
        field = self._fill_field(theta, signs_suffice=self.marching_cubes == "flying-edges")
        t0 = time.perf_counter()
        if field.active_blocks == 0:
            raise GenieInputError("the field has no zero crossing on the grid: nothing to mesh")
        V, F = crossing_blocks_mesh(
            self._volume, self._crossing_blocks(field), self.block, self.step, self.marching_cubes
        )
        seconds_mc = time.perf_counter() - t0
        self.last_stats = RemeshStats(
            active_blocks=field.active_blocks,
            computed_blocks=int(field.computed.mask.sum()),
            evaluated_blocks=field.evaluated_blocks,
            cached_blocks=len(self._cache),
            cache_bytes=self.cache_bytes,
            seconds_field=field.seconds,
            seconds_network=field.seconds_network,
            seconds_marching_cubes=seconds_mc,
            matvec_columns=field.matvec_columns,
        )
        if len(F) == 0:
            raise GenieInputError("the field has no zero crossing on the grid: nothing to mesh")
        return V, F

    def marching_cubes_input(self, theta: ArrayLike) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        """Return (grid values (R, R, R), crossing blocks (nb, nb, nb)): what :meth:`mesh` hands to marching cubes.

        The values are the mesher's own buffer (see :meth:`field`), overwritten by the next call;
        :func:`~genie_inr.mesh.block_marching.crossing_blocks_mesh` of the pair is theta's mesh.
        """
        return self._volume, self._crossing_blocks(self._fill_field(theta))
