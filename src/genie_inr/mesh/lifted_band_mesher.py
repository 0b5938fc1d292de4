"""Narrow-band meshing of a lifted model: the band's base features and partition values cached, not its lifted features.

:class:`~genie_inr.mesh.NarrowBandMesher` caches each node's features h(x) and meshes theta by a mat-vec. A
lifted model's features kron(psi(x), [h(x); 1]) are K times wider, so there the cache would hold K times the
band (or, at 128^3, not even the coarse level within the default budget). :class:`LiftedBandMesher` runs the
same three steps with the building blocks of :mod:`genie_inr.mesh.block_classification`,
:mod:`genie_inr.mesh.block_grid` and :mod:`genie_inr.mesh.block_marching`, but keeps per node what
:meth:`genie_inr.lift.LiftedModel.forward` evaluates: a(x) = [h(x); 1], the P nonzero partition values and
the node's knot cell. The field of lifted parameters (w_k) at a node is

    f(x) = sum_p psi_p(x) w_{k_p}^T a(x),

per knot cell one product of its nodes' features with its P functions' weights, then the psi-weighted sum.
Every cell with a sign change lies in a computed block, so the mesh equals the dense one (up to float32
rounding), as for the plain mesher. :func:`band_mesher` picks the mesher a model needs.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.mesh.band_settings import BandOptions, BandSettings
from genie_inr.mesh.block_classification import (
    ComputedBlocks,
    activate_crossed_neighbours,
    active_blocks,
    blocks_with_upper_neighbours,
)
from genie_inr.mesh.block_grid import BlockGrid, band_block_capacity
from genie_inr.mesh.block_marching import crossing_blocks, crossing_blocks_mesh
from genie_inr.model import EditableModel

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from genie_inr.mesh.narrow_band import NarrowBandMesher


@dataclass(frozen=True)
class _Nodes:
    """What a lifted field needs of n nodes: base features (n, D + 1), partition values (n, P), knot cells (n,)."""

    A: NDArray[np.float32]
    psi: NDArray[np.float32]
    cells: NDArray[np.int64]

    @property
    def nbytes(self) -> int:
        return int(self.A.nbytes + self.psi.nbytes + self.cells.nbytes)

    def rows(self, index: slice) -> _Nodes:
        """Return a copy of the nodes ``index`` (a cached block must not keep the whole batch alive)."""
        return _Nodes(self.A[index].copy(), self.psi[index].copy(), self.cells[index].copy())


class LiftedBandMesher:
    """Mesh the zero level set of a lifted model's field for any lifted theta, on a resolution^3 grid.

    Parameters mean what they mean for :class:`~genie_inr.mesh.NarrowBandMesher`; theta is the lifted
    head's parameters, K (D + 1) entries, plus the lifted layer's own bias last when ``bias``.

    Examples
    --------
    >>> import torch
    >>> from genie_inr.lift import lift
    >>> from genie_inr.mesh import extract_mesh
    >>> from genie_inr.model import Siren, SirenConfig, head_parameters
    >>> torch.manual_seed(0)  # doctest: +ELLIPSIS
    <torch._C.Generator object at ...>
    >>> model = Siren(SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=()))
    >>> with torch.no_grad():
    ...     _ = model.final.bias.fill_(-0.05)  # a field with a zero level set
    >>> lifted = lift(model, cells=4)
    >>> V, F = LiftedBandMesher(lifted, resolution=24).mesh(head_parameters(lifted, 0))
    >>> Vd, Fd = extract_mesh(lifted, 24)
    >>> V.shape == Vd.shape and bool(np.abs(V - Vd).max() < 1e-5)
    True
    """

    def __init__(
        self,
        model: LiftedModel,
        resolution: int = 256,
        **options: Unpack[BandOptions],
    ) -> None:
        settings = BandSettings(resolution, **options)
        if not isinstance(model, LiftedModel):
            raise GenieInputError(f"a LiftedBandMesher meshes lifted models, got {type(model).__name__}")
        self.model = model
        self.marching_cubes = settings.marching_cubes
        self.grid = BlockGrid(settings.resolution, settings.block)
        self.resolution, self.block, self.step = self.grid.resolution, self.grid.block, self.grid.step
        self.num_blocks = self.grid.num_blocks
        self.bias = settings.bias
        self.lipschitz = settings.lipschitz
        partition = model.partition
        self.num_functions, self.function_dim = partition.num_functions, model.function_dim
        self.dim = self.num_functions * self.function_dim + int(self.bias)
        """Entries of theta."""
        self._functions = _cell_functions(partition.functions_per_axis, partition.degree)
        self._corners = self._nodes(self.grid.corner_points())
        block_bytes = self.block**3 * ((self.function_dim + partition.support_size) * 4 + 8)
        self.memory_budget = settings.memory_budget
        self.capacity = band_block_capacity(
            self.memory_budget, self._corners.nbytes, block_bytes, self.resolution, self.block
        )
        self._cache: OrderedDict[int, _Nodes] = OrderedDict()
        self.values = np.ones((self.resolution,) * 3, dtype=np.float32)
        """(R, R, R) the last field: true on the computed blocks, a constant of its sign elsewhere."""
        self._state = np.ones(self.num_blocks**3, dtype=np.int8)  # +1/-1: that constant is written; 0: true values
        self.seconds_network = 0.0
        """Time spent evaluating the network for blocks not cached, over the mesher's life."""

    @property
    def margin(self) -> float:
        """|f| beyond which a corner keeps its block inactive: ``lipschitz`` times the block's half-diagonal."""
        return float(self.lipschitz * self.block * self.step * np.sqrt(3.0) / 2.0)

    @property
    def cached_blocks(self) -> int:
        """Blocks whose nodes are cached now."""
        return len(self._cache)

    @property
    def cache_bytes(self) -> int:
        """Bytes held: the coarse level's nodes and the cached blocks'."""
        return self._corners.nbytes + sum(n.nbytes for n in self._cache.values())

    def _nodes(self, points: NDArray[np.float64]) -> _Nodes:
        s = self.model.partition.sparse_values(points.astype(np.float32).astype(np.float64))  # the network's points
        A = feature_matrix(self.model.base, points, bias=True).astype(np.float32)
        return _Nodes(A, s.values.astype(np.float32), s.cells)

    def _values(self, nodes: _Nodes, W: NDArray[np.float32], offset: float) -> NDArray[np.float32]:
        """Return sum_p psi_p w_{k_p}^T a at the nodes (n,), cell by cell, plus the lifted layer's bias."""
        out = np.empty(len(nodes.cells), dtype=np.float32)
        order = np.argsort(nodes.cells, kind="stable")
        cells = nodes.cells[order]
        starts = np.flatnonzero(np.r_[True, cells[1:] != cells[:-1]])
        for start, end in zip(starts, np.r_[starts[1:], len(order)], strict=True):
            rows = order[start:end]
            g = nodes.A[rows] @ W[self._functions[cells[start]]].T
            out[rows] = np.einsum("ij,ij->i", g, nodes.psi[rows])
        return out + np.float32(offset)

    def _block_nodes(self, blocks: NDArray[np.int64]) -> list[_Nodes]:
        """Return the nodes of each block, cached (least recently used evicted) or evaluated now."""
        missing = [int(b) for b in blocks if int(b) not in self._cache]
        if missing:
            t0 = time.perf_counter()
            evaluated = self._nodes(self.grid.block_points(np.asarray(missing, dtype=np.int64)))
            n = self.block**3
            fresh = {b: evaluated.rows(slice(i * n, (i + 1) * n)) for i, b in enumerate(missing)}
            self.seconds_network += time.perf_counter() - t0
        else:
            fresh = {}
        out = []
        for b in blocks.tolist():
            nodes = self._cache.get(b)
            if nodes is None:
                nodes = fresh[b]
                if self.capacity > 0:
                    self._cache[b] = nodes
                    while len(self._cache) > self.capacity:
                        self._cache.popitem(last=False)
            else:
                self._cache.move_to_end(b)
            out.append(nodes)
        return out

    def field(self, theta: ArrayLike) -> NDArray[np.float32]:
        """Return the grid values (R, R, R): exact on computed blocks, a constant of the right sign elsewhere."""
        return self._fill(theta)[0]

    def _fill(self, theta: ArrayLike) -> tuple[NDArray[np.float32], ComputedBlocks]:
        t = np.asarray(theta, dtype=np.float64)
        if t.shape != (self.dim,) or not np.all(np.isfinite(t)):
            raise GenieInputError(f"parameter vector must hold {self.dim} finite entries, got shape {t.shape}")
        W = (
            t[: self.num_functions * self.function_dim]
            .reshape(self.num_functions, self.function_dim)
            .astype(np.float32)
        )
        offset = float(t[-1]) if self.bias else 0.0
        nb, grid = self.num_blocks, self.grid
        active, sign = active_blocks(self._values(self._corners, W, offset), nb, self.margin)
        computed = ComputedBlocks(nb, self.block)
        flat = self.values.reshape(-1)
        while True:
            todo = np.flatnonzero(blocks_with_upper_neighbours(active) & ~computed.mask)
            if len(todo):
                nodes = self._block_nodes(todo)
                stacked = _Nodes(
                    np.concatenate([n.A for n in nodes]),
                    np.concatenate([n.psi for n in nodes]),
                    np.concatenate([n.cells for n in nodes]),
                )
                values = self._values(stacked, W, offset).reshape(len(todo), -1)
                flat[grid.block_nodes(todo)] = values
                computed.mask.reshape(-1)[todo] = True
                computed.add(todo, values)
            if not activate_crossed_neighbours(active, computed):
                break
        # Blocks that held true values before but not now, or whose constant flipped sign, get a constant.
        state = np.where(computed.mask, 0, sign).astype(np.int8).reshape(-1)
        stale = np.flatnonzero((state != self._state) & (state != 0))
        if len(stale):
            flat[grid.block_nodes(stale)] = state[stale][:, None].astype(np.float32)
        self._state = state
        return self.values, computed

    def mesh(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return (V, F) of the zero level set of the lifted parameters theta, in the normalized frame."""
        values, computed = self._fill(theta)
        crossing = crossing_blocks(computed)
        if not crossing.any():
            raise GenieInputError("the field has no zero crossing on the grid: nothing to mesh")
        V, F = crossing_blocks_mesh(values, crossing, self.block, self.step, self.marching_cubes)
        if len(F) == 0:
            raise GenieInputError("the field has no zero crossing on the grid: nothing to mesh")
        return V, F


def _cell_functions(m: int, degree: int) -> NDArray[np.int64]:
    """Return the P functions of every knot cell ((m - degree)^3, P), in the partition's order (C-order offsets)."""
    S, n = m - degree, degree + 1
    spans = np.stack(np.unravel_index(np.arange(S**3), (S, S, S)), axis=1)  # (cells, 3)
    offsets = np.stack(np.unravel_index(np.arange(n**3), (n, n, n)), axis=1)  # (P, 3)
    k = spans[:, None, :] + offsets[None, :, :]
    return np.asarray((k[..., 0] * m + k[..., 1]) * m + k[..., 2], dtype=np.int64)


def band_mesher(
    model: EditableModel, resolution: int = 256, **options: Unpack[BandOptions]
) -> NarrowBandMesher | LiftedBandMesher:
    """Return the narrow-band mesher a model needs: :class:`LiftedBandMesher` for a lifted model, else
    :class:`~genie_inr.mesh.NarrowBandMesher`; both mesh theta with ``mesh(theta)``."""
    if isinstance(model, LiftedModel):
        return LiftedBandMesher(model, resolution, **options)
    from genie_inr.mesh.narrow_band import NarrowBandMesher

    return NarrowBandMesher(model, resolution, **options)
