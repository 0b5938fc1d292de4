"""Grid features of a lifted model, kept as base features and partition values: it meshes at the plain model's cost.

A lifted model's features kron(psi(x), [h(x); 1]) are K times wider than the base model's, so
:class:`~genie_inr.mesh.GridFeatures` of them would hold K times the plain grid's memory and its
mat-vec K times the work. :class:`LiftedGridFeatures` keeps what :meth:`genie_inr.lift.LiftedModel.forward`
evaluates instead: the base features a(x) = [h(x); 1] of every node and the P = (degree + 1)^3 nonzero
partition values psi(x). The field of lifted parameters (w_k) is

    f(x) = sum_k psi_k(x) w_k^T a(x),

per knot cell one product of its nodes' features with the weights of its P functions, then the
psi-weighted sum: P (D + 1) multiply-adds a node, in matrix-matrix form. Nodes are stored in cell order,
so each cell's rows are one contiguous block.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.mesh.extraction import MIN_RESOLUTION, grid_points
from genie_inr.mesh.grid_features import GridFeatures

#: Grid nodes evaluated (network and partition) at a time, and rows of one product in :meth:`LiftedGridFeatures.field`.
GRID_CHUNK = 131072


@dataclass(frozen=True)
class LiftedGridFeatures(GridFeatures):
    """A lifted model's grid: ``H`` holds the base features [h; 1] (R^3, D + 1) of the nodes, in knot-cell order.

    ``bias``: theta has the lifted last layer's own bias last (K (D + 1) + 1 entries) or not (K (D + 1)).
    """

    psi: NDArray[np.float32]
    """(R^3, P) the nonzero partition values of each node, in the order of ``H``."""
    order: NDArray[np.int64]
    """(R^3,) the flat grid index of each row of ``H``."""
    starts: NDArray[np.int64]
    """(cells + 1,) rows ``starts[c]:starts[c + 1]`` of ``H`` lie in the c-th knot cell that holds nodes."""
    functions: NDArray[np.int64]
    """(cells, P) the functions of each of those cells, in the order of the columns of ``psi``."""
    num_functions: int
    """K."""

    @property
    def nbytes(self) -> int:
        """Memory held by the cached features and partition values."""
        return int(self.H.nbytes + self.psi.nbytes + self.order.nbytes)

    def field(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Return the SDF values (R, R, R) of lifted parameters theta (K (D + 1) [+ 1],) on the grid."""
        d = self.H.shape[1]
        width = self.num_functions * d
        t = np.asarray(theta, dtype=np.float32)
        if t.shape != (width + int(self.bias),):
            expected = width + int(self.bias)
            raise GenieInputError(f"parameter vector has {t.size} entries, the lifted grid needs {expected}")
        W = t[:width].reshape(self.num_functions, d)
        out = np.empty(len(self.H), dtype=np.float32)
        for c in range(len(self.functions)):
            Wc = W[self.functions[c]].T  # (D + 1, P)
            for start in range(int(self.starts[c]), int(self.starts[c + 1]), GRID_CHUNK):
                end = min(start + GRID_CHUNK, int(self.starts[c + 1]))
                g = self.H[start:end] @ Wc
                out[self.order[start:end]] = np.einsum("ij,ij->i", g, self.psi[start:end])
        if self.bias:
            out += t[-1]
        return out.astype(np.float64).reshape((self.resolution,) * 3)


def lifted_grid_features(model: LiftedModel, resolution: int = 96, bias: bool = True) -> LiftedGridFeatures:
    """Evaluate and store a lifted model's base features and partition values on the resolution^3 grid.

    Memory: R^3 (D + 1) float32 features, as the plain model's grid, plus R^3 P float32 partition values.

    Examples
    --------
    >>> import torch
    >>> from genie_inr.lift import lift
    >>> from genie_inr.mesh import grid_features
    >>> from genie_inr.model import Siren, SirenConfig, head_parameters
    >>> model = Siren(SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=()))
    >>> lifted = lift(model, cells=4)
    >>> plain, grid = grid_features(model, 16), grid_features(lifted, 16)
    >>> type(grid).__name__, grid.H.shape
    ('LiftedGridFeatures', (4096, 17))
    >>> bool(np.abs(grid.field(head_parameters(lifted, 0)) - plain.field(head_parameters(model, 0))).max() < 1e-5)
    True
    """
    if resolution < MIN_RESOLUTION:
        raise GenieInputError(f"resolution must be at least {MIN_RESOLUTION}, got {resolution}")
    X = grid_points(resolution)
    partition = model.partition
    d = model.function_dim
    n, P = len(X), partition.support_size
    psi = np.empty((n, P), dtype=np.float32)
    cells = np.empty(n, dtype=np.int64)
    first = np.empty((partition.spans_per_axis**3, P), dtype=np.int64)
    for start in range(0, n, GRID_CHUNK):
        chunk = X[start : start + GRID_CHUNK].astype(np.float32).astype(np.float64)  # the points the network sees
        s = partition.sparse_values(chunk)
        psi[start : start + len(chunk)] = s.values
        cells[start : start + len(chunk)] = s.cells
        first[s.cells] = s.indices  # every point of a cell has the same functions
    order = np.argsort(cells, kind="stable")
    sorted_cells = cells[order]
    present = np.unique(sorted_cells)
    starts = np.asarray(np.searchsorted(sorted_cells, np.r_[present, sorted_cells[-1] + 1]), dtype=np.int64)
    H = np.empty((n, d), dtype=np.float32)  # evaluated in cell order, so no copy of it is ever permuted
    for start in range(0, n, GRID_CHUNK):
        rows = order[start : start + GRID_CHUNK]
        H[start : start + len(rows)] = feature_matrix(model.base, X[rows], bias=True)
    return LiftedGridFeatures(
        resolution=resolution,
        H=H,
        bias=bias,
        psi=psi[order],
        order=order,
        starts=starts,
        functions=first[present],
        num_functions=partition.num_functions,
    )
