"""The lifted Gram G' = H'^T H' = sum_i kron(psi_i psi_i^T, a_i a_i^T), accumulated in float64 by knot cell.

Block (k, l) of G' (each (D + 1) x (D + 1)) is sum_i psi_k(x_i) psi_l(x_i) a_i a_i^T; it is zero
unless the supports of k and l meet in a knot cell that holds samples. All points of one cell share
the same P = (degree + 1)^3 functions, and psi_k psi_l factors over the axes into products of two
1D B-splines, B_p(x_j) B_q(x_j): polynomials of degree 2 degree on the cell's span. So a cell needs
only the moments

    M_t = sum_{i in cell} b_t(u_i) a_i a_i^T,   b_t(u) = prod_j b_{t_j}(u_j),

against the (2 degree + 1)^3 tensor-product Bernstein polynomials b_t of the cell's local coordinates
u (125 for degree 2, 343 for degree 3). They are one product of the symmetric outer products a_i a_i^T
((D + 1)(D + 2) / 2 values a point) with the Bernstein weights: N (2 degree + 1)^3 (D + 1)(D + 2) / 2
multiply-adds, against N (P (D + 1))^2 / 2 for the cell's rows kron(psi, a) and N (K (D + 1))^2 / 2 for
the dense H'^T H'. Each cell's P^2 blocks then follow from its moments by the Bernstein coefficients of
the B-spline products (:class:`CellMoments`). Every weight and coefficient is nonnegative, so no
cancellation enters the sums, and G' is exactly symmetric: blocks (k, l) and (l, k) are one moment.

A function with no samples has zero rows and columns in G' and zero entries in H'^T y, so the
ridge gives it exactly zero change (:mod:`genie_inr.lift.lifted_ridge`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import scipy.sparse
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.lift.lifted_features import LiftedFeatures
from genie_inr.lift.lifted_model import LiftedModel

CELL_ROWS = 2048
"""Samples of one cell processed at a time: bounds the temporaries to CELL_ROWS x (D + 1)(D + 2) / 2 values."""


@dataclass(frozen=True)
class CellMoments:
    """The Gram blocks of one knot cell: block (p, q) of its functions is ``moments[pair_index[p, q]]``."""

    functions: NDArray[np.int64]
    """(P,) the cell's functions k, in the partition's order (offsets (j_1, j_2, j_3) in C order)."""
    moments: NDArray[np.float64]
    """(Q^3, D + 1, D + 1) symmetric sums over the cell's samples of prod_j B_{p_j}(x_j) B_{q_j}(x_j) a a^T, one per
    triple of unordered per-axis pairs {p_j, q_j}, Q = (degree + 1)(degree + 2) / 2."""
    pair_index: NDArray[np.int64]
    """(P, P) the moment of each block: the triple of per-axis pairs {p_j, q_j}."""

    def block(self, p: int, q: int) -> NDArray[np.float64]:
        """Return sum over the cell's samples of psi_p psi_q a a^T, (D + 1, D + 1), for its p-th and q-th functions."""
        return self.moments[self.pair_index[p, q]]


def _pair_index(degree: int) -> NDArray[np.int64]:
    """Return each block's moment index (P, P): per axis, the unordered pair in ``triu_indices`` order."""
    n = degree + 1
    iu, ju = np.triu_indices(n)
    pair = np.empty((n, n), dtype=np.int64)
    pair[iu, ju] = pair[ju, iu] = np.arange(len(iu))
    offsets = np.stack(np.unravel_index(np.arange(n**3), (n, n, n)), axis=1)  # (P, 3)
    per_axis = pair[offsets[:, None, :], offsets[None, :, :]]  # (P, P, 3)
    Q = len(iu)
    return (per_axis[..., 0] * Q + per_axis[..., 1]) * Q + per_axis[..., 2]


def _bernstein_values(u: NDArray[np.float64], degree: int) -> NDArray[np.float64]:
    """Return the Bernstein polynomials of degree ``degree`` at u (n,), shape (n, degree + 1)."""
    t = np.arange(degree + 1)
    binomial = np.array([math.comb(degree, k) for k in t], dtype=np.float64)
    return binomial * u[:, None] ** t * (1.0 - u[:, None]) ** (degree - t)


def cell_moments(features: LiftedFeatures, chunk_rows: int = CELL_ROWS) -> Iterator[CellMoments]:
    """Yield the :class:`CellMoments` of every knot cell that holds samples, in increasing cell order.

    The moments are accumulated against the (2 degree + 1)^3 tensor-product Bernstein polynomials of the
    cell (125 for degree 2, 343 for degree 3), fewer than the Q^3 pair products, and converted to the pair
    products once per cell with :meth:`~genie_inr.lift.BSplinePartition.product_bernstein_coefficients`
    (B-spline products have nonnegative Bernstein coefficients, so this adds no cancellation either).
    """
    if chunk_rows < 1:
        raise GenieInputError(f"chunk_rows must be at least 1, got {chunk_rows}")
    psi, A, partition = features.psi, features.A, features.partition
    pair_index = _pair_index(partition.degree)
    S = partition.spans_per_axis
    coefficients = partition.product_bernstein_coefficients()  # (S, Q, T)
    Q, T = coefficients.shape[1:]
    d = features.function_dim
    tu, tv = np.triu_indices(d)
    offsets = np.r_[0, np.cumsum(np.arange(d, 0, -1))]
    AT = np.ascontiguousarray(A.T)
    order = np.argsort(psi.cells, kind="stable")
    sorted_cells = psi.cells[order]
    starts = np.flatnonzero(np.r_[True, sorted_cells[1:] != sorted_cells[:-1]])
    ends = np.r_[starts[1:], len(order)]
    for start, end in zip(starts, ends, strict=True):
        rows = order[start:end]
        packed = np.zeros((len(tu), T**3))  # packed[(i, j), t]: sum of b_t(x) a_i a_j, i <= j
        for r in np.array_split(rows, -(-len(rows) // chunk_rows)):
            b = [_bernstein_values(psi.local[r, j], T - 1) for j in range(3)]
            W = (b[0][:, :, None, None] * b[1][:, None, :, None] * b[2][:, None, None, :]).reshape(len(r), -1)
            aT = AT[:, r]
            outer = np.empty((len(tu), len(r)))
            for i in range(d):  # rows of the upper triangle: contiguous, cheaper than one fancy-index gather
                np.multiply(aT[i], aT[i:], out=outer[offsets[i] : offsets[i + 1]])
            packed += outer @ W
        c = [coefficients[s] for s in np.unravel_index(int(sorted_cells[start]), (S, S, S))]  # (Q, T) per axis
        pairs = packed.reshape(len(tu), T, T, T)
        for axis in range(3):  # contract one Bernstein index with its axis' coefficients; Q moves to the end
            pairs = np.tensordot(pairs, c[axis], axes=([1], [1]))
        flat = pairs.reshape(len(tu), Q**3).T
        moments = np.empty((Q**3, d, d))
        moments[:, tu, tv] = flat
        moments[:, tv, tu] = flat
        yield CellMoments(psi.indices[rows[0]], moments, pair_index)


def _add_upper_blocks(G: NDArray[np.float64], cell: CellMoments, position: NDArray[np.int64], d: int) -> None:
    """Add the cell's blocks (p, q) of functions held in G into G's upper block triangle.

    ``position`` (K,) gives each function's block row in G, -1 for a function G does not hold; it increases
    with the function, as the cell's functions do, so a pair p <= q lands on or above the diagonal.
    """
    local = position[cell.functions]
    kept = np.flatnonzero(local >= 0).tolist()
    for a, p in enumerate(kept):
        i = int(local[p])
        rows = G[i * d : (i + 1) * d]
        for q in kept[a:]:
            j = int(local[q])
            rows[:, j * d : (j + 1) * d] += cell.moments[cell.pair_index[p, q]]


def _mirror_upper_blocks(G: NDArray[np.float64], d: int) -> None:
    """Copy the transposes of G's upper off-diagonal blocks below the diagonal: G is then exactly symmetric."""
    n = len(G) // d
    for i in range(n):
        upper = G[i * d : (i + 1) * d, (i + 1) * d :]
        G[(i + 1) * d :, i * d : (i + 1) * d] = upper.T


def lifted_gram_bytes(model: LiftedModel) -> int:
    """Return the memory estimate of a lifted edit session's dense G' and one whole factorization, float64.

    Examples
    --------
    >>> from genie_inr.lift import lift
    >>> from genie_inr.model import Siren, SirenConfig
    >>> lifted_gram_bytes(lift(Siren(SirenConfig(hidden_dim=8, hidden_layers=1, skip_in=())), cells=3))
    944784
    """
    dim = model.final.in_features
    return 2 * dim * dim * 8


def lifted_gram(features: LiftedFeatures, chunk_rows: int = CELL_ROWS) -> GramOperator:
    """Return the lifted Gram G' (K (D + 1), K (D + 1)) as a dense float64 :class:`~genie_inr.gram.GramOperator`.

    ``bias`` is False in the operator: the lifted features carry their constants psi_k themselves.
    ``seconds_features`` is 0 (the features were computed by :func:`~genie_inr.lift.lifted_features`).

    Examples
    --------
    >>> from genie_inr.lift import BSplinePartition, LiftedFeatures
    >>> rng = np.random.default_rng(0)
    >>> X, A = rng.uniform(-1, 1, (500, 3)), rng.normal(size=(500, 4))
    >>> partition = BSplinePartition(3)
    >>> f = LiftedFeatures(A, partition.sparse_values(X), partition)
    >>> G = lifted_gram(f).G
    >>> G.shape, bool(np.allclose(G, f.dense().T @ f.dense()))
    ((108, 108), True)
    """
    t0 = time.perf_counter()
    d = features.function_dim
    G = np.zeros((features.dim, features.dim))
    everything = np.arange(features.num_functions, dtype=np.int64)
    for cell in cell_moments(features, chunk_rows):
        _add_upper_blocks(G, cell, everything, d)
    _mirror_upper_blocks(G, d)
    if not np.all(np.isfinite(G)):
        raise GenieInputError("the lifted Gram is not finite (its float64 sums overflow): the features are too large")
    return GramOperator(
        G=G,
        num_points=features.num_points,
        bias=False,
        normalized=False,
        seconds_features=0.0,
        seconds_gram=time.perf_counter() - t0,
    )


def lifted_gram_block(
    features: LiftedFeatures, functions: NDArray[np.int64], chunk_rows: int = CELL_ROWS
) -> NDArray[np.float64]:
    """Return the block of G' among the functions F (n,), sorted: (n (D + 1), n (D + 1)) dense float64.

    The same sums as :func:`lifted_gram` (in the same order, so the entries are equal), without the rest
    of G': what a local solve on few samples needs (the keep-weighted Gram of :mod:`genie_inr.lift.lifted_drag`).
    """
    F = np.asarray(functions, dtype=np.int64)
    d = features.function_dim
    position = np.full(features.num_functions, -1, dtype=np.int64)
    position[F] = np.arange(len(F))
    G = np.zeros((len(F) * d, len(F) * d))
    for cell in cell_moments(features, chunk_rows):
        _add_upper_blocks(G, cell, position, d)
    _mirror_upper_blocks(G, d)
    return G


def lifted_gram_sparse(features: LiftedFeatures, chunk_rows: int = CELL_ROWS) -> scipy.sparse.bsr_array:
    """Return G' as a sparse float64 block matrix, (D + 1) x (D + 1) blocks, only those of functions that meet.

    Only blocks of function pairs that share a sampled knot cell are stored; the values equal
    :func:`lifted_gram`'s up to the order of summation.
    """
    d, K = features.function_dim, features.num_functions
    blocks: dict[tuple[int, int], NDArray[np.float64]] = {}
    for cell in cell_moments(features, chunk_rows):
        functions = cell.functions.tolist()
        for p, k in enumerate(functions):
            for q, m in enumerate(functions):
                piece = cell.block(p, q)
                if (k, m) in blocks:
                    blocks[(k, m)] += piece
                else:
                    blocks[(k, m)] = piece.copy()
    keys = sorted(blocks)
    rows = np.array([k for k, _ in keys], dtype=np.int64)
    indptr = np.searchsorted(rows, np.arange(K + 1)).astype(np.int64)
    indices = np.array([m for _, m in keys], dtype=np.int64)
    data = np.stack([blocks[key] for key in keys]) if keys else np.zeros((0, d, d))
    return scipy.sparse.bsr_array((data, indices, indptr), shape=(K * d, K * d), blocksize=(d, d))
