"""The lifted feature matrix H' (N, K (D + 1)), held factored: the base features A and the sparse partition psi.

Row i of H' is kron(psi(x_i), a_i) with a_i = [h(x_i); 1], so H' theta and H'^T y never need H'
itself: with theta viewed as the (K, D + 1) matrix of blocks w_k,

    (H' theta)_i = a_i . sum_k psi_k(x_i) w_k,        (H'^T y)_k = sum_i psi_k(x_i) y_i a_i,

each a sum over the P = (degree + 1)^3 nonzero functions of a point. Everything is float64.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.lift.partition import BSplinePartition, SparsePartition


@dataclass(frozen=True)
class LiftedFeatures:
    """H' = [kron(psi(x_i), a_i)]_i for N sample points, as the base features and the partition values."""

    A: NDArray[np.float64]
    """(N, D + 1) base features with the column of ones, [h(x_i); 1]."""
    psi: SparsePartition
    """The nonzero partition values at the N points."""
    partition: BSplinePartition
    """The partition the values come from."""

    def __post_init__(self) -> None:
        if self.A.ndim != 2 or self.psi.values.shape[0] != self.A.shape[0]:
            raise GenieInputError(
                f"base features {self.A.shape} and partition values {self.psi.values.shape} disagree on N"
            )

    @property
    def num_functions(self) -> int:
        """K, the number of partition functions."""
        return self.partition.num_functions

    @property
    def num_points(self) -> int:
        """N."""
        return int(self.A.shape[0])

    @property
    def function_dim(self) -> int:
        """D + 1, the columns per function."""
        return int(self.A.shape[1])

    @property
    def dim(self) -> int:
        """K (D + 1), the columns of H' (the unknowns of a lifted edit of one head)."""
        return self.num_functions * self.function_dim

    def partition_matrix(self) -> scipy.sparse.csr_array:
        """Return psi as a sparse (N, K) matrix, P nonzeros a row."""
        N, P = self.psi.values.shape
        indptr = np.arange(0, N * P + 1, P)
        return scipy.sparse.csr_array(
            (self.psi.values.ravel(), self.psi.indices.ravel(), indptr), shape=(N, self.num_functions)
        )

    def matvec(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Return H' theta (N,) for lifted parameters theta (K (D + 1),)."""
        t = np.asarray(theta, dtype=np.float64)
        if t.shape != (self.dim,):
            raise GenieInputError(f"lifted parameters have shape {t.shape}, expected ({self.dim},)")
        W = t.reshape(self.num_functions, self.function_dim)
        return np.einsum("ij,ij->i", self.A, self.partition_matrix() @ W)

    def rmatvec(self, y: ArrayLike) -> NDArray[np.float64]:
        """Return H'^T y (K (D + 1),) for values y (N,) at the samples."""
        v = np.asarray(y, dtype=np.float64)
        if v.shape != (self.num_points,):
            raise GenieInputError(f"values have shape {v.shape}, expected ({self.num_points},)")
        return np.asarray(self.partition_matrix().T @ (v[:, None] * self.A)).ravel()

    def dense(self) -> NDArray[np.float64]:
        """Return H' as a dense (N, K (D + 1)) float64 matrix (for tests and small N K)."""
        psi = np.zeros((self.num_points, self.num_functions))
        np.put_along_axis(psi, self.psi.indices, self.psi.values, axis=1)
        return (psi[:, :, None] * self.A[:, None, :]).reshape(self.num_points, -1)

    def rows(self, index: ArrayLike) -> LiftedFeatures:
        """Return the lifted features of the samples ``index`` (n,) only (integer indices or a boolean mask)."""
        i = np.asarray(index)
        psi = self.psi
        part = SparsePartition(psi.indices[i], psi.values[i], psi.cells[i], psi.axis_values[i], psi.local[i])
        return LiftedFeatures(self.A[i], part, self.partition)

    def largest_feature_norm(self) -> float:
        """Return max_i |[h(x_i); 1]| over the samples: what bounds a function's change per unit update."""
        return float(np.sqrt(np.max(np.einsum("ij,ij->i", self.A, self.A))))

    def function_sample_counts(self) -> NDArray[np.int64]:
        """Return, per function, how many samples lie where it is positive (K,); 0 marks a function with no data."""
        positive = self.psi.values > 0.0
        return np.bincount(self.psi.indices[positive], minlength=self.num_functions).astype(np.int64)


def lifted_features(model: LiftedModel, X: ArrayLike) -> LiftedFeatures:
    """Return the lifted features of ``model`` at sample points X (N, 3), factored, in float64.

    The base features come from :func:`genie_inr.gram.feature_matrix` (the model's device, chunked),
    which evaluates the network at the points rounded to float32; the partition values are taken at
    those same rounded points, in float64, so H' theta is the lifted model's output at them.
    """
    P = np.asarray(X, dtype=np.float32).astype(np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) == 0:
        raise GenieInputError(f"sample points must have shape (N, 3), got {P.shape}")
    A = feature_matrix(model.base, P, bias=True)
    return LiftedFeatures(A, model.partition.sparse_values(P), model.partition)
