"""Deformation modes: the eigenvectors of the Gram operator, in descending order (Eq. 5)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator, feature_matrix
from genie_inr.model import EditableModel


@dataclass(frozen=True)
class DeformationModes:
    """Eigenpairs of G: G v_k = lambda_k v_k with lambda_1 >= lambda_2 >= ... (float64)."""

    eigenvalues: NDArray[np.float64]
    """(D,) descending; tiny negative round-off values are clipped to 0."""
    vectors: NDArray[np.float64]
    """(D, D), column k is v_k (unit norm)."""
    num_points: int
    """N of the Gram they came from."""
    normalized: bool
    """Whether that Gram was divided by N."""
    bias: bool
    """Whether the features had the bias column."""

    @property
    def dim(self) -> int:
        """D, the number of modes."""
        return int(len(self.eigenvalues))

    def top(self, k: int) -> NDArray[np.float64]:
        """Return the top-k mode vectors as a (D, k) matrix."""
        check_mode_count(k, self.dim)
        return self.vectors[:, :k]

    def mode_rms(self, index: int) -> float:
        """Return the rms over the sample points of the mode's field, sqrt(lambda_k / N)."""
        check_mode_index(index, self.dim)
        lam = self.eigenvalues[index]
        return float(np.sqrt(lam if self.normalized else lam / self.num_points))


def check_mode_index(index: int, dim: int) -> None:
    """Raise GenieInputError unless 0 <= index < dim."""
    if not 0 <= index < dim:
        raise GenieInputError(f"mode index {index} out of range: there are {dim} modes (0..{dim - 1})")


def check_mode_count(k: int, dim: int) -> None:
    """Raise GenieInputError unless 1 <= k <= dim."""
    if not 1 <= k <= dim:
        raise GenieInputError(f"k = {k} modes asked for, but the feature space has D = {dim} (use 1..{dim})")


def deformation_modes(gram: GramOperator) -> DeformationModes:
    """Return the eigendecomposition of the Gram operator, largest eigenvalue first.

    Raises GenieInputError if G or its eigenpairs are not finite (a model whose features overflow), so no NaN
    eigenvalue reaches a report or a JSON file.
    """
    if not np.all(np.isfinite(gram.G)):
        raise GenieInputError("the Gram matrix is not finite: the model's features overflow")
    lam, V = np.linalg.eigh(gram.G)
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(V))):
        raise GenieInputError("the Gram matrix's eigendecomposition is not finite: the model's features are too large")
    order = np.argsort(lam)[::-1]
    lam = np.clip(lam[order], 0.0, None)
    return DeformationModes(lam, canonical_signs(V[:, order]), gram.num_points, gram.normalized, gram.bias)


def canonical_signs(V: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the eigenvectors (columns of V) each signed so that its largest component is positive: reproducible.

    Examples
    --------
    >>> canonical_signs(np.array([[0.6, 0.5], [-0.8, -1.0]])).tolist()
    [[-0.6, -0.5], [0.8, 1.0]]
    """
    signs = np.sign(V[np.argmax(np.abs(V), axis=0), np.arange(V.shape[1])])
    return V * np.where(signs == 0, 1.0, signs)


def mode_field(model: EditableModel, modes: DeformationModes, index: int, X: ArrayLike) -> NDArray[np.float64]:
    """Return the mode's field Delta f_k(x) = [h(x); 1]^T v_k (or h(x)^T v_k) at X (n, 3)."""
    check_mode_index(index, modes.dim)
    return feature_matrix(model, X, modes.bias) @ modes.vectors[:, index]


def explained_fraction(modes: DeformationModes, weights: ArrayLike, k: int) -> float:
    """Return ||V_k V_k^T w||^2 / ||w||^2: the share of a head's weight vector in the top-k modes."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (modes.dim,):
        raise GenieInputError(f"weight vector has {w.size} entries, the modes have {modes.dim}")
    c = modes.top(k).T @ w
    return float(c @ c / max(float(w @ w), 1e-300))


@dataclass(frozen=True)
class SubspaceComparison:
    """How close two k-dimensional mode subspaces are."""

    similarity: float
    """||U_a^T U_b||_F^2 / k, in [0, 1]; 1 means the same subspace. Invariant to signs and rotations."""
    principal_angles: NDArray[np.float64]
    """(k,) principal angles in radians, ascending."""
    mode_correlations: NDArray[np.float64]
    """(k,) |cos| between matched eigenvectors, |u_a,i . u_b,i|."""


def subspace_similarity(Ua: ArrayLike, Ub: ArrayLike) -> SubspaceComparison:
    """Compare the subspaces spanned by the orthonormal columns of Ua (D, k) and Ub (D, k)."""
    A = np.asarray(Ua, dtype=np.float64)
    B = np.asarray(Ub, dtype=np.float64)
    if A.shape != B.shape:
        raise GenieInputError(f"mode sets have different shapes {A.shape} and {B.shape}")
    k = A.shape[1]
    M = A.T @ B
    sigma = np.clip(np.linalg.svd(M, compute_uv=False), 0.0, 1.0)
    return SubspaceComparison(
        similarity=float(np.sum(M**2) / k),
        principal_angles=np.sort(np.arccos(sigma)),
        mode_correlations=np.abs(np.sum(A * B, axis=0)),
    )
