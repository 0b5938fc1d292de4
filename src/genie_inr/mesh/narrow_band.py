"""Fast re-meshing of last-layer edits: features cached in a narrow band, refined coarse to fine.

A last-layer edit changes only theta in f(x) = [h(x); 1] . theta, so the features h of the grid
nodes never change. :class:`NarrowBandMesher` keeps them only where the surface can be, in three steps,
each in its own module:

1. **Classify blocks** (:mod:`genie_inr.mesh.block_classification`): the features of the block corners
   (every ``block``-th grid node per axis, :mod:`genie_inr.mesh.block_grid`) are stored densely. For a
   new theta, their values tell which blocks of ``block^3`` cells can hold the zero level set; for flying
   edges a certificate leaves some upper neighbours of those blocks at a constant of their sign.
2. **Field pass** (:mod:`genie_inr.mesh.field_pass`): only the nodes of active blocks get their values,
   a mat-vec with cached float32 features. Blocks seen for the first time are evaluated through the
   network once and cached (:class:`~genie_inr.mesh.block_cache.BlockFeatureCache`), least recently used
   blocks are evicted beyond ``memory_budget`` bytes, so the band follows the surface as sliders move it.
   A repair pass activates the inactive neighbours of faces with a sign change; inactive blocks get a
   constant of their sign.
3. **March the crossing blocks** (:mod:`genie_inr.mesh.block_marching`): marching cubes runs on the cells
   of blocks whose values straddle zero (:func:`~genie_inr.mesh.block_marching.crossing_blocks_mesh`).

Every cell with a sign change lies in an active block, so the mesh equals the dense one (same vertices
up to float32 rounding of the mat-vec) while costing a mat-vec over a thin band.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_dim, feature_tensor, host_features
from genie_inr.mesh.band_settings import BandOptions, BandSettings
from genie_inr.mesh.band_store import BandFeatureStore, band_feature_store
from genie_inr.mesh.block_cache import BlockFeatureCache
from genie_inr.mesh.block_classification import active_blocks, block_corner_range, near_zero
from genie_inr.mesh.block_grid import BlockGrid, band_block_capacity
from genie_inr.mesh.block_marching import crossing_blocks, crossing_blocks_mesh
from genie_inr.mesh.field_pass import BandField, FieldPass
from genie_inr.model import EditableModel, model_device

if TYPE_CHECKING:
    from typing_extensions import Unpack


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


class NarrowBandMesher:
    """Mesh the zero level set of ``[h(x); 1] . theta`` on a resolution^3 grid, for any theta.

    Parameters
    ----------
    model : nn.Module
        A model with ``features`` and a linear last layer ``final``; only its trunk is used.
    resolution : int
        Grid nodes per axis over [-1, 1]^3, as for :func:`genie_inr.mesh.extract_mesh`.
    batch_size : int
        Points per batch of blocks evaluated at once (a store's batch, a network call on CUDA); on the
        host the network runs on :data:`~genie_inr.gram.HOST_CHUNK` points at a time within it
        (:func:`~genie_inr.gram.host_features`).
    **options
        ``bias``, ``block``, ``lipschitz``, ``memory_budget`` and ``marching_cubes``: see
        :class:`~genie_inr.mesh.band_settings.BandSettings`, which holds their defaults and checks them.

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
        *,
        batch_size: int = 65536,
        **options: Unpack[BandOptions],
    ) -> None:
        settings = BandSettings(resolution, **options)
        self.marching_cubes = settings.marching_cubes
        self.certify_neighbours = True
        """With flying edges, leave certified upper neighbours at their constants
        (:func:`~genie_inr.mesh.block_classification.certified_signs`); False computes every upper neighbour,
        the same triangles at more cost (for comparison)."""
        self.model = model
        self.grid = BlockGrid(settings.resolution, settings.block)
        """The grid and the nodes each block owns."""
        self.resolution = R = self.grid.resolution
        self.bias = settings.bias
        self.block = b = self.grid.block
        self.lipschitz = settings.lipschitz
        self.batch_size = batch_size
        self.dim = feature_dim(model, self.bias)
        self.step = self.grid.step
        self.num_blocks = nb = self.grid.num_blocks  # blocks own nodes [k b, k b + b); cells need node k b + b too
        C = self.grid.corner_points()
        self._corner_features = self._host_features(C)
        block_bytes = b**3 * self.dim * 4
        self.memory_budget = settings.memory_budget
        self.capacity = band_block_capacity(self.memory_budget, self._corner_features.nbytes, block_bytes, R, b)
        device = model_device(model)
        on_device = device.type == "cuda"  # the band's features stay on the GPU, the mat-vec runs there
        evaluate = self._evaluate_blocks_on_device if on_device else self._evaluate_blocks
        self._cache = BlockFeatureCache(nb**3, b**3, self.dim, self.capacity, evaluate, self.grid.block_nodes, device)
        self._field = BandField(self.grid, self._cache, self._evaluate_blocks, self.lipschitz)
        self._volume = self._field.values  # the field pass's buffer, written in place by every pass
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
            self.grid.block_nodes,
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

    def _evaluate_blocks(self, blocks: NDArray[np.int64]) -> NDArray[np.float32]:
        """Return network features (n, block^3, D) of the blocks' nodes."""
        return self._host_features(self.grid.block_points(blocks)).reshape(len(blocks), self.block**3, self.dim)

    def _host_features(self, points: NDArray[np.float64]) -> NDArray[np.float32]:
        """Return network features (n, D) float32 on the host of points (n, 3), from a model on any device."""
        if model_device(self.model).type == "cpu":
            return host_features(self.model, points, self.bias)
        return feature_tensor(self.model, points, self.bias, chunk_size=self.batch_size).float().cpu().numpy()

    def _evaluate_blocks_on_device(self, blocks: NDArray[np.int64]) -> torch.Tensor:
        """Return network features (n, block^3, D) of the blocks' nodes as a float32 tensor on the model's device."""
        H = feature_tensor(self.model, self.grid.block_points(blocks), self.bias, chunk_size=self.batch_size)
        return H.float().reshape(len(blocks), self.block**3, self.dim)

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
        lo, hi = block_corner_range(np.asarray(corner_lo), np.asarray(corner_hi), self.num_blocks)
        return near_zero(lo, hi, self.margin)

    def blocks_by_distance(self, theta: ArrayLike, blocks: ArrayLike) -> NDArray[np.int64]:
        """Return ``blocks`` (n,) ordered by how far theta's corner values keep each from zero, nearest first."""
        c = self._corner_features @ self._checked_theta(theta).astype(np.float32)
        lo, hi = block_corner_range(c, c, self.num_blocks)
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

    def _fill_field(self, theta: ArrayLike, signs_suffice: bool = False) -> FieldPass:
        """Write theta's grid values into the mesher's buffer (see :meth:`field`); return what the pass found.

        ``signs_suffice``: the values go to a marching cubes that reads only the signs of nodes on edges
        without a sign change (flying edges). Then, where the full features serve theta (D columns, not the
        basis' few), the field pass certifies the upper neighbours it may leave at their constants
        (:meth:`~genie_inr.mesh.field_pass.BandField.fill`).
        """
        t = self._checked_theta(theta)
        theta32 = t.astype(np.float32)
        t0 = time.perf_counter()
        coords = self._coordinates(t)
        if coords is None:
            corner_values = self._corner_features @ theta32
        else:
            corner_values = self._corner_projected @ coords
        active, sign = active_blocks(corner_values, self.num_blocks, self.margin)
        # The certificate costs about what a narrow mat-vec (theta in the basis' span: a few columns) saves by it.
        certify = signs_suffice and coords is None and self.certify_neighbours
        return self._field.fill(theta32, coords, active, sign, self._store, certify, t0)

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
            self._volume, crossing_blocks(field.computed), self.block, self.step, self.marching_cubes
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
        return self._volume, crossing_blocks(self._fill_field(theta).computed)
